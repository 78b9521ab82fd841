"""How a chromosome is executed and scored: the bottom room of :mod:`planner.ga`.

:mod:`~planner.ga.sim.compiled` and :mod:`~planner.ga.sim.compiled22` (a
grounded task as padded arrays), :mod:`~planner.ga.sim.kernel` and
:mod:`~planner.ga.sim.kernel22` (the numba simulation, over
:mod:`~planner.ga.sim.bundles`, :mod:`~planner.ga.sim.rules` and
:mod:`~planner.ga.sim.timeline`), :mod:`~planner.ga.sim.repair` (the
informed growth, compiled), :mod:`~planner.ga.sim.warmup`
(its cold compile on two cores), :mod:`~planner.ga.sim.memo` and
:mod:`~planner.ga.sim.lanes` (cached and threaded evaluation),
:mod:`~planner.ga.sim.restated` (a re-plan's task over the old arrays),
:mod:`~planner.ga.sim.fitness` (eq. 2-5 over the kernel: the one way the
rooms above evaluate), :mod:`~planner.ga.sim.simulate` (the readable
one-chromosome simulation).  Imports :mod:`planner.ga.config`,
:mod:`planner.ga.encoding` and the layers below ga, nothing of
:mod:`planner.ga.heuristics` or :mod:`planner.ga.search`.
"""

from planner.ga.sim.stale import drop_stale_project_cache

drop_stale_project_cache()   # before any kernel loads its cache: an edited source compiles
