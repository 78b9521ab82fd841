"""Bounded numeric fluents: unified-planning's ``IntType(lo, hi)`` and
``RealType(lo, hi)``, an invariant that every state of a plan keeps.

PDDL cannot write a bound, so a task read from files has none; the UP
engine passes them alongside (:func:`with_bounds`, by function name).  The
validator checks them on every state (:func:`planner.grounding.semantics.
outside_bounds`); the search checks them as *derived conditions*
(:func:`bound_conditions`): a numeric effect ``(increase (f) e)`` on a fluent
bounded by ``[lo, hi]`` adds the condition ``lo <= f + e <= hi`` on the state
before that effect, to the slot checked there (at start for a start effect,
at end for an end effect).  In the search's sequential walk that is the
invariant exactly; effects of one happening on one fluent are left to the
validator, which checks the state after the happening.
"""

from __future__ import annotations

import dataclasses
import math
from collections.abc import Mapping

import numpy as np

from planner.grounding.task import (Effect, FluentBounds, GroundTask, LinearExpr,
                                    NumericCondition, NumericEffect, readonly)


def with_bounds(task: GroundTask,
                by_function: Mapping[str, tuple[float | None, float | None]]) -> GroundTask:
    """``task`` with the bounds of its fluents whose function (lower-case
    name) ``by_function`` bounds, ``None`` for an open side; ``task`` itself
    when none of its fluents is bounded (static functions are folded away:
    their values are the problem's, not a plan's)."""
    rows = []
    for i, (fn, _) in enumerate(task.fluents):
        lo, hi = by_function.get(fn, (None, None))
        if lo is None and hi is None:
            continue
        rows.append((i, -math.inf if lo is None else float(lo),
                     math.inf if hi is None else float(hi)))
    if not rows:
        return task
    fluent, lower, upper = zip(*rows)
    bounds = FluentBounds(readonly(np.array(fluent, dtype=np.int32)),
                          readonly(np.array(lower, dtype=np.float64)),
                          readonly(np.array(upper, dtype=np.float64)),
                          tuple((fn, lo, hi) for fn, (lo, hi) in sorted(by_function.items())))
    return dataclasses.replace(task, bounds=bounds)


def bounded_like(task: GroundTask, old: GroundTask) -> GroundTask:
    """``task`` (grounded again from ``old``'s problem: a re-plan's state,
    its fluents numbered anew) with ``old``'s bounds."""
    if old.bounds is None or task.bounds is not None:
        return task
    return with_bounds(task, {fn: (lo, hi) for fn, lo, hi in old.bounds.functions})


def bound_text(task: GroundTask, k: int) -> str:
    """Bound ``k`` of ``task.bounds`` as a message says it: ``0 <= (v) <= 10``."""
    b = task.bounds
    assert b is not None
    parts = [] if math.isinf(b.lower[k]) else [f"{_num(b.lower[k])} <="]
    parts.append(task.fluent_name(int(b.fluent[k])))
    if not math.isinf(b.upper[k]):
        parts.append(f"<= {_num(b.upper[k])}")
    return " ".join(parts)


def _num(x: float) -> str:
    return str(int(x)) if float(x).is_integer() else repr(float(x))


def _new_value(ne: NumericEffect) -> LinearExpr | None:
    """The fluent's value after ``ne`` as a linear form over the state
    before it; None where it is not linear (a scale by a fluent)."""
    v, j = ne.value, ne.fluent
    if ne.op == "assign":
        return v
    if ne.op in ("increase", "decrease"):
        sign = 1.0 if ne.op == "increase" else -1.0
        terms: dict[int, float] = {j: 1.0}
        for i, c in zip(v.index.tolist(), v.coef.tolist()):
            terms[i] = terms.get(i, 0.0) + sign * c
        keys = sorted(terms)
        return LinearExpr(np.array(keys, dtype=np.int32),
                          np.array([terms[i] for i in keys], dtype=np.float64),
                          sign * v.const)
    if not v.is_constant() or (ne.op == "scale-down" and v.const == 0):
        return None
    factor = v.const if ne.op == "scale-up" else 1.0 / v.const
    return LinearExpr(np.array([j], dtype=np.int32), np.array([factor]), 0.0)


def bound_conditions(task: GroundTask, effect: Effect) -> tuple[NumericCondition, ...]:
    """The derived conditions that keep ``task.bounds`` through ``effect``
    (unconditional numeric effects; a search variant has no other), on the
    state before it; () for a task without bounds."""
    b = task.bounds
    if b is None or not effect.numeric:
        return ()
    where = {int(f): k for k, f in enumerate(b.fluent.tolist())}
    out: list[NumericCondition] = []
    for ne in effect.numeric:
        k = where.get(ne.fluent)
        if k is None:
            continue
        value = _new_value(ne)
        if value is None:
            continue
        text = f"{bound_text(task, k)} after {ne.text or 'the effect'}"
        if not math.isinf(b.lower[k]):
            out.append(NumericCondition(dataclasses.replace(value, const=value.const - b.lower[k]),
                                        ">=", text))
        if not math.isinf(b.upper[k]):
            out.append(NumericCondition(dataclasses.replace(value, const=value.const - b.upper[k]),
                                        "<=", text))
    return tuple(out)
