"""Planners that misbehave on purpose, run by tests as ``module:function``."""

from __future__ import annotations

import os
import time


def sleeper(domain: str, problem: str, time_limit: float, seed: int) -> dict:
    """Ignores its time limit: the runner must kill it."""
    time.sleep(3600)
    return {"status": "unsolved"}


def crasher(domain: str, problem: str, time_limit: float, seed: int) -> dict:
    """Dies without a report, as a segfaulting planner would."""
    os._exit(7)


def raiser(domain: str, problem: str, time_limit: float, seed: int) -> dict:
    raise RuntimeError("planner bug")


def wrong_plan(domain: str, problem: str, time_limit: float, seed: int) -> dict:
    """Claims a one-step plan that does not reach the goal (blocks instance 1)."""
    return {"status": "solved", "seconds": 0.0, "reason": "",
            "plan": {"temporal": False, "steps": [{"name": "pick-up", "args": ["b"],
                                                   "start": None, "duration": None}]}}


def napper(domain: str, problem: str, time_limit: float, seed: int) -> dict:
    """Takes a second and finds nothing: a run long enough for a test to stop
    a cluster under it, with the same row every time."""
    time.sleep(1.0)
    return {"status": "unsolved", "seconds": 1.0, "reason": "napped"}


def rambler(domain: str, problem: str, time_limit: float, seed: int) -> dict:
    """Gives up with a reason longer than the plain table shows."""
    return {"status": "unsolved", "seconds": 0.0, "reason": "why " * 40}
