"""The ``planner`` command's parser: each command module adds its own
subparser (``add_parser``), so a new command is a module and a line here."""

from __future__ import annotations

import argparse

from planner import __version__
from planner.cli import gantt, ground, monitor, replan, solve, validate
from planner.compare.cli import add_compare_parsers
from planner.experiments.cli import add_experiment_parsers
from planner.serve.cli import add_serve_parser


def build_parser() -> argparse.ArgumentParser:
    """Every command's options; each sets ``func``, the function that runs
    it on the parsed arguments and returns the exit status."""
    parser = argparse.ArgumentParser(
        prog="planner",
        description="A PDDL-driven genetic planner: ground, validate, explain and solve.")
    parser.add_argument("--version", action="version", version=f"planner {__version__}")
    sub = parser.add_subparsers(dest="command", required=True, metavar="COMMAND")
    ground.add_parser(sub)
    validate.add_parsers(sub)
    solve.add_parser(sub)
    gantt.add_parser(sub)
    replan.add_parser(sub)
    monitor.add_parser(sub)
    add_compare_parsers(sub)        # compare, benchmark
    add_experiment_parsers(sub)     # generate, experiment
    add_serve_parser(sub)           # the playground
    return parser
