"""Linear numeric expressions while grounding.

A grounded numeric expression is kept as ``const + sum(coef * x)`` over
*keys*: a fluent key ``(function, args)``, or one of the pseudo keys
:data:`DURATION_KEY` (``?duration``) and :data:`TOTAL_TIME_KEY`
(``total-time``).  Static functions are replaced by their values as the
expression is built, so a product or quotient is linear as soon as one side
folds to a number; anything else is refused, with the span of the offending
expression, rather than approximated.

Each expression also carries its grounded source text (static functions
shown as numbers) for messages: ``(>= (fuel satellite0) 35.01)``.
"""

from __future__ import annotations

import math
from dataclasses import dataclass
from typing import Callable

from planner.errors import GroundingError
from planner.pddl.model import (BinaryOp, DurationRef, FluentRef, Negate, NumExpr, Number,
                                TotalTime)

Key = tuple[str, tuple[str, ...]]
DURATION_KEY: Key = ("#duration", ())
TOTAL_TIME_KEY: Key = ("#total-time", ())


def fmt_number(v: float) -> str:
    """A number as PDDL writes it: ``5`` rather than ``5.0``; NaN as ``undefined``."""
    if v != v:
        return "undefined"
    if math.isinf(v):
        return "inf" if v > 0 else "-inf"
    if v == int(v) and abs(v) < 1e15:
        return str(int(v))
    return repr(float(v))


@dataclass(frozen=True, slots=True)
class Lin:
    """``const + sum(coef * key)``; ``terms`` sorted by key, no zero coefficient."""

    terms: tuple[tuple[Key, float], ...]
    const: float
    text: str

    def is_constant(self) -> bool:
        return not self.terms

    def keys(self) -> tuple[Key, ...]:
        return tuple(k for k, _ in self.terms)


def _combine(a: Lin, b: Lin, sign: float, text: str) -> Lin:
    acc: dict[Key, float] = dict(a.terms)
    for k, c in b.terms:
        acc[k] = acc.get(k, 0.0) + sign * c
    terms = tuple(sorted((k, c) for k, c in acc.items() if c != 0.0))
    return Lin(terms, a.const + sign * b.const, text)


def _scale(a: Lin, factor: float, text: str) -> Lin:
    if factor != factor:
        return Lin((), float("nan"), text)
    terms = tuple((k, c * factor) for k, c in a.terms if c * factor != 0.0)
    return Lin(terms, a.const * factor, text)


def _const(value: float) -> Lin:
    return Lin((), value, fmt_number(value))


def linearize(expr: NumExpr, resolve: Callable[[object], str],
              static_value: Callable[[Key], float | None]) -> Lin:
    """The linear form of ``expr`` under a binding.

    Parameters
    ----------
    expr:
        A lifted numeric expression.
    resolve:
        Maps a :class:`Variable` or :class:`Constant` term to an object name.
    static_value:
        For a fluent key, its value if the function is static (NaN when the
        static value is undefined), or None when it is a fluent.

    Raises
    ------
    GroundingError
        For a product or quotient of two non-constant expressions.
    """
    if isinstance(expr, Number):
        return _const(float(expr.value))
    if isinstance(expr, FluentRef):
        key = (expr.function, tuple(resolve(t) for t in expr.args))
        value = static_value(key)
        if value is not None:
            return _const(value)
        text = "(" + " ".join((key[0],) + key[1]) + ")"
        return Lin(((key, 1.0),), 0.0, text)
    if isinstance(expr, DurationRef):
        return Lin(((DURATION_KEY, 1.0),), 0.0, "?duration")
    if isinstance(expr, TotalTime):
        return Lin(((TOTAL_TIME_KEY, 1.0),), 0.0, "total-time")
    if isinstance(expr, Negate):
        a = linearize(expr.arg, resolve, static_value)
        if a.is_constant():
            return _const(-a.const)
        return _scale(a, -1.0, f"(- {a.text})")
    if isinstance(expr, BinaryOp):
        a = linearize(expr.lhs, resolve, static_value)
        b = linearize(expr.rhs, resolve, static_value)
        if not a.terms and not b.terms:     # folded: its own text is the number's
            return _const(_fold(expr.op, a.const, b.const))
        text = f"({expr.op} {a.text} {b.text})"
        if expr.op == "+":
            return _combine(a, b, 1.0, text)
        if expr.op == "-":
            return _combine(a, b, -1.0, text)
        if expr.op == "*":
            if a.is_constant():
                return _scale(b, a.const, text)
            if b.is_constant():
                return _scale(a, b.const, text)
        if expr.op == "/" and b.is_constant():
            return _scale(a, 1.0 / b.const if b.const != 0 else float("nan"), text)
        raise GroundingError(
            f"non-linear numeric expression {text} is not supported: a product or "
            "quotient needs one side that is a number or a static function",
            span=expr.span,
            hint="rewrite the expression so that only one factor changes during the plan")
    raise GroundingError(f"unknown numeric expression {expr!r}",
                         span=getattr(expr, "span", None))


def _fold(op: str, a: float, b: float) -> float:
    if op == "+":
        return a + b
    if op == "-":
        return a - b
    if op == "*":
        return a * b
    return a / b if b != 0 else float("nan")


def difference(a: Lin, b: Lin) -> Lin:
    """``a - b`` (the text is left to the caller)."""
    return _combine(a, b, -1.0, f"(- {a.text} {b.text})")
