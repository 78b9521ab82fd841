"""The genetic search: the top room of :mod:`planner.ga`.

The loops, :mod:`~planner.ga.search.algorithm` (``evolve``) and
:mod:`~planner.ga.search.front` (the Pareto loop, with
:mod:`~planner.ga.search.pareto`'s NSGA-II maths), share
:mod:`~planner.ga.search.state` (``SearchState``, the stop rules and their
``StopReason``) and :mod:`~planner.ga.search.step` (one generation and the
population helpers).  The operators, :mod:`~planner.ga.search.init`,
:mod:`~planner.ga.search.selection`, :mod:`~planner.ga.search.crossover`,
:mod:`~planner.ga.search.mutation`, are called by role through
:mod:`~planner.ga.search.toolbox`; :mod:`~planner.ga.search.local` (the
memetic polish: its hill climb in :mod:`~planner.ga.search.climb`, its kick
moves, repaired by the informed mutations, in
:mod:`~planner.ga.search.kicks`);
:mod:`~planner.ga.search.memory` (what a population needs).  Imports
:mod:`planner.ga.heuristics` and :mod:`planner.ga.sim`.
"""
