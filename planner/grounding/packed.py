"""The fixpoint's candidates, held as arrays of fact numbers until numbering.

A candidate (:class:`~planner.grounding.schemas.Cand`) holds its facts in
frozensets and dicts, several hundred bytes each: at 40 AUVs x 120 tasks the
94,520 candidates were 130 MB, most of grounding's peak, and the heap they
left behind stayed in the process's memory.  A :class:`CandStore` keeps a
candidate's ten fact sets (the positive and negative facts of its three
conditions, the adds and deletes of its two effects) as provisional fact
numbers in one flat array, and only its numeric parts and duration as the
objects they already are (shared through the templates' memos).  The ground
actions are built from it exactly as :class:`Numbering` builds them from
candidates: the same index arrays, in the same order.

A candidate with conditional effects or static literals is kept whole, as
are the derived rules' pseudo candidates (read back by the grounder).
"""

from __future__ import annotations

from array import array

from planner.grounding import task as T
from planner.grounding.linear import Key
from planner.grounding.numbering import (EMPTY_CONDITION, EMPTY_EFFECT, Numbering,
                                         cand_fluents, lin_keys)
from planner.grounding.schemas import Cand, Schema

SEGMENTS = 10   # start/overall/end pos and neg, start/end add and delete


def _segments(c: Cand) -> tuple:
    s, o, e, se, ee = c.start, c.overall, c.end, c.start_effect, c.end_effect
    return (s.pos, s.neg, o.pos, o.neg, e.pos, e.neg, se.add, se.delete, ee.add, ee.delete)


def _packable(c: Cand) -> bool:
    return (not c.start.static and not c.overall.static and not c.end.static
            and not c.start_effect.conditional and not c.end_effect.conditional)


class CandStore:
    """Candidates by number, in the order added (see the module docstring)."""

    def __init__(self) -> None:
        self._pid: dict[Key, int] = {}     # fact key -> provisional number
        self._keys: list[Key] = []
        self._ids = array("I")             # every packed candidate's segments in turn
        self._ends = array("I", [0])       # SEGMENTS ends into _ids per candidate
        self.schema = array("i")
        self.args: list[tuple[str, ...]] = []
        #: per candidate: the Cand when kept whole; else None, or its numeric
        #: parts and duration ``(start num, overall num, end num, start numeric,
        #: end numeric, duration)`` when it has any
        self._rest: list = []

    def __len__(self) -> int:
        return len(self.args)

    def add(self, c: Cand, whole: bool = False) -> int:
        """Store ``c`` (packed unless ``whole`` or not packable); its number."""
        i = len(self.args)
        self.schema.append(c.schema)
        self.args.append(c.args)
        ids, ends = self._ids, self._ends
        if whole or not _packable(c):
            self._rest.append(c)
            ends.extend([len(ids)] * SEGMENTS)
            return i
        pid, keys = self._pid, self._keys
        for part in _segments(c):
            for k in part:
                p = pid.get(k)
                if p is None:
                    p = pid[k] = len(keys)
                    keys.append(k)
                ids.append(p)
            ends.append(len(ids))
        rest = (c.start.num, c.overall.num, c.end.num, tuple(c.start_effect.numeric),
                tuple(c.end_effect.numeric), c.duration)
        self._rest.append(rest if any(rest) else None)
        return i

    def whole(self, i: int) -> Cand | None:
        """Candidate ``i`` when it was kept whole, else None."""
        rest = self._rest[i]
        return rest if rest.__class__ is Cand else None

    def fluents(self, i: int):
        """Every fluent key candidate ``i`` reads or changes (as ``cand_fluents``)."""
        rest = self._rest[i]
        if rest is None:
            return
        if rest.__class__ is Cand:
            yield from cand_fluents(rest)
            return
        s_num, o_num, e_num, s_eff, e_eff, duration = rest
        for nums in (s_num, o_num, e_num):
            for n in nums:
                yield from lin_keys(n.lin)
        for numeric in (s_eff, e_eff):
            for key, _, value, _ in numeric:
                yield key
                yield from lin_keys(value)
        for _, lin in duration:
            yield from lin_keys(lin)

    def actions(self, kept: list[int], num: Numbering,
                schemas: list[Schema]) -> list[T.GroundAction]:
        """The ground actions of candidates ``kept``, in its order, as
        :meth:`Numbering.action` makes them from the candidates (whole
        candidates are dropped from the store as they are built)."""
        fid = [num.fact_id.get(k, -1) for k in self._keys]
        reached = num.reached
        live = [k in reached for k in self._keys]
        ids, ends = self._ids, self._ends
        index = num.index

        def facts(j: int, only_reached: bool) -> list[int]:
            seg = ids[ends[j]:ends[j + 1]]
            if only_reached:
                return [fid[p] for p in seg if live[p]]
            return [fid[p] for p in seg]

        def condition(j: int, nums: tuple) -> T.Condition:
            pos, neg = facts(j, False), facts(j + 1, True)
            if not pos and not neg and not nums:
                return EMPTY_CONDITION
            return num.make_condition(index(pos), index(neg), nums)

        def effect(j: int, numeric: tuple) -> T.Effect:
            numeric = num._part_tuple(map(num._numeric_effect, numeric)) if numeric else ()
            add, delete = facts(j, False), facts(j + 1, True)
            if not add and not delete and not numeric:
                return EMPTY_EFFECT
            return num.make_effect(index(add), index(delete), numeric)

        out = []
        no_rest = ((),) * 6
        for i in kept:
            rest = self._rest[i]
            self._rest[i] = None    # a whole candidate is freed once built
            if rest.__class__ is Cand:
                out.append(num.action(rest, schemas[rest.schema].durative))
                continue
            s_num, o_num, e_num, s_eff, e_eff, duration = rest or no_rest
            si = self.schema[i]
            b = SEGMENTS * i
            out.append(T.GroundAction(
                name=schemas[si].name, args=self.args[i], schema=si,
                durative=schemas[si].durative, start=condition(b, s_num),
                overall=condition(b + 2, o_num), end=condition(b + 4, e_num),
                start_effect=effect(b + 6, s_eff), end_effect=effect(b + 8, e_eff),
                duration=num.duration(duration)))
        return out

