"""The fixpoint's candidates, held as arrays of fact numbers until numbering.

A candidate (:class:`~planner.grounding.schemas.Cand`) holds its facts in
frozensets and dicts, several hundred bytes each: most of grounding's peak
on a large mission (see docs/tuning.md#grounding-measurements), and the heap
they left behind stayed in the process's memory.  A :class:`CandStore` keeps a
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
from itertools import accumulate, chain

import numpy as np

from planner.grounding import task as T
from planner.grounding.linear import Key
from planner.grounding.numbering import (EMPTY_CONDITION, EMPTY_EFFECT, Numbering,
                                         cand_fluents, lin_keys)
from planner.grounding.schemas import Cand, Schema

SEGMENTS = 10   # start/overall/end pos and neg, start/end add and delete


class _Numbers(dict):
    """Fact key -> provisional number, a new key numbered on first lookup."""

    def __init__(self) -> None:
        super().__init__()
        self.keys: list[Key] = []

    def __missing__(self, key: Key) -> int:
        p = self[key] = len(self.keys)
        self.keys.append(key)
        return p


class CandStore:
    """Candidates by number, in the order added (see the module docstring)."""

    def __init__(self) -> None:
        self._pid = _Numbers()
        self._number = self._pid.__getitem__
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
        ends = self._ends
        s, o, e, se, ee = c.start, c.overall, c.end, c.start_effect, c.end_effect
        if whole or s.static or o.static or e.static or se.conditional or ee.conditional:
            self._rest.append(c)
            ends.extend([ends[-1]] * SEGMENTS)
            return i
        segments = (s.pos, s.neg, o.pos, o.neg, e.pos, e.neg, se.add, se.delete, ee.add,
                    ee.delete)
        self._ids.extend(map(self._number, chain.from_iterable(segments)))
        at = accumulate(map(len, segments), initial=ends[-1])
        next(at)
        ends.extend(at)
        if s.num or o.num or e.num or se.numeric or ee.numeric or c.duration:
            self._rest.append((s.num, o.num, e.num, tuple(se.numeric), tuple(ee.numeric),
                               c.duration))
        else:
            self._rest.append(None)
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
        candidates and every candidate's numeric parts are dropped from the
        store as they are built)."""
        keys = self._pid.keys
        fid = [num.fact_id.get(k, -1) for k in keys].__getitem__
        reached = num.reached
        live = [k in reached for k in keys].__getitem__
        ids, ends = self._ids, self._ends
        index = num.index

        def pair(j: int) -> tuple[np.ndarray, np.ndarray] | None:
            """Segments j (all facts) and j + 1 (the reached ones), as index
            arrays; None when both are empty."""
            a, b, c = ends[j], ends[j + 1], ends[j + 2]
            if a == c:
                return None
            first = index(list(map(fid, ids[a:b]))) if a < b else T.EMPTY_INDEX
            if b == c:
                return first, T.EMPTY_INDEX
            second = ids[b:c]
            if not all(map(live, second)):
                second = [p for p in second if live(p)]
            return first, index(list(map(fid, second)))

        def condition(j: int, nums: tuple) -> T.Condition:
            got = pair(j)
            if got is None or (not len(got[0]) and not len(got[1])):
                if not nums:
                    return EMPTY_CONDITION
                got = (T.EMPTY_INDEX, T.EMPTY_INDEX)
            return num.make_condition(got[0], got[1], nums)

        def effect(j: int, numeric: tuple) -> T.Effect:
            numeric = num._part_tuple(map(num._numeric_effect, numeric)) if numeric else ()
            got = pair(j)
            if got is None or (not len(got[0]) and not len(got[1])):
                if not numeric:
                    return EMPTY_EFFECT
                got = (T.EMPTY_INDEX, T.EMPTY_INDEX)
            return num.make_effect(got[0], got[1], numeric)

        out = []
        no_rest = ((),) * 6
        action = T.bulk_action
        for i in kept:
            rest = self._rest[i]
            self._rest[i] = None    # freed once built: the actions reuse its memory
            if rest.__class__ is Cand:
                out.append(num.action(rest, schemas[rest.schema].durative))
                continue
            s_num, o_num, e_num, s_eff, e_eff, duration = rest or no_rest
            si = self.schema[i]
            b = SEGMENTS * i
            s = schemas[si]
            out.append(action(s.name, self.args[i], si, s.durative, condition(b, s_num),
                              condition(b + 2, o_num), condition(b + 4, e_num),
                              effect(b + 6, s_eff), effect(b + 8, e_eff),
                              num.duration(duration)))
        return out

