"""Bindings as arrays: the plain templates of a schema applied to many bindings at once.

Most schemas of real domains (every STRIPS one) have conditions that are
conjunctions of fluent literals and effects without ``when``/``forall``:
their compiled templates (:class:`PlainCondition`, :class:`PlainEffects`)
are argument templates and numeric payloads only.  Applied one binding at a
time they build per action a dozen Python objects (fact keys, frozensets,
effects, a candidate) that numbering then turns into arrays: too slow for
the 207,360 actions of scanalyzer-3d instance 30 (see
docs/tuning.md#grounding-measurements).  Here the same templates are
applied to all the bindings of a schema that one join finds:

* a binding is a row of object *ranks* (an object's place in name order), a
  batch a matrix with one column per parameter (:class:`Ranks`);
* a fact is an integer *code*, its arguments' ranks in mixed radix (the
  radix is the number of objects): an argument template over the matrix is
  a column of codes, and a code becomes a fact number by a binary search in
  the sorted codes of its predicate's facts;
* such a candidate fires as soon as it is built (its relaxed preconditions
  are positive fluent atoms of the fixpoint rule's body, reached when the
  binding is found), so the fixpoint gets from a batch only its adds, in
  the order in which the one-by-one form would queue them;
* numeric effects and durations are computed once per distinct value of
  the parameters they read (their templates are memoized on those);
* the actions are built at the end, sorted by their arguments (rank order
  is name order), each index set a read-only row of one matrix.

The task is the same as with the templates applied one binding at a time;
a schema with another kind of template is grounded that way.
"""

from __future__ import annotations

import itertools
from dataclasses import dataclass

import numpy as np

from planner.grounding import task as T
from planner.grounding.effects import PlainEffects
from planner.grounding.instantiate import PlainCondition
from planner.grounding.linear import Key
from planner.grounding.numbering import EMPTY_CONDITION, EMPTY_EFFECT, Numbering, lin_keys
from planner.grounding.schemas import WHENS, Schema, start_add_predicates

_CODE_LIMIT = 2 ** 62   # codes are int64


class Ranks:
    """Object names in sorted order; bindings as rank matrices, facts as codes."""

    def __init__(self, names) -> None:
        self.names = tuple(sorted(set(names)))
        self.rank = {n: i for i, n in enumerate(self.names)}
        self.radix = max(len(self.names), 1)

    def fits(self, arity: int) -> bool:
        """Whether codes of ``arity`` arguments fit in an int64."""
        return self.radix ** arity < _CODE_LIMIT

    def matrix(self, bindings: list[tuple[str, ...]], width: int) -> np.ndarray:
        """The ranks of ``bindings`` (tuples of ``width`` names), one row each."""
        flat = np.fromiter(map(self.rank.__getitem__, itertools.chain.from_iterable(bindings)),
                           dtype=np.int64, count=len(bindings) * width)
        return flat.reshape(len(bindings), width)

    def codes(self, ranks: np.ndarray, spec: tuple) -> np.ndarray:
        """The codes of an argument template (parameter positions, constants)
        under each row of ``ranks``."""
        code = np.zeros(len(ranks), dtype=np.int64)
        weight = 1
        for x in spec:
            code += (ranks[:, x] if x.__class__ is int else self.rank[x]) * weight
            weight *= self.radix
        return code

    def code(self, args: tuple[str, ...]) -> int | None:
        """The code of ground arguments (None: a name that is no object)."""
        code, weight = 0, 1
        for a in args:
            r = self.rank.get(a)
            if r is None:
                return None
            code += r * weight
            weight *= self.radix
        return code

    def args(self, code: int, arity: int) -> tuple[str, ...]:
        out = []
        for _ in range(arity):
            code, r = divmod(code, self.radix)
            out.append(self.names[r])
        return tuple(out)


