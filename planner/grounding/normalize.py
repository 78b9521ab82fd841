"""Formulas to negation normal form, and ground formulas to DNF.

Grounding works in two steps.  Lifted formulas are first put in negation
normal form (:func:`nnf`): ``(imply a b)`` becomes ``(or (not a) b)``,
negations are pushed down to atoms (De Morgan, ``not exists = forall not``),
and a negated comparison becomes the opposite comparison.  Then, per
binding of the parameters, the grounder instantiates the NNF into a small
*ground formula* (tuples, below) in which static atoms, equality and
constant comparisons are already evaluated, and :func:`dnf` turns it into a
disjunction of conjunctions, each of which becomes one action variant.

Ground formulas (named tuples, told apart by their type)::

    TRUE, FALSE                     the two constants (compare with ``is``)
    Lit(key, positive)              a literal on a fluent fact
    NumCond(op, lin, text)          a numeric comparison ``lin op 0``
    StaticLit(text, positive, value)  a static literal kept for explanations
    AllOf(parts) / AnyOf(parts)     and / or

The DNF can grow exponentially; :func:`dnf` stops at ``limit`` terms.
"""

from __future__ import annotations

from dataclasses import dataclass
from typing import NamedTuple, Union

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
class Truth(NamedTuple):
    """A constant ground formula: use the two instances :data:`TRUE` and :data:`FALSE`."""

    value: bool


TRUE = Truth(True)
FALSE = Truth(False)


class Lit(NamedTuple):
    """A literal on a fluent fact."""

    key: Key
    positive: bool


class StaticLit(NamedTuple):
    """A static literal kept for explanations, with its truth ``value``."""

    text: str
    positive: bool
    value: bool


@dataclass(frozen=True, slots=True)
class NumCond:
    """A ground numeric comparison ``lin op 0`` with its source text."""

    op: str
    lin: Lin
    text: str


class AllOf(NamedTuple):
    """The conjunction of ground formulas (two or more, none an ``AllOf``)."""

    parts: tuple


class AnyOf(NamedTuple):
    """The disjunction of ground formulas (two or more, none an ``AnyOf``)."""

    parts: tuple


GroundFormula = Union[Truth, Lit, StaticLit, NumCond, AllOf, AnyOf]


def g_and(parts: list) -> GroundFormula:
    """The conjunction of ground formulas, simplified."""
    kept = []
    for p in parts:
        if p is FALSE:
            return FALSE
        if p is TRUE:
            continue
        if p.__class__ is AllOf:
            kept.extend(p.parts)
        else:
            kept.append(p)
    if not kept:
        return TRUE
    if len(kept) == 1:
        return kept[0]
    return AllOf(tuple(kept))


def g_or(parts: list) -> GroundFormula:
    """The disjunction of ground formulas, simplified."""
    kept = []
    for p in parts:
        if p is TRUE:
            return TRUE
        if p is FALSE:
            continue
        if p.__class__ is AnyOf:
            kept.extend(p.parts)
        else:
            kept.append(p)
    if not kept:
        return FALSE
    if len(kept) == 1:
        return kept[0]
    return AnyOf(tuple(kept))


@dataclass(frozen=True, slots=True)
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


_LITERALS = (Lit, NumCond, StaticLit)
_NO_KEYS: frozenset = frozenset()


def _literals_conj(lits) -> Conj | None:
    """The conjunction of literals, or None when it is contradictory."""
    pos = []
    neg = []
    num = []
    static = []
    for g in lits:
        cls = g.__class__
        if cls is Lit:
            (pos if g.positive else neg).append(g.key)
        elif cls is NumCond:
            num.append(g)
        else:
            static.append(tuple(g))
    # one shared empty set: most conjunctions have no negative fact (216 bytes each)
    pos_s = frozenset(pos) if pos else _NO_KEYS
    neg_s = frozenset(neg) if neg else _NO_KEYS
    if not pos_s.isdisjoint(neg_s):
        return None
    return Conj(pos_s, neg_s, tuple(dict.fromkeys(num)), tuple(static))


def dnf(g: GroundFormula, limit: int = 10_000) -> list[Conj]:
    """A ground formula as a list of conjunctions (empty list = false).

    Contradictory conjunctions are dropped, duplicates and conjunctions
    implied by a weaker one (absorption) are removed; the order is
    deterministic (it follows the formula).
    """
    cls = g.__class__
    if g is TRUE:
        return [EMPTY]
    if g is FALSE:
        return []
    if cls in _LITERALS:
        return [_literals_conj((g,))]
    if cls is AllOf:
        lits = []
        complex_parts = []
        for p in g.parts:
            (lits if p.__class__ in _LITERALS else complex_parts).append(p)
        base = _literals_conj(lits)
        if base is None:
            return []
        if not complex_parts:
            return [base]
        result = [base]
        for p in complex_parts:
            alts = dnf(p, limit)
            if len(result) * len(alts) > limit:
                raise DNFTooLarge(len(result) * len(alts))
            result = [m for a in result for b in alts if (m := a.merge(b)) is not None]
            if not result:
                return []
        return _simplify(result)
    if cls is AnyOf:
        result: list[Conj] = []
        for p in g.parts:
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
