"""The ``planner`` command: a thin argparse shell over :mod:`planner.api`.

One module per command, each declaring its subparser (``add_parser``) and
the function it runs (``cmd_*``): :mod:`~planner.cli.ground`,
:mod:`~planner.cli.validate` (validate, explain), :mod:`~planner.cli.solve`
(its answer in :mod:`~planner.cli.answer`, the Pareto front in
:mod:`~planner.cli.front`, ``--time-limit`` in :mod:`~planner.cli.wall`),
:mod:`~planner.cli.gantt`, :mod:`~planner.cli.replan` (its own answer and
wall); generate, compare,
benchmark and experiment are declared by their own packages'
``cli`` modules.  :mod:`~planner.cli.parser` puts them together,
:mod:`~planner.cli.entry` runs them.  What they ask of the process (its
start time, the collector, the timer, ``os._exit``) is in
:mod:`planner.process`.

Exit status: 0 success (valid plan, plan found), 1 a well-formed answer that
is negative (invalid plan, no valid plan found), 2 bad input (any
:class:`PlannerError`: syntax, undefined names, missing files...).  Bad input
never shows a Python traceback.
"""

from planner.cli.common import EXIT_BAD_INPUT, EXIT_NEGATIVE, EXIT_OK
from planner.cli.entry import early_wall, main, run
from planner.cli.gantt import cmd_gantt
from planner.cli.ground import cmd_ground
from planner.cli.parser import build_parser
from planner.cli.progress import progress_text
from planner.cli.replan import ReplanRun, cmd_replan
from planner.cli.solve import add_search_options, cmd_solve
from planner.cli.validate import cmd_explain, cmd_validate
from planner.cli.wall import (PHASE_COMPILING, PHASE_FINISHING, PHASE_LOADING, PHASE_SEARCHING,
                              PHASE_STARTING, SolveRun)
from planner.process import process_start

__all__ = ["EXIT_BAD_INPUT", "EXIT_NEGATIVE", "EXIT_OK", "PHASE_COMPILING", "PHASE_FINISHING",
           "PHASE_LOADING", "PHASE_SEARCHING", "PHASE_STARTING", "ReplanRun", "SolveRun",
           "add_search_options", "build_parser", "cmd_explain", "cmd_gantt", "cmd_ground",
           "cmd_replan", "cmd_solve", "cmd_validate", "early_wall", "main", "process_start",
           "progress_text", "run"]
