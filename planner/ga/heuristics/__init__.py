"""What the search knows about a task beyond the paper: the middle room of :mod:`planner.ga`.

:mod:`~planner.ga.heuristics.construct` (chromosomes built by achiever chains
under h_add: the :class:`~planner.ga.heuristics.construct.Constructor`'s
tables and simulation, one construction's recursion in
:mod:`~planner.ga.heuristics.achieve`, the best-first fallback in
:mod:`~planner.ga.heuristics.best_first`, the compiled h_add and derived
closure in :mod:`~planner.ga.heuristics.relaxation`) and
:mod:`~planner.ga.heuristics.seeds` (a warm start's chromosomes from an old
plan, completed by the constructor).  Imports :mod:`planner.ga.sim` (to
evaluate, and the kernel's state-update rules), nothing of
:mod:`planner.ga.search`.
"""
