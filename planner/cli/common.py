"""What every command of :mod:`planner.cli` shares: the exit statuses, the
files' arguments, loading with the warnings shown, the search's
configuration from the options, and the checks made before any work.

The planner's own modules are imported inside the functions: a command
imports what it runs, after the parser (and ``--time-limit``'s wall) are
ready, since importing the project takes seconds on a loaded machine (see
docs/tuning.md#the-command-line-and-the-application-issue-22).
"""

from __future__ import annotations

import argparse
import json
import sys

from planner import argtypes as t
from planner.errors import PlannerError
from planner.tolerance import VAL_TOLERANCE

EXIT_OK, EXIT_NEGATIVE, EXIT_BAD_INPUT = 0, 1, 2


def print_json(data: object) -> None:
    """The JSON answer of a command, on stdout."""
    print(json.dumps(data, indent=2, sort_keys=False))


def add_files(p: argparse.ArgumentParser, plan: bool = False) -> None:
    """The domain and problem (and with ``plan`` the plan file and the
    validator's tolerance) every command of the planner reads."""
    p.add_argument("domain", help="PDDL domain file")
    p.add_argument("problem", help="PDDL problem file")
    p.add_argument("--verbose", action="store_true",
                   help="also print the notes on the files (such as domain actions no object "
                        "of this problem takes part in; 'planner ground' always does)")
    if plan:
        p.add_argument("plan", help="plan file (IPC format, sequential or temporal)")
        p.add_argument("--tolerance", type=t.float_range(positive=True), default=VAL_TOLERANCE,
                       help="minimum separation of interfering happenings "
                            f"(VAL's default {VAL_TOLERANCE:g})")


def load(args: argparse.Namespace, limits=None):
    """Load the command's domain and problem, with the files' warnings on
    stderr (one ``file:line:col: warning: ...`` a line), as every command does."""
    from planner import api

    loaded = api.load(args.domain, args.problem, limits)
    print_warnings(args, loaded.warnings)
    return loaded


def print_warnings(args: argparse.Namespace, warnings) -> None:
    """Warnings on stderr; notes (``PlannerWarning.note``: the files are
    right, e.g. a domain action no object of this problem takes part in)
    only for ``planner ground`` and with ``--verbose``: on every solve of
    the project's own case study they were noise."""
    verbose = getattr(args, "command", None) == "ground" or getattr(args, "verbose", False)
    for w in warnings:
        if verbose or not w.note:
            print(w, file=sys.stderr)


def report_unsolvable(args: argparse.Namespace, loaded) -> int:
    """Say why no plan exists (known from grounding alone): exit 1, no search."""
    if args.json:
        print_json({"status": "unsolvable", "valid": False, "reason": loaded.unsolvable})
    else:
        print(loaded.unsolvable)
    return EXIT_NEGATIVE


def ga_config(args: argparse.Namespace):
    """The search's :class:`~planner.ga.GAConfig` from the options given
    (those not given keep its defaults); a bad combination is bad input."""
    from planner.ga import GAConfig

    # --time-limit is a wall for the whole process (solve's deadline), not a GAConfig field
    fields = dict(population=args.population, generations=args.generations,
                  objective=None if args.objective == "pareto" else args.objective,
                  agent_type=args.agent_type, inactive_genes=args.inactive_genes,
                  elite=args.elite, operators=args.operators, patience=args.patience,
                  target_cost=args.target_cost, w_time=args.w_time, w_energy=args.w_energy,
                  w_agents=args.w_agents, energy_fluent=args.energy_fluent,
                  epsilon=args.epsilon, threads=args.threads)
    try:
        return GAConfig(**{k: v for k, v in fields.items() if v is not None})
    except ValueError as err:
        raise PlannerError(f"bad option: {err}") from err


def count_text(n: int) -> str:
    """A count of evaluations, short: 950, 12.3k, 4.56M."""
    return (f"{n}" if n < 1000 else f"{n / 1000:.3g}k" if n < 1_000_000 else
            f"{n / 1_000_000:.3g}M")


def check_outputs(*options: tuple[str, str | None]) -> None:
    """Every output file given (option, path) can be written: checked before
    any work, so that a missing folder does not cost the user the search."""
    from planner.fileio import check_output

    for option, path in options:
        if path:
            check_output(path, option)


def check_chart(path: str | None) -> None:
    """A chart option's file name (and matplotlib) is checked before the
    search, so a typo does not cost the user the whole run."""
    if path:
        from planner.report.gantt import chart_target

        chart_target(path)
