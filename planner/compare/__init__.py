"""Side-by-side runs with other planners, benchmarks, and the unified-planning engine.

- :mod:`planner.compare.runners`: one planner on one problem in a child
  process, killed at its time limit;
- :mod:`planner.compare.rows`: the plans checked by our validator and VAL
  (:mod:`planner.compare.val`), :func:`~planner.compare.rows.compare`;
- :mod:`planner.compare.table`: text, Markdown and CSV tables;
- :mod:`planner.compare.benchmark`: folder sweeps, resume, summary, plots;
- :mod:`planner.compare.engine`: ``GeneticPlanner``, the UP engine
  (``planner.compare.engine.register()`` makes ``OneshotPlanner(name="genetic")``
  work), with :mod:`planner.compare.convert` for plans across the border.

This is the only layer that imports unified-planning, and only inside
``engine``, ``convert`` and the child side of ``runners``.
"""
