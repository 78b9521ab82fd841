"""Formulas to negation normal form, and ground formulas to DNF.

Grounding works in two steps.  Lifted formulas are first put in negation
normal form (:func:`nnf`): ``(imply a b)`` becomes ``(or (not a) b)``,
negations are pushed down to atoms (De Morgan, ``not exists = forall not``),
and a negated comparison becomes the opposite comparison.  Then, per
binding of the parameters, the grounder instantiates the NNF into a small
*ground formula* (tuples, below) in which static atoms, equality and
constant comparisons are already evaluated, and :func:`dnf` turns it into a
disjunction of conjunctions, each of which becomes one action variant.

Ground formulas::

    TRUE, FALSE
    ("L", fact_key, positive)       a literal on a fluent fact
    ("N", NumCond)                  a numeric comparison ``lin op 0``
    ("S", text, positive, value)    a static literal kept for explanations
    ("A", parts) / ("O", parts)     and / or

The DNF can grow exponentially; :func:`dnf` stops at ``limit`` terms.
"""

from __future__ import annotations

from dataclasses import dataclass

from planner.grounding.linear import Key, Lin
from planner.pddl.model import (And, Atom, Comparison, Exists, Forall, Formula, Imply, Not,
                                Or)

_FLIP = {"<": ">=", "<=": ">", ">": "<=", ">=": "<"}


def nnf(f: Formula, negated: bool = False) -> Formula:
    """``f`` (or ``not f``) in negation normal form, without ``imply``.

    Only atoms carry a ``Not``; comparisons never do.
    """
    if isinstance(f, Atom):
        return Not(f, span=f.span) if negated else f
    if isinstance(f, Not):
        return nnf(f.arg, not negated)
    if isinstance(f, And):
        parts = tuple(nnf(p, negated) for p in f.parts)
        return Or(parts, span=f.span) if negated else And(parts, span=f.span)
    if isinstance(f, Or):
        parts = tuple(nnf(p, negated) for p in f.parts)
        return And(parts, span=f.span) if negated else Or(parts, span=f.span)
    if isinstance(f, Imply):
        if negated:
            return And((nnf(f.antecedent), nnf(f.consequent, True)), span=f.span)
        return Or((nnf(f.antecedent, True), nnf(f.consequent)), span=f.span)
    if isinstance(f, Exists):
        body = nnf(f.body, negated)
        return (Forall if negated else Exists)(f.variables, body, span=f.span)
    if isinstance(f, Forall):
        body = nnf(f.body, negated)
        return (Exists if negated else Forall)(f.variables, body, span=f.span)
    if isinstance(f, Comparison):
        if not negated:
            return f
        if f.op == "=":
            return Or((Comparison("<", f.lhs, f.rhs, span=f.span),
                       Comparison(">", f.lhs, f.rhs, span=f.span)), span=f.span)
        return Comparison(_FLIP[f.op], f.lhs, f.rhs, span=f.span)
    raise TypeError(f"not a formula: {f!r}")


def conjuncts(f: Formula) -> list[Formula]:
    """The top-level conjuncts of an NNF formula (nested ``and`` flattened)."""
    if isinstance(f, And):
        out: list[Formula] = []
        for p in f.parts:
            out.extend(conjuncts(p))
        return out
    return [f]


# ------------------------------------------------------------ ground formulas
TRUE = ("T",)
FALSE = ("F",)


@dataclass(frozen=True)
class NumCond:
    """A ground numeric comparison ``lin op 0`` with its source text."""

    op: str
    lin: Lin
    text: str


def g_and(parts: list) -> tuple:
    """The conjunction of ground formulas, simplified."""
    kept = []
    for p in parts:
        if p is FALSE or p == FALSE:
            return FALSE
        if p == TRUE:
            continue
        if p[0] == "A":
            kept.extend(p[1])
        else:
            kept.append(p)
    if not kept:
        return TRUE
    if len(kept) == 1:
        return kept[0]
    return ("A", tuple(kept))


def g_or(parts: list) -> tuple:
    """The disjunction of ground formulas, simplified."""
    kept = []
    for p in parts:
        if p == TRUE:
            return TRUE
        if p == FALSE:
            continue
        if p[0] == "O":
            kept.extend(p[1])
        else:
            kept.append(p)
    if not kept:
        return FALSE
    if len(kept) == 1:
        return kept[0]
    return ("O", tuple(kept))


@dataclass(frozen=True)
class Conj:
    """A ground conjunction: facts true, facts false, numeric conditions,
    and (explanations only) static literals as ``(text, positive, value)``."""

    pos: frozenset[Key] = frozenset()
    neg: frozenset[Key] = frozenset()
    num: tuple[NumCond, ...] = ()
    static: tuple[tuple[str, bool, bool], ...] = ()

    def merge(self, other: "Conj") -> "Conj | None":
        """The conjunction of both, or None when it is contradictory."""
        pos = self.pos | other.pos
        neg = self.neg | other.neg
        if not pos.isdisjoint(neg):
            return None
        num = self.num + tuple(n for n in other.num if n not in self.num)
        return Conj(pos, neg, num, self.static + other.static)

    def implies(self, other: "Conj") -> bool:
        """True when every part of ``other`` is in ``self`` (self is stronger)."""
        return (other.pos <= self.pos and other.neg <= self.neg
                and all(n in self.num for n in other.num)
                and all(s in self.static for s in other.static))


EMPTY = Conj()


class DNFTooLarge(Exception):
    """Raised by :func:`dnf` when the limit is exceeded (the caller names the schema)."""

    def __init__(self, size: int) -> None:
        super().__init__(size)
        self.size = size


def _literal_conj(g: tuple) -> Conj:
    kind = g[0]
    if kind == "L":
        return Conj(pos=frozenset((g[1],))) if g[2] else Conj(neg=frozenset((g[1],)))
    if kind == "N":
        return Conj(num=(g[1],))
    return Conj(static=((g[1], g[2], g[3]),))


def dnf(g: tuple, limit: int = 10_000) -> list[Conj]:
    """A ground formula as a list of conjunctions (empty list = false).

    Contradictory conjunctions are dropped, duplicates and conjunctions
    implied by a weaker one (absorption) are removed; the order is
    deterministic (it follows the formula).
    """
    kind = g[0]
    if kind == "T":
        return [EMPTY]
    if kind == "F":
        return []
    if kind in ("L", "N", "S"):
        return [_literal_conj(g)]
    if kind == "A":
        base = EMPTY
        complex_parts = []
        for p in g[1]:
            if p[0] in ("L", "N", "S"):
                merged = base.merge(_literal_conj(p))
                if merged is None:
                    return []
                base = merged
            else:
                complex_parts.append(p)
        result = [base]
        for p in complex_parts:
            alts = dnf(p, limit)
            if len(result) * len(alts) > limit:
                raise DNFTooLarge(len(result) * len(alts))
            result = [m for a in result for b in alts if (m := a.merge(b)) is not None]
            if not result:
                return []
        return _simplify(result)
    if kind == "O":
        result: list[Conj] = []
        for p in g[1]:
            result.extend(dnf(p, limit))
            if len(result) > limit:
                raise DNFTooLarge(len(result))
        return _simplify(result)
    raise TypeError(f"not a ground formula: {g!r}")


def _simplify(conjs: list[Conj]) -> list[Conj]:
    unique = list(dict.fromkeys(conjs))
    if len(unique) <= 1 or len(unique) > 200:
        return unique
    kept = []
    for i, c in enumerate(unique):
        if not any(j != i and c.implies(d) and not (d.implies(c) and j > i)
                   for j, d in enumerate(unique)):
            kept.append(c)
    return kept
