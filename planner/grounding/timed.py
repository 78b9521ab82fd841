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
from typing import NamedTuple

import numpy as np

from planner.grounding import task as T
from planner.grounding.context import fact_text
from planner.grounding.linear import Key
from planner.grounding.semantics import TIME_TOLERANCE
from planner.pddl import model as M

__all__ = ["earliest_window", "timed_adds", "timed_literals", "timed_text", "timed_value",
           "window_fits", "window_start"]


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


# ------------------------------------------------------------ the window rule
# One rule, two runners: the fitness kernel compiles these three functions
# with numba (planner.ga.sim.kernel22, on its arrays) and the scheduler runs
# them as Python (window_start, on lists).  So they use only what both
# support: loops, indexing, arithmetic, math.ceil; ``ev`` is a bundle with
#   ev_time[e], ev_add[e]   literal e's time and whether it adds (time order)
#   fev_ptr[f]..fev_ptr[f+1]  per fact f, its literals' numbers in ev.fev
#   tf[lo:hi]               the timed facts a step reads or writes
#   tf_need[3 * k + s]      1: the step needs tf[k] true in slot s (at start,
#                           over all, at end), 2: false, 0: neither
#   cand                    scratch for candidate starts
# and ``steps[f]``, ``since[f]``: the value the plan's own steps gave fact f
# and when they last wrote it (the end of the step).
def timed_value(f, t, v, since, ev):
    """Timed fact ``f`` just before time ``t``: ``v`` (the steps' value),
    changed by each literal on it after ``since`` and before ``t``."""
    for k in range(ev.fev_ptr[f], ev.fev_ptr[f + 1]):
        e = ev.fev[k]
        te = ev.ev_time[e]
        if te >= t:
            break
        if te > since:
            v = ev.ev_add[e]
    return v


def window_fits(st, dd, eps, lo, hi, ev, steps, since):
    """-1 when a step starting at ``st`` and lasting ``dd`` has every
    condition on its timed facts ``ev.tf[lo:hi]`` hold and its events ``eps``
    away from their literals (VAL's mutex), else the first fact that fails."""
    for k in range(lo, hi):
        f = ev.tf[k]
        for q in range(ev.fev_ptr[f], ev.fev_ptr[f + 1]):
            te = ev.ev_time[ev.fev[q]]
            if abs(te - st) < eps - TIME_TOLERANCE or abs(te - st - dd) < eps - TIME_TOLERANCE:
                return f
        for s in range(3):
            n = ev.tf_need[3 * k + s]
            if n == 0:
                continue
            want = n == 1
            if s == 0:
                if timed_value(f, st, steps[f], since[f], ev) != want:
                    return f
            elif s == 2:
                if timed_value(f, st + dd, steps[f], since[f], ev) != want:
                    return f
            else:
                if timed_value(f, st + TIME_TOLERANCE, steps[f], since[f], ev) != want:
                    return f
                for q in range(ev.fev_ptr[f], ev.fev_ptr[f + 1]):
                    e = ev.fev[q]
                    te = ev.ev_time[e]
                    if te > st and te < st + dd and te > since[f] and ev.ev_add[e] != want:
                        return f
    return -1


def earliest_window(st0, dd, eps, lo, hi, ev, steps, since):
    """(the earliest start >= ``st0`` that :func:`window_fits`, -1) when
    ``st0`` fits, else (that start or -1.0 when none, the fact that fails at
    ``st0``).  The candidates are ``st0`` and every start or end just past
    (``eps``, on the plan file's 3 decimals) a literal on a timed fact."""
    bad = window_fits(st0, dd, eps, lo, hi, ev, steps, since)
    if bad < 0:
        return st0, -1
    n = 0
    for k in range(lo, hi):
        f = ev.tf[k]
        for q in range(ev.fev_ptr[f], ev.fev_ptr[f + 1]):
            te = ev.ev_time[ev.fev[q]] + eps
            for off in range(2):
                c = te - (dd if off == 1 else 0.0)
                c = math.ceil(c * 1000.0 - 1e-6) / 1000.0
                if c > st0 and n < len(ev.cand):
                    ev.cand[n] = c
                    n += 1
    best = -1.0
    for i in range(n):
        c = ev.cand[i]
        if (best < 0 or c < best) and window_fits(c, dd, eps, lo, hi, ev, steps, since) < 0:
            best = c
    return best, bad


class _Windows(NamedTuple):
    """The bundle of the window rule for one step, as lists (see above)."""

    ev_time: list
    ev_add: list
    fev_ptr: list
    fev: list
    tf: list
    tf_need: list
    cand: list


def window_start(task: T.GroundTask, a: T.GroundAction, t0: float, span: float, eps: float,
                 facts: np.ndarray, last_write: dict[int, float]) -> float | None:
    """The earliest start ``>= t0`` of ``a`` (lasting ``span``) at which its
    conditions on timed facts hold and its events are ``eps`` away from the
    literals on them; None when there is none.

    ``facts`` and ``last_write`` are what the plan's steps made of each fact
    and when (the end of the last step writing it): a timed fact's value at
    time t is that of its last literal after that write and before t.  The
    rule of :func:`earliest_window`, which the search's kernel runs too.
    """
    tl = task.timed
    if tl is None or not len(tl):
        return t0
    events: dict[int, list[int]] = {}
    for e, f in enumerate(tl.fact.tolist()):
        events.setdefault(f, []).append(e)
    conds = (a.start, a.overall, a.end)
    touched = {int(f) for c in conds for f in (*c.pos.tolist(), *c.neg.tolist())}
    for e in (a.start_effect, a.end_effect):
        touched |= set(e.add.tolist()) | set(e.delete.tolist())
    tf = sorted(f for f in touched if f in events)
    if not tf:
        return t0
    need, ptr, fev = [], [0], []
    for f in tf:
        for c in conds:
            need.append(1 if f in c.pos.tolist() else 2 if f in c.neg.tolist() else 0)
        fev += events[f]
        ptr.append(len(fev))
    # the facts numbered 0..k-1 here: the rule reads them only by number
    ev = _Windows(tl.time.tolist(), tl.add.tolist(), ptr, fev, list(range(len(tf))), need,
                  [0.0] * (2 * len(fev) + 1))
    steps = [bool(facts[f]) for f in tf]
    since = [max(last_write.get(f, 0.0), 0.0) for f in tf]
    st, _ = earliest_window(t0, span, eps, 0, len(tf), ev, steps, since)
    return None if st < 0 else st
