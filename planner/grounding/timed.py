"""Timed initial literals (PDDL 2.2) for the grounder.

``(at 10 (p a))`` in ``:init`` makes ``(p a)`` true at time 10 and
``(at 10 (not (p a)))`` false, whatever the plan does.  For grounding, a
timed add is a fact that can hold (it counts as reached from the start: the
relaxed reachability has no clock, and a plan can always wait), and a timed
literal's predicate is not static even when no action changes it.  The
literals are kept on the task as events sorted by time
(:class:`~planner.grounding.task.TimedLiterals`).
"""

from __future__ import annotations

import numpy as np

from planner.grounding import task as T
from planner.grounding.context import fact_text
from planner.grounding.linear import Key
from planner.pddl import model as M

__all__ = ["timed_adds", "timed_literals", "timed_text"]


def _key(t: M.TimedLiteral) -> Key:
    return (t.atom.predicate, tuple(a.name for a in t.atom.args))


def timed_adds(problem: M.Problem) -> set[Key]:
    """The facts some timed literal makes true."""
    return {_key(t) for t in problem.timed_init if t.positive}


def timed_text(time: float, fact: str, add: bool) -> str:
    """``(at 10 (p a))`` / ``(at 10 (not (p a)))``."""
    when = f"{time:g}"
    return f"(at {when} {fact})" if add else f"(at {when} (not {fact}))"


def timed_literals(problem: M.Problem, fact_id: dict[Key, int]) -> T.TimedLiterals | None:
    """The task's timed events (None without timed literals); a delete of a
    fact that no state can hold is left out (it changes nothing)."""
    if not problem.timed_init:
        return None
    kept = [(t.time, i, t) for i, t in enumerate(problem.timed_init) if _key(t) in fact_id]
    kept.sort(key=lambda x: (x[0], x[1]))
    return T.TimedLiterals(
        time=T.readonly(np.array([t for t, _, _ in kept], dtype=np.float64)),
        fact=T.readonly(np.array([fact_id[_key(x)] for _, _, x in kept], dtype=np.int32)),
        add=T.readonly(np.array([x.positive for _, _, x in kept], dtype=bool)),
        text=tuple(timed_text(t, fact_text(_key(x)), x.positive) for t, _, x in kept))
