"""What the search knows about a task beyond the paper: the middle room of :mod:`planner.ga`.

:mod:`~planner.ga.heuristics.construct` (chromosomes built by achiever chains
under h_add) and :mod:`~planner.ga.heuristics.seeds` (a warm start's
chromosomes from an old plan, completed by the constructor).  Imports
:mod:`planner.ga.sim` (to evaluate), nothing of :mod:`planner.ga.search`.
"""
