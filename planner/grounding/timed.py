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

import math

import numpy as np

from planner.grounding import task as T
from planner.grounding.context import fact_text
from planner.grounding.linear import Key
from planner.grounding.semantics import TIME_TOLERANCE
from planner.pddl import model as M

__all__ = ["timed_adds", "timed_literals", "timed_text", "window_start"]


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


def _events_by_fact(tl: T.TimedLiterals) -> dict[int, list[tuple[float, bool]]]:
    out: dict[int, list[tuple[float, bool]]] = {}
    for t, f, a in zip(tl.time.tolist(), tl.fact.tolist(), tl.add.tolist()):
        out.setdefault(f, []).append((t, a))
    return out


def window_start(task: T.GroundTask, a: T.GroundAction, t0: float, span: float, eps: float,
                 facts: np.ndarray, last_write: dict[int, float]) -> float | None:
    """The earliest start ``>= t0`` of ``a`` (lasting ``span``) at which its
    conditions on timed facts hold and its events are ``eps`` away from the
    literals on them; None when there is none.

    ``facts`` and ``last_write`` are what the plan's steps made of each fact
    and when (the end of the last step writing it): a timed fact's value at
    time t is that of its last literal after that write and before t.  The
    rule of :mod:`planner.ga.sim.kernel22` (the search schedules by it too).
    """
    tl = task.timed
    if tl is None or not len(tl):
        return t0
    by_fact = getattr(tl, "_by_fact", None)
    if by_fact is None:
        by_fact = _events_by_fact(tl)
        object.__setattr__(tl, "_by_fact", by_fact)
    need: list[tuple[int, int, bool]] = []   # (slot, fact, wanted value)
    for s, c in enumerate((a.start, a.overall, a.end)):
        need += [(s, int(f), True) for f in c.pos.tolist() if int(f) in by_fact]
        need += [(s, int(f), False) for f in c.neg.tolist() if int(f) in by_fact]
    touched = {f for _, f, _ in need}
    for e in (a.start_effect, a.end_effect):
        touched |= {int(f) for f in np.concatenate([e.add, e.delete]).tolist() if int(f) in by_fact}
    if not touched:
        return t0

    def value(f: int, t: float) -> bool:
        v = bool(facts[f])
        lw = max(last_write.get(f, 0.0), 0.0)
        for te, add in by_fact[f]:
            if te >= t:
                break
            if te > lw:
                v = add
        return v

    def fits(st: float) -> bool:
        for f in touched:
            for te, _ in by_fact[f]:
                if abs(te - st) < eps - TIME_TOLERANCE or abs(te - st - span) < eps - TIME_TOLERANCE:
                    return False
        for s, f, want in need:
            if s == 0 and value(f, st) != want:
                return False
            if s == 2 and value(f, st + span) != want:
                return False
            if s == 1:
                if value(f, st + TIME_TOLERANCE) != want:
                    return False
                lw = max(last_write.get(f, 0.0), 0.0)
                if any(st < te < st + span and te > lw and add != want for te, add in by_fact[f]):
                    return False
        return True

    if fits(t0):
        return t0
    cands = sorted({c for f in touched for te, _ in by_fact[f]
                    for c in (math.ceil((te + eps - off) * 1000 - 1e-6) / 1000
                              for off in (0.0, span)) if c > t0})
    for c in cands:
        if fits(c):
            return c
    return None
