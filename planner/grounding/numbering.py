"""Numbering: key-based candidates to the index arrays of a GroundTask.

Facts and fluents are numbered in sorted order (so the same input always
gives the same arrays); equal index sets, linear expressions and numeric
parts are built once and shared (they are immutable), and so are equal
conditions, effects and durations: equal parts are the same objects, so
they are keyed by identity (the caches keep them alive).
"""

from __future__ import annotations

import numpy as np

from planner.grounding import task as T
from planner.grounding.effects import Eff
from planner.grounding.linear import DURATION_KEY, TOTAL_TIME_KEY, Key, Lin
from planner.grounding.normalize import EMPTY, Conj, NumCond
from planner.grounding.schemas import Cand

EMPTY_CONDITION = T.Condition()
EMPTY_EFFECT = T.Effect()


class Numbering:
    """Converts key-based records to index arrays of the task."""

    def __init__(self, facts: list[Key], fluents: list[Key], reached: set[Key]):
        self.fact_id = {k: i for i, k in enumerate(facts)}
        self.fluent_id = {k: i for i, k in enumerate(fluents)}
        self.reached = reached
        self._lin_cache: dict[Lin, T.LinearExpr] = {}
        self._ids_cache: dict[tuple[int, ...], np.ndarray] = {}
        self._num_cache: dict = {}   # equal numeric parts share one (immutable) object
        # equal conditions, effects, durations and tuples of numeric parts
        self._conditions: dict = {}
        self._effects: dict = {}
        self._durations: dict = {}
        self._parts: dict = {}

    def ids(self, keys) -> np.ndarray:
        """Sorted fact indices as a read-only int32 array (equal sets share one)."""
        if not keys:
            return T.EMPTY_INDEX
        return self.index(list(map(self.fact_id.__getitem__, keys)))

    def index(self, ids: list[int]) -> np.ndarray:
        """Fact indices ``ids`` sorted, as a read-only int32 array (equal
        sets share one)."""
        if not ids:
            return T.EMPTY_INDEX
        t = tuple(sorted(ids))
        arr = self._ids_cache.get(t)
        if arr is None:
            arr = self._ids_cache[t] = T.readonly(np.array(t, dtype=np.int32))
        return arr

    def action(self, c: Cand, durative: bool) -> T.GroundAction:
        """The ground action of candidate ``c``."""
        return T.GroundAction(
            name=c.name, args=c.args, schema=c.schema, durative=durative,
            start=self.condition(c.start), overall=self.condition(c.overall),
            end=self.condition(c.end), start_effect=self.effect(c.start_effect),
            end_effect=self.effect(c.end_effect),
            duration=self.duration(c.duration))

    def duration(self, duration: tuple) -> tuple[T.DurationConstraint, ...]:
        """The duration constraints of ``((op, Lin), ...)``."""
        if not duration:
            return ()
        parts = tuple((op, self.lin(lin)) for op, lin in duration)
        got = self._durations.get(parts)
        if got is None:
            got = self._durations[parts] = tuple(T.DurationConstraint(op, e) for op, e in parts)
        return got

    def make_condition(self, pos: np.ndarray, neg: np.ndarray, nums) -> T.Condition:
        """The condition of index arrays ``pos``, ``neg`` (from :meth:`index`)
        and grounded numeric comparisons ``nums``."""
        numeric = self._part_tuple(map(self._numeric_condition, nums)) if nums else ()
        key = (id(pos), id(neg), numeric)
        got = self._conditions.get(key)
        if got is None:
            got = self._conditions[key] = T.bulk_condition(pos, neg, numeric)
        return got

    def make_effect(self, add: np.ndarray, delete: np.ndarray, numeric: tuple,
                    conditional: tuple = ()) -> T.Effect:
        """The effect of index arrays ``add``, ``delete``, numeric effects
        and conditional ones (from this numbering)."""
        if conditional:
            return T.Effect(add, delete, numeric, conditional)
        key = (id(add), id(delete), numeric)
        got = self._effects.get(key)
        if got is None:
            got = self._effects[key] = T.bulk_effect(add, delete, numeric, ())
        return got

    def _part_tuple(self, parts) -> tuple:
        t = tuple(parts)
        return self._parts.setdefault(t, t)

    def lin(self, lin: Lin) -> T.LinearExpr:
        cached = self._lin_cache.get(lin)
        if cached is None:
            cached = self._lin_cache[lin] = self._make_lin(lin)
        return cached

    def _make_lin(self, lin: Lin) -> T.LinearExpr:
        if not lin.terms:
            return T.LinearExpr(const=lin.const)
        index = []
        for k, _ in lin.terms:
            if k == DURATION_KEY:
                index.append(T.DURATION)
            elif k == TOTAL_TIME_KEY:
                index.append(T.TOTAL_TIME)
            else:
                index.append(self.fluent_id[k])
        return T.LinearExpr(T.readonly(np.array(index, dtype=np.int32)),
                            T.readonly(np.array([c for _, c in lin.terms], dtype=np.float64)),
                            lin.const)

    def condition(self, c: Conj, fold_neg: bool = True) -> T.Condition:
        """The condition of a conjunction; with ``fold_neg``, negative facts
        that can never be reached (always false) are left out."""
        if c is EMPTY:
            return EMPTY_CONDITION
        if not c.neg:
            neg = ()
        else:
            neg = [k for k in c.neg if k in self.reached] if fold_neg else list(c.neg)
        if not c.pos and not neg and not c.num:
            return EMPTY_CONDITION
        return self.make_condition(self.ids(c.pos), self.ids(neg), c.num)

    def _numeric_condition(self, n: NumCond) -> T.NumericCondition:
        cached = self._num_cache.get(n)
        if cached is None:
            cached = self._num_cache[n] = T.NumericCondition(self.lin(n.lin), n.op, n.text)
        return cached

    def _numeric_effect(self, payload: tuple) -> T.NumericEffect:
        cached = self._num_cache.get(payload)
        if cached is None:
            key, op, value, text = payload
            cached = self._num_cache[payload] = T.NumericEffect(
                self.fluent_id[key], op, self.lin(value), text)
        return cached

    def effect(self, e: Eff, top: bool = True) -> T.Effect:
        """The effect; deletes of facts never reached and conditional effects
        whose conditions can never hold are left out."""
        numeric = self._part_tuple(map(self._numeric_effect, e.numeric)) if e.numeric else ()
        conditional = []
        if top and e.conditional:
            for alts, sub in e.conditional.items():
                kept = tuple(self.condition(a) for a in alts
                             if all(k in self.reached for k in a.pos))
                if not kept:
                    continue
                inner = self.effect(sub, top=False)
                if inner.is_empty():
                    continue
                conditional.append(T.ConditionalEffect(kept, inner))
        reached = self.reached
        delete = [k for k in e.delete if k in reached] if e.delete else ()
        if not e.add and not delete and not numeric and not conditional:
            return EMPTY_EFFECT
        return self.make_effect(self.ids(e.add), self.ids(delete), numeric, tuple(conditional))


def lin_keys(lin: Lin):
    """The fluent keys of a linear expression (not ?duration, total-time)."""
    return (k for k in lin.keys() if k not in (DURATION_KEY, TOTAL_TIME_KEY))


def cand_fluents(c: Cand):
    """Every fluent key a candidate reads or changes."""
    for conj in (c.start, c.overall, c.end):
        for n in conj.num:
            yield from lin_keys(n.lin)
    for eff in (c.start_effect, c.end_effect):
        for sub in (eff, *eff.conditional.values()):
            for key, _, value, _ in sub.numeric:
                yield key
                yield from lin_keys(value)
        for alts in eff.conditional:
            for a in alts:
                for n in a.num:
                    yield from lin_keys(n.lin)
    for _, lin in c.duration:
        yield from lin_keys(lin)