@dataclass(frozen=True)
class BulkForm:
    """A schema's plain templates, as the bulk form applies them."""

    schema: Schema
    conditions: tuple[PlainCondition, ...]   # per WHENS
    effects: PlainEffects

    @property
    def adds(self) -> tuple[tuple[str, tuple], ...]:
        """The add literals, start effect first (the order of ``adds_all``)."""
        return self.effects.start[0] + self.effects.end[0]


def bulk_form(s: Schema, ranks: Ranks) -> BulkForm | None:
    """The bulk form of ``s``, or None when a template is not plain or a
    candidate could wait for a fact that its binding does not hold.

    A durative schema's over-all or at-end atom whose predicate it adds at
    its start is no atom of its rule (see :func:`schema_rule`), so such
    candidates may have to wait: they go one by one.
    """
    conditions = tuple(s.residual[w] for w in WHENS)
    if not all(isinstance(c, PlainCondition) for c in conditions) \
            or not isinstance(s.effect, PlainEffects):
        return None
    if s.durative:
        self_added = start_add_predicates(s.effects)
        if any(pred in self_added for c in conditions[1:] for pred, _ in c.pos):
            return None
    specs = [spec for c in conditions for _, spec in c.pos + c.neg]
    specs += [spec for part in (s.effect.start, s.effect.end)
              for lits in part[:2] for _, spec in lits]
    if not ranks.fits(max([len(s.params)] + [len(sp) for sp in specs])):
        return None
    if any(x.__class__ is str and x not in ranks.rank for sp in specs for x in sp):
        return None
    return BulkForm(s, conditions, s.effect)


