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
from planner.cli.wall import early_wall
from planner.errors import PlannerError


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
    if argv is None and args.command == "solve":
        # the answer is out: skip the interpreter's teardown (planner.process.exit_now)
        process.exit_now(code)
    return code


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

