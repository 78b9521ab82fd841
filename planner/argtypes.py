"""argparse types that check a number's range where it is read.

A bad value then stops the command before any work, with argparse's usage
line, exit status 2 and a message that names the allowed range
(``--seed: -1 is not allowed: expected a whole number >= 0``), never a
traceback from deep inside numpy.  Every command shares these, so one
option means the same everywhere.
"""

from __future__ import annotations

import argparse
import math
from typing import Callable


def int_range(lo: int, hi: int | None = None) -> Callable[[str], int]:
    """A whole number in ``[lo, hi]`` (``hi`` None: no upper bound)."""
    allowed = f"a whole number >= {lo}" if hi is None else f"a whole number from {lo} to {hi}"

    def parse(text: str) -> int:
        try:
            value = int(text)
        except ValueError:
            raise argparse.ArgumentTypeError(f"{text!r} is not {allowed}") from None
        if value < lo or (hi is not None and value > hi):
            raise argparse.ArgumentTypeError(f"{value} is out of range: expected {allowed}")
        return value

    return parse


def float_range(lo: float | None = None, *, positive: bool = False) -> Callable[[str], float]:
    """A finite number (no nan, no inf) that is ``> 0`` (``positive``), or
    ``>= lo``, or any finite number."""
    allowed = ("a number > 0" if positive else
               "a finite number" if lo is None else f"a number >= {lo:g}")

    def parse(text: str) -> float:
        try:
            value = float(text)
        except ValueError:
            raise argparse.ArgumentTypeError(f"{text!r} is not {allowed}") from None
        if not math.isfinite(value) or (positive and value <= 0) or (
                lo is not None and value < lo):
            raise argparse.ArgumentTypeError(f"{text} is out of range: expected {allowed}")
        return value

    return parse


#: a seed of ``numpy.random.default_rng``: any whole number >= 0
SEED = int_range(0)
#: individuals of the genetic planner (a population needs two parents)
POPULATION = int_range(2)
#: generations, 0 = the initial population only
GENERATIONS = int_range(0)
#: seconds of search
SECONDS = float_range(positive=True)
#: a weight of the fitness (eq. 2 and 4)
WEIGHT = float_range(0.0)