class Block:
    """The bindings of one schema in bulk form: found batch by batch, built at the end."""

    def __init__(self, form: BulkForm, ranks: Ranks) -> None:
        self.form = form
        self.ranks = ranks
        self.args: list[tuple[str, ...]] = []
        self.chunks: list[np.ndarray] = []

    # ----------------------------------------------------------- fixpoint
    def keep(self, bindings: list[tuple[str, ...]]) -> tuple[np.ndarray, np.ndarray]:
        """``(ranks, mask)``: the bindings as ranks, and which of them give a
        candidate (none when a condition requires and excludes one fact)."""
        R = self.ranks.matrix(bindings, len(self.form.schema.params))
        mask = np.ones(len(bindings), dtype=bool)
        for c in self.form.conditions:
            for pp, ps in c.pos:
                for np_, ns in c.neg:
                    if pp == np_ and len(ps) == len(ns):
                        mask &= self.ranks.codes(R, ps) != self.ranks.codes(R, ns)
        return R, mask

    def add(self, bindings: list[tuple[str, ...]], R: np.ndarray,
            mask: np.ndarray) -> list[Key]:
        """Record the kept bindings; their adds, each once, in the order of
        their first occurrence (binding by binding, literal by literal)."""
        if not mask.all():
            R = R[mask]
            bindings = [b for b, m in zip(bindings, mask.tolist()) if m]
        if not bindings:
            return []
        self.args.extend(bindings)
        self.chunks.append(R)
        self._evaluate_numeric(R, bindings)
        adds = self.form.adds
        first = []
        for col, (pred, spec) in enumerate(adds):
            codes, at = np.unique(self.ranks.codes(R, spec), return_index=True)
            first.extend(zip((at * len(adds) + col).tolist(), itertools.repeat(col),
                             codes.tolist()))
        first.sort()
        out, seen = [], set()
        for _, col, code in first:
            pred, spec = adds[col]
            key = (pred, self.ranks.args(code, len(spec)))
            if key not in seen:
                seen.add(key)
                out.append(key)
        return out

    def _numeric_templates(self) -> list:
        e = self.form.effects
        return list(e.start[2]) + list(e.end[2]) + list(self.form.schema.duration)

    def _evaluate_numeric(self, R: np.ndarray, bindings: list) -> None:
        """Apply the numeric templates now, as the one-by-one form does while
        the fixpoint runs (a non-linear expression raises here)."""
        for template in self._numeric_templates():
            _per_value(template, R, bindings, self.ranks.radix)

    # ----------------------------------------------------------- numbering
    def finish(self) -> None:
        """Sort the bindings by their arguments (as the actions are sorted)."""
        width = len(self.form.schema.params)
        R = (np.concatenate(self.chunks) if self.chunks
             else np.zeros((0, width), dtype=np.int64))
        if width and len(R) > 1:
            order = np.lexsort(R.T[::-1])
            R = R[order]
            self.args = [self.args[i] for i in order.tolist()]
        self.R, self.chunks = R, []
        e = self.form.effects
        self.numeric = [[_per_value(t, R, self.args, self.ranks.radix) for t in part[2]]
                        for part in (e.start, e.end)]
        self.duration = [_per_value(t, R, self.args, self.ranks.radix)
                         for t in self.form.schema.duration]

    def fluent_keys(self):
        """Every fluent key the numeric effects and durations read or change."""
        for part in self.numeric:
            for results, _ in part:
                for key, _, value, _ in results:
                    yield key
                    yield from lin_keys(value)
        for results, _ in self.duration:
            for _, lin in results:
                yield from lin_keys(lin)

    def actions(self, num: Numbering, tables: "FactTables") -> list[T.GroundAction]:
        """The ground actions, in argument order (after :meth:`finish`)."""
        s, R, n = self.form.schema, self.R, len(self.args)
        if n == 0:
            return []
        rows = _RowSets(n)
        conds = []
        for c in self.form.conditions:
            if not c.pos and not c.neg:
                conds.append(itertools.repeat(EMPTY_CONDITION, n))
                continue
            pos = rows.of(tables.ids(R, c.pos, require=True))
            neg = rows.of(tables.ids(R, c.neg, require=False))
            conds.append([T.bulk_condition(p, q, ()) if len(p) or len(q) else EMPTY_CONDITION
                          for p, q in zip(pos, neg)])
        effects = []
        for (adds, dels, _), numeric in zip((self.form.effects.start, self.form.effects.end),
                                            self.numeric):
            if not adds and not dels and not numeric:
                effects.append(itertools.repeat(EMPTY_EFFECT, n))
                continue
            add = rows.of(tables.ids(R, adds, require=True))
            delete = rows.of(tables.ids(R, dels, require=False))
            nums = _per_row([[num._numeric_effect(p) for p in results]
                             for results, _ in numeric], [inv for _, inv in numeric], n)
            effects.append([T.bulk_effect(a, d, m, ()) if len(a) or len(d) or m else EMPTY_EFFECT
                            for a, d, m in zip(add, delete, nums)])
        duration = _per_row([[T.DurationConstraint(op, num.lin(lin)) for op, lin in results]
                             for results, _ in self.duration],
                            [inv for _, inv in self.duration], n)
        GA = T.bulk_action
        name, index, durative = s.name, s.index, s.durative
        return [GA(name, args, index, durative, a, b, c, d, e, dur)
                for args, a, b, c, d, e, dur in zip(self.args, *conds, *effects, duration)]


def _per_value(template, R: np.ndarray, bindings: list, radix: int) -> tuple[list, np.ndarray]:
    """``(results, inverse)``: ``template`` applied once per distinct value of
    the positions it reads (its ``positions``), in the order of their first
    binding; ``results[inverse[i]]`` is its value for binding ``i``."""
    n = len(bindings)
    positions = getattr(template, "positions", None)
    if positions is None:
        return [template(b) for b in bindings], np.arange(n)
    if not positions or n == 0:
        return ([template(bindings[0])] if n else []), np.zeros(n, dtype=np.int64)
    code = np.zeros(n, dtype=np.int64)
    weight = 1
    for p in positions:
        code += R[:, p] * weight
        weight *= radix
    _, first, inverse = np.unique(code, return_index=True, return_inverse=True)
    order = np.argsort(first, kind="stable")      # first occurrence first
    renumber = np.empty_like(order)
    renumber[order] = np.arange(len(order))
    return [template(bindings[i]) for i in first[order].tolist()], renumber[inverse]


