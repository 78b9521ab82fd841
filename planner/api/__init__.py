"""The application layer: the short way in, and what the command line runs.

>>> from planner import api
>>> loaded = api.load("domains/blocksworld.pddl", "problems/blocksworld/p01.pddl")
>>> outcome = api.solve(loaded, seed=0)                                  # doctest: +SKIP

Modules: :mod:`~planner.api.solving` (load, solve: search, schedule,
validate), :mod:`~planner.api.anytime` (plans validated while the search
runs), :mod:`~planner.api.replanning` (re-plan at time T after an event),
:mod:`~planner.api.monitor` (a mission followed through timed events),
:mod:`~planner.api.front` (a Pareto front of validated plans).  This
package imports the layers below it (pddl, grounding, ga, plans) and
nothing above (report, compare, experiments, the CLI).
"""

from planner.api.monitor import Monitor, MonitorResult, monitor
from planner.api.replanning import ReplanOptions, replan
from planner.api.solving import (FINISH_RESERVE, CheckedPlan, Loaded, SolveOutcome, load,
                                 load_models, search_support, solve, validate_files)

__all__ = ["FINISH_RESERVE", "CheckedPlan", "Loaded", "Monitor", "MonitorResult",
           "SolveOutcome", "load", "load_models", "monitor", "ReplanOptions", "replan",
           "search_support", "solve", "validate_files"]
