"""``main``: the command line's entry point (``planner``, ``python -m
planner``), and the translation of errors into exit statuses."""

from __future__ import annotations

import argparse
import sys
import time
from typing import Callable, Sequence

from planner import process
from planner.cli.common import EXIT_BAD_INPUT, EXIT_OK
from planner.cli.parser import build_parser
from planner.cli.replan import ReplanRun
from planner.cli.wall import SolveRun
from planner.errors import PlannerError

#: the commands whose --time-limit is a wall for the process, and their runs
WALLED = {"solve": SolveRun, "replan": ReplanRun}


def main(argv: Sequence[str] | None = None, *, started: float | None = None) -> int:
    """The command line.  ``started`` (``time.monotonic()``) is when the
    clock of ``--time-limit`` starts: by default the process's start for
    the command line (``argv`` None), now for a call from Python (a wrapper
    that is the process, as bench/solve_child.py is, passes
    :func:`planner.process.process_start`)."""
    if started is None:
        started = process.process_start() if argv is None else time.monotonic()
    wall = early_wall(argv, started)
    try:
        args = build_parser().parse_args(argv)
    except BaseException:       # bad options (SystemExit), Ctrl-C: no wall any more
        if wall is not None:
            wall.close()
        raise
    if wall is not None and args.time_limit != wall.args.time_limit:
        wall.close()            # (an abbreviated option: cmd_solve arms its own)
        wall = None
    args.started, args.wall = started, wall
    code = run(args)
    if argv is None and args.command in WALLED:
        # the answer is out: skip the interpreter's teardown (planner.process.exit_now)
        process.exit_now(code)
    return code


def early_wall(argv: Sequence[str] | None, started: float) -> SolveRun | None:
    """The wall of ``planner solve|replan --time-limit S``, armed before the
    parser is built (that imports much of the project: seconds on a loaded
    machine), from a quick look at the words; None when they hold no solve
    or replan with a usable limit (the parser then has its say)."""
    words = list(sys.argv[1:] if argv is None else argv)
    if not words or words[0] not in WALLED:
        return None
    limit = None
    for i, word in enumerate(words):
        value = (word.split("=", 1)[1] if word.startswith("--time-limit=") else
                 words[i + 1] if word == "--time-limit" and i + 1 < len(words) else None)
        if value is not None:
            try:
                limit = float(value)
            except ValueError:
                return None
    if limit is None or not 0 < limit < float("inf"):
        return None
    return WALLED[words[0]](argparse.Namespace(time_limit=limit, json="--json" in words,
                                               output=None, seed=0), started)


def run(args: argparse.Namespace) -> int:
    """Run the parsed command: bad input is exit 2 with its message (never
    a traceback), Ctrl-C 130, a closed pipe 0."""
    func: Callable[[argparse.Namespace], int] = args.func
    try:
        return func(args)
    except PlannerError as err:
        print(err.render(), file=sys.stderr)
        return EXIT_BAD_INPUT
    except KeyboardInterrupt:
        print("interrupted", file=sys.stderr)
        return 130
    except BrokenPipeError:
        return EXIT_OK