def _per_row(values: list[list], inverses: list[np.ndarray], n: int) -> list[tuple]:
    """Per row the tuple of each part's value (parts: ``values[k][inverses[k]]``)."""
    if all(len(vals) == 1 for vals in values):   # one value each: one tuple for all
        return [tuple(vals[0] for vals in values)] * n
    columns = [[vals[i] for i in inv.tolist()] for vals, inv in zip(values, inverses)]
    return list(zip(*columns))


class FactTables:
    """Fact codes to fact numbers, per predicate and arity (built on demand)."""

    def __init__(self, num: Numbering, ranks: Ranks) -> None:
        self.num, self.ranks = num, ranks
        self._by_pred: dict[tuple[str, int], list] = {}
        for key, i in num.fact_id.items():
            self._by_pred.setdefault((key[0], len(key[1])), []).append((key, i))
        self._tables: dict[tuple[str, int], tuple] = {}

    def _table(self, pred: str, arity: int) -> tuple[np.ndarray, np.ndarray, np.ndarray]:
        table = self._tables.get((pred, arity))
        if table is None:
            rows = []
            for key, i in self._by_pred.get((pred, arity), ()):
                code = self.ranks.code(key[1])
                if code is not None:
                    rows.append((code, i, key in self.num.reached))
            rows.sort()
            codes = np.array([r[0] for r in rows], dtype=np.int64)
            ids = np.array([r[1] for r in rows], dtype=np.int64)
            reached = np.array([r[2] for r in rows], dtype=bool)
            table = self._tables[(pred, arity)] = (codes, ids, reached)
        return table

    def ids(self, R: np.ndarray, literals, require: bool) -> np.ndarray:
        """``(rows, literals)`` fact numbers of ``literals`` under ``R``; -1 for a
        fact never reached (a folded negative condition or delete).  With
        ``require`` every fact must be reached (preconditions, adds)."""
        out = np.empty((len(R), len(literals)), dtype=np.int64)
        for col, (pred, spec) in enumerate(literals):
            codes, ids, reached = self._table(pred, len(spec))
            c = self.ranks.codes(R, spec)
            j = np.minimum(np.searchsorted(codes, c), max(len(codes) - 1, 0))
            found = (codes[j] == c) & reached[j] if len(codes) else np.zeros(len(c), bool)
            if require and not found.all():
                raise AssertionError(f"a fact of {pred} is not reached")  # a fixpoint bug
            out[:, col] = np.where(found, ids[j] if len(codes) else -1, -1)
        return out


class _RowSets:
    """Fact-number matrices to per-row sorted sets (read-only int32 arrays).

    A row without gaps or repeats is a view of one sorted matrix; others are
    compacted one by one.  A row equal to the same row of an earlier matrix
    of the same width is that row's array, as the one-by-one numbering
    shares equal sets (scanalyzer's deletes are its preconditions).
    """

    def __init__(self, n: int) -> None:
        self.n = n
        self._done: list[tuple[np.ndarray, list]] = []

    def of(self, ids: np.ndarray) -> list[np.ndarray]:
        n, k = ids.shape
        if k == 0:
            return [T.EMPTY_INDEX] * n
        s = np.sort(ids, axis=1)
        irregular = s[:, 0] < 0
        if k > 1:
            irregular |= (s[:, 1:] == s[:, :-1]).any(axis=1)
        for earlier, rows in self._done:
            if earlier.shape == s.shape:
                same = (earlier == s).all(axis=1)
                if same.all():
                    return rows
        m = T.readonly(s.astype(np.int32))
        out = list(m)
        for i in np.flatnonzero(irregular).tolist():
            row = np.unique(m[i])
            row = row[row >= 0]
            out[i] = T.readonly(row) if len(row) else T.EMPTY_INDEX
        for earlier, rows in self._done:
            if earlier.shape == s.shape:
                for i in np.flatnonzero((earlier == s).all(axis=1)).tolist():
                    out[i] = rows[i]
                break
        self._done.append((s, out))
        return out
