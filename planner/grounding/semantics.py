"""State semantics of a grounded task, once, for one state.

This is the readable oracle: the validator executes plans with these
functions, and the genetic planner's vectorised fitness is tested against
them.  A state is a pair ``(facts: bool[F], values: float64[N])``; functions
return new arrays and never change their arguments.

Numeric semantics follow PDDL 2.1: every right-hand side is evaluated in the
state before the happening; a comparison that involves an undefined (NaN)
fluent is false; add effects win over delete effects of the same happening.
A fluent with bounds (:class:`~planner.grounding.task.FluentBounds`) must
lie within them in every state: :func:`outside_bounds`.
"""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np

from planner.grounding.task import (DURATION, TOTAL_TIME, Condition, Effect, FluentBounds,
                                    LinearExpr, NumericCondition, NumericEffect)

#: numeric comparisons use this absolute tolerance, as VAL does for equality
NUMERIC_TOLERANCE = 1e-9
#: times closer than this are one instant (the rounding of sums of starts and
#: durations in doubles; a plan's separations are VAL's tolerance, far above);
#: ``t + TIME_TOLERANCE`` is the first instant after ``t``
TIME_TOLERANCE = 1e-9


@dataclass(frozen=True, eq=False)
class State:
    facts: np.ndarray   # bool[F]
    values: np.ndarray  # float64[N]


def evaluate(expr: LinearExpr, values: np.ndarray, duration: float = float("nan"),
             total_time: float = float("nan")) -> float:
    """The value of a linear expression in a state (NaN if undefined)."""
    total = expr.const
    for i, c in zip(expr.index.tolist(), expr.coef.tolist()):
        if i == DURATION:
            x = duration
        elif i == TOTAL_TIME:
            x = total_time
        else:
            x = values[i]
        total += c * x
    return float(total)


def compare(value: float, op: str) -> bool:
    """``value op 0`` with a small tolerance; False for NaN."""
    if value != value:  # NaN
        return False
    if op == ">=":
        return value >= -NUMERIC_TOLERANCE
    if op == ">":
        return value > NUMERIC_TOLERANCE
    if op == "<=":
        return value <= NUMERIC_TOLERANCE
    if op == "<":
        return value < -NUMERIC_TOLERANCE
    return abs(value) <= NUMERIC_TOLERANCE  # "="


def numeric_holds(cond: NumericCondition, values: np.ndarray,
                  duration: float = float("nan")) -> bool:
    return compare(evaluate(cond.expr, values, duration), cond.op)


def holds(cond: Condition, state: State, duration: float = float("nan")) -> bool:
    """Whether the conjunction ``cond`` holds in ``state``."""
    if not state.facts[cond.pos].all() or state.facts[cond.neg].any():
        return False
    return all(numeric_holds(c, state.values, duration) for c in cond.numeric)


def holds_any(alternatives: tuple[Condition, ...], state: State,
              duration: float = float("nan")) -> bool:
    """Whether a DNF (a tuple of conjunctions) holds; an empty DNF is false."""
    return any(holds(c, state, duration) for c in alternatives)


@dataclass(frozen=True)
class Unsatisfied:
    """What part of a condition fails: facts that should be true but are
    false, facts that should be false but are true, numeric conditions."""

    missing: tuple[int, ...]
    present: tuple[int, ...]
    numeric: tuple[NumericCondition, ...]

    def count(self) -> int:
        return len(self.missing) + len(self.present) + len(self.numeric)


def unsatisfied(cond: Condition, state: State, duration: float = float("nan")) -> Unsatisfied:
    """The parts of ``cond`` that fail in ``state`` (all empty if it holds)."""
    missing = tuple(int(i) for i in cond.pos[~state.facts[cond.pos]])
    present = tuple(int(i) for i in cond.neg[state.facts[cond.neg]])
    numeric = tuple(c for c in cond.numeric if not numeric_holds(c, state.values, duration))
    return Unsatisfied(missing, present, numeric)


def new_value(effect: NumericEffect, values: np.ndarray, duration: float) -> float:
    """The value the fluent gets from one numeric effect (RHS in ``values``)."""
    rhs = evaluate(effect.value, values, duration)
    old = values[effect.fluent]
    if effect.op == "assign":
        return rhs
    if effect.op == "increase":
        return old + rhs
    if effect.op == "decrease":
        return old - rhs
    if effect.op == "scale-up":
        return old * rhs
    return old / rhs if rhs != 0 else float("nan")  # scale-down


def active_parts(effect: Effect, state: State,
                 duration: float = float("nan")) -> list[Effect]:
    """The effect itself plus every conditional part whose condition holds,
    each flattened to an unconditional Effect (conditions read ``state``)."""
    parts = [effect]
    for ce in effect.conditional:
        if holds_any(ce.condition, state, duration):
            parts.append(ce.effect)
    return parts


def apply(effect: Effect, state: State, duration: float = float("nan")) -> State:
    """The state after ``effect`` happens in ``state``."""
    parts = active_parts(effect, state, duration)
    facts = state.facts.copy()
    for p in parts:
        facts[p.delete] = False
    for p in parts:
        facts[p.add] = True
    values = state.values
    numeric = [n for p in parts for n in p.numeric]
    if numeric:
        values = values.copy()
        for n in numeric:
            values[n.fluent] = new_value(n, state.values, duration)
    return State(facts, values)


def outside_bounds(bounds: FluentBounds | None, values: np.ndarray) -> int:
    """The position in ``bounds`` of the first fluent whose value lies
    outside its bounds (with the comparisons' tolerance), or -1.  An
    undefined (NaN) value is not outside: it has no value to keep."""
    if bounds is None or not len(bounds):
        return -1
    v = values[bounds.fluent]
    bad = (v < bounds.lower - NUMERIC_TOLERANCE) | (v > bounds.upper + NUMERIC_TOLERANCE)
    hit = np.flatnonzero(bad)
    return int(hit[0]) if len(hit) else -1
