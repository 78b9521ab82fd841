"""The planning playground: ``planner serve`` runs a local web page with
three editors (domain, problem, plan) and the command line's buttons
(check, ground, validate/explain, solve, chart), for a class learning STRIPS.

Modules: :mod:`~planner.serve.app` (the Starlette application and its
routes), :mod:`~planner.serve.actions` (what each button does, text in,
JSON out), :mod:`~planner.serve.solving` (a solve with live progress),
:mod:`~planner.serve.workers` (the bounded worker processes),
:mod:`~planner.serve.examples` (the menu), :mod:`~planner.serve.cli`
(the command); the page itself is ``static/`` (plain HTML, CSS and JS,
nothing fetched from elsewhere).  This package sits beside the CLI: it
uses :mod:`planner.api` and the layers below, and nothing uses it.
"""
