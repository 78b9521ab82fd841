"""What a grounded action reads and writes, which steps may overlap, and how
long a step lasts: the one interference model of the project.

The scheduler (:mod:`planner.plans.schedule`), the validator
(:mod:`planner.plans.validate`) and the genetic planner's kernel compiler
(:mod:`planner.ga.sim.compiled`) all decide from it whether two steps interfere,
so they cannot disagree about it, and the GA layer needs nothing from the
plans layer.

Index spaces: a :class:`Touch` keeps facts and fluents apart (fact
``i``, fluent ``i``); :func:`reads_writes` joins them, facts ``0..F-1`` then
fluents ``F..F+N-1``, the layout of the kernel's arrays.

Commuting fluents (task parallelism on a shared resource level)
    Under PDDL 2.1 (and VAL) two ``increase``/``decrease`` effects on one
    fluent commute, and a condition on a fluent conflicts with a change of it
    only when both fall in the same happening.  So "writes what the other
    reads" is too strict for a fluent like an AUV's ``(battery ?a)``, which
    every task of the vehicle decreases at its end and checks at start and
    end.  A fluent ``f`` is *commuting* (:func:`commuting_fluents`) when,
    over the whole task,

    - every effect on ``f`` is an at-end ``increase``/``decrease`` of a
      non-negative amount (a constant or ``c * ?duration``, ``c >= 0``), all
      moving ``f`` the same way (all down, say);
    - no effect value and no duration reads ``f``;
    - every numeric condition that mentions ``f`` only mentions commuting
      fluents, each on the side where moving it the other way (up, say)
      can only help (``battery - need >= 0`` with battery going down).

    The scheduler's module docstring says how steps sharing only such
    fluents are ordered.
"""

from __future__ import annotations

from collections.abc import Mapping
from dataclasses import dataclass
from operator import attrgetter
from typing import Literal

import numpy as np

from planner.grounding.task import (DURATION, Condition, Effect, GroundAction,
                                    GroundTask, LinearExpr, tables_of)

#: one event of a step: an instantaneous step's "instant", a durative step's
#: "start" and "end", or the check of its over-all condition ("overall")
Part = Literal["instant", "start", "end", "overall"]

ADDITIVE = frozenset({"increase", "decrease"})


def _fluents(expr: LinearExpr) -> list[int]:
    return [int(i) for i in expr.index.tolist() if i >= 0]


def condition_of(action: GroundAction, part: Part) -> Condition:
    """The condition an event of ``action`` checks."""
    if part == "end":
        return action.end
    if part == "overall":
        return action.overall
    return action.start


def effect_of(action: GroundAction, part: Part) -> Effect:
    """The effect an event of ``action`` applies (an invariant check none:
    the start effect is returned, and not used)."""
    return action.end_effect if part == "end" else action.start_effect


@dataclass(frozen=True)
class Touch:
    """What one event reads and writes.

    reads: facts its condition (or a conditional effect's) tests, true or
    false.  adds, dels: facts it may add / delete.  num_reads: fluents its
    conditions, effect values and (at start) duration read.  num_writes:
    fluent -> the effect operators applied to it.
    """

    reads: frozenset[int]
    adds: frozenset[int]
    dels: frozenset[int]
    num_reads: frozenset[int]
    num_writes: Mapping[int, frozenset[str]]


def touch(action: GroundAction, part: Part) -> Touch:
    """What the ``part`` event of ``action`` reads and writes."""
    cond = condition_of(action, part)
    eff = effect_of(action, part)
    reads = set(cond.pos.tolist()) | set(cond.neg.tolist())
    num_reads = {i for c in cond.numeric for i in _fluents(c.expr)}
    if part == "start":
        num_reads |= {i for dc in action.duration for i in _fluents(dc.value)}
    adds, dels = set(eff.add.tolist()), set(eff.delete.tolist())
    writes: dict[int, set[str]] = {}
    effects = [eff]
    for ce in eff.conditional:
        for alt in ce.condition:
            reads |= set(alt.pos.tolist()) | set(alt.neg.tolist())
            num_reads |= {i for c in alt.numeric for i in _fluents(c.expr)}
        effects.append(ce.effect)
    for e in effects:
        adds |= set(e.add.tolist())
        dels |= set(e.delete.tolist())
        for n in e.numeric:
            writes.setdefault(n.fluent, set()).add(n.op)
            num_reads |= set(_fluents(n.value))
    return Touch(frozenset(reads), frozenset(adds), frozenset(dels), frozenset(num_reads),
                 {k: frozenset(v) for k, v in writes.items()})


@dataclass(frozen=True)
class Interference:
    """Why two events interfere (PDDL 2.1's mutex rule, as VAL applies it).

    kind: "adds-tested", "deletes-tested", "adds-deleted" (``first`` adds
    what the other tests / deletes), "changes-read" (``first`` changes a
    fluent the other reads) or "assigns" (both change a fluent and one
    assigns or scales it).  first: 0 or 1, the event that acts.  items:
    the facts or fluents concerned, sorted.
    """

    kind: str
    first: int
    items: tuple[int, ...]


def interference(a: Touch, b: Touch) -> Interference | None:
    """Why events ``a`` and ``b`` may not share a happening, or None: one
    adds or deletes a fact the other tests, one adds what the other deletes,
    one changes a fluent the other reads, or both change a fluent that is
    not only increased/decreased."""
    for first, (x, y) in enumerate(((a, b), (b, a))):
        for kind, both in (("adds-tested", x.adds & y.reads), ("deletes-tested", x.dels & y.reads),
                           ("adds-deleted", x.adds & y.dels),
                           ("changes-read", set(x.num_writes) & y.num_reads)):
            if both:
                return Interference(kind, first, tuple(sorted(both)))
    for i in sorted(set(a.num_writes) & set(b.num_writes)):
        if not (a.num_writes[i] | b.num_writes[i]) <= ADDITIVE:
            return Interference("assigns", 0, (i,))
    return None


def reads_writes(task: GroundTask, a: GroundAction) -> tuple[set[int], set[int]]:
    """The facts (``i``) and fluents (``F + i``) an action reads and writes
    in any of its events: two steps interfere for the scheduler when one
    writes what the other reads or writes.  (The union of :func:`touch` of
    its start, end and over-all events, gathered directly: compiling the
    kernel's arrays asks it for every action, 14,880 on a 20 x 60 mission.)"""
    F = task.num_facts
    r: set[int] = set()
    w: set[int] = set()

    def read(c: Condition) -> None:
        r.update(c.pos.tolist())
        r.update(c.neg.tolist())
        for nc in c.numeric:
            r.update(F + i for i in _fluents(nc.expr))

    for c in (a.start, a.overall, a.end):
        read(c)
    for dc in a.duration:
        r.update(F + i for i in _fluents(dc.value))
    for eff in (a.start_effect, a.end_effect):
        effects = [eff]
        for ce in eff.conditional:
            for alt in ce.condition:
                read(alt)
            effects.append(ce.effect)
        for e in effects:
            w.update(e.add.tolist())
            w.update(e.delete.tolist())
            for n in e.numeric:
                w.add(F + n.fluent)
                r.update(F + i for i in _fluents(n.value))
    return r, w


def _reads_writes_by_touch(task: GroundTask, a: GroundAction) -> tuple[set[int], set[int]]:
    """:func:`reads_writes` from :func:`touch` (its definition; the tests
    check that the two agree)."""
    F = task.num_facts
    r: set[int] = set()
    w: set[int] = set()
    for part in ("start", "end"):
        t = touch(a, part)
        r |= t.reads
        r.update(F + i for i in t.num_reads)
        w |= t.adds | t.dels
        w.update(F + i for i in t.num_writes)
    over = touch(a, "overall")
    r |= over.reads
    r.update(F + i for i in over.num_reads)
    return r, w


def reads_writes_table(task: GroundTask) -> tuple[np.ndarray, np.ndarray]:
    """:func:`reads_writes` of every action at once, as the kernel's
    ``reads, writes: int32[A, k]`` (each row sorted, padded with -1).

    Built from the actions' index arrays joined, one (action, index) pair
    per entry: per-action sets were most of compiling a large mission
    (see docs/tuning.md#grounding-measurements).  For tasks
    without conditional effects (the GA compiles those into variants
    first); ``tests/grounding/test_interference.py`` checks it against
    :func:`reads_writes`."""
    acts, F = task.actions, task.num_facts
    if any(a.start_effect.conditional or a.end_effect.conditional for a in acts):
        raise ValueError("reads_writes_table: conditional effects are not supported")
    value, expr = attrgetter("value"), attrgetter("expr")
    reads = [_owned([get(a) for a in acts]) for get in map(attrgetter, (
        "start.pos", "start.neg", "overall.pos", "overall.neg", "end.pos", "end.neg"))]
    reads += [_fluents_read(acts, F, attrgetter(items), of) for items, of in (
        ("start.numeric", expr), ("overall.numeric", expr), ("end.numeric", expr),
        ("duration", value), ("start_effect.numeric", value), ("end_effect.numeric", value))]
    writes = [_owned([get(a) for a in acts]) for get in map(attrgetter, (
        "start_effect.add", "start_effect.delete", "end_effect.add", "end_effect.delete"))]
    for items in ("start_effect.numeric", "end_effect.numeric"):
        per = [attrgetter(items)(a) for a in acts]
        owner = np.repeat(np.arange(len(acts)), np.fromiter(map(len, per), np.int64, len(per)))
        writes.append((owner, F + np.array([ne.fluent for it in per for ne in it], np.int64)))
    width = F + task.num_fluents
    return _sorted_rows(len(acts), width, reads), _sorted_rows(len(acts), width, writes)


#: the five events of a durative step whose items :func:`snap_parts_table`
#: lists: start reads, start writes, over-all reads, end reads, end writes
SR, SW, IR, ER, EW = range(5)


def snap_parts_table(task: GroundTask) -> np.ndarray:
    """``int32[A, 5, k]``: for every action, the items (facts ``i``, fluents
    ``F + i``) each of its events reads or writes (:data:`SR` ... :data:`EW`;
    each row sorted, padded with -1): what the snap walk of the fitness
    kernel orders happenings by.  The start reads the duration; an effect
    reads the fluents of its values.  For tasks without conditional effects,
    as :func:`reads_writes_table`, whose union of the five it is."""
    acts, F = task.actions, task.num_facts
    if any(a.start_effect.conditional or a.end_effect.conditional for a in acts):
        raise ValueError("snap_parts_table: conditional effects are not supported")
    value, expr = attrgetter("value"), attrgetter("expr")

    def facts(*names: str) -> list[tuple[np.ndarray, np.ndarray]]:
        return [_owned([attrgetter(n)(a) for a in acts]) for n in names]

    def read(*items: tuple[str, object]) -> list[tuple[np.ndarray, np.ndarray]]:
        return [_fluents_read(acts, F, attrgetter(n), of) for n, of in items]

    def written(name: str) -> tuple[np.ndarray, np.ndarray]:
        per = [attrgetter(name)(a) for a in acts]
        owner = np.repeat(np.arange(len(acts)), np.fromiter(map(len, per), np.int64, len(per)))
        return owner, F + np.array([ne.fluent for it in per for ne in it], np.int64)

    parts = [
        facts("start.pos", "start.neg") + read(("start.numeric", expr), ("duration", value),
                                               ("start_effect.numeric", value)),
        facts("start_effect.add", "start_effect.delete") + [written("start_effect.numeric")],
        facts("overall.pos", "overall.neg") + read(("overall.numeric", expr)),
        facts("end.pos", "end.neg") + read(("end.numeric", expr), ("end_effect.numeric", value)),
        facts("end_effect.add", "end_effect.delete") + [written("end_effect.numeric")],
    ]
    width = F + task.num_fluents
    rows = [_sorted_rows(len(acts), width, pairs) for pairs in parts]
    out = np.full((len(acts), 5, max(r.shape[1] for r in rows)), -1, dtype=np.int32)
    for p, r in enumerate(rows):
        out[:, p, :r.shape[1]] = r
    return out


def _owned(arrays: list[np.ndarray]) -> tuple[np.ndarray, np.ndarray]:
    """``(owner, values)``: every entry of ``arrays`` joined, with the index
    of the array it came from."""
    counts = np.fromiter(map(len, arrays), dtype=np.int64, count=len(arrays))
    owner = np.repeat(np.arange(len(arrays)), counts)
    values = np.concatenate(arrays).astype(np.int64) if len(owner) else owner
    return owner, values


def _fluents_read(acts, F: int, items, of) -> tuple[np.ndarray, np.ndarray]:
    """``(action, F + fluent)`` of every fluent that the linear expressions
    ``of(x)`` read, for ``x`` in ``items(a)`` of every action ``a``."""
    per = [items(a) for a in acts]
    owner = np.repeat(np.arange(len(acts)), np.fromiter(map(len, per), np.int64, len(per)))
    which, index = _owned([of(x).index for it in per for x in it])
    keep = index >= 0                       # not ?duration, not total-time
    return owner[which[keep]], F + index[keep]


def _sorted_rows(n: int, width: int, pairs: list[tuple[np.ndarray, np.ndarray]]) -> np.ndarray:
    """``int32[n, k]``: row ``i`` the sorted distinct values paired with
    ``i`` in ``pairs`` (``(rows, values)`` each), padded with -1."""
    keys = np.concatenate([rows * width + values for rows, values in pairs])
    keys.sort()                 # np.unique's hashing is 10x slower here
    keys = keys[np.concatenate([[True], keys[1:] != keys[:-1]])] if len(keys) else keys
    row, value = np.divmod(keys, width)
    counts = np.bincount(row, minlength=n)
    out = np.full((n, max(int(counts.max()) if n else 0, 1)), -1, dtype=np.int32)
    out[row, np.arange(len(keys)) - (np.cumsum(counts) - counts)[row]] = value
    return out


def duration_expr(a: GroundAction) -> LinearExpr | None:
    """The duration a step of ``a`` is given: the ``=`` constraint's value,
    else the first lower bound, else the first upper bound (the shortest
    admissible duration keeps a compressed plan short); None without one."""
    for op in ("=", ">=", "<="):
        for c in a.duration:
            if c.op == op:
                return c.value
    return None


def sequential_duration(a: GroundAction, durative_task: bool) -> LinearExpr:
    """The duration of ``a`` in the compressed sequential plan the GA
    evaluates: :func:`duration_expr`, 1 for a durative action without a
    constraint; an instantaneous action lasts 1 (a unit layer) in an
    instantaneous task and 0 in a durative one."""
    if not a.durative:
        return _ZERO if durative_task else _UNIT
    expr = duration_expr(a)
    return expr if expr is not None else _UNIT


# shared constant durations: one object for every action that has them
# (the kernel compiler keys the durations it lays out by identity)
_ZERO, _UNIT = LinearExpr(const=0.0), LinearExpr(const=1.0)


def _amount_sign(value: LinearExpr) -> int:
    """+1 if ``value`` is >= 0 whatever the duration, -1 if <= 0, else 0."""
    idx, coef = value.index.tolist(), value.coef.tolist()
    if any(i != DURATION for i in idx):
        return 0
    terms = [value.const] + coef
    if all(t >= 0 for t in terms):
        return 1
    if all(t <= 0 for t in terms):
        return -1
    return 0


def commuting_fluents(task: GroundTask) -> frozenset[int]:
    """The fluents (indices ``0..N-1``) whose changes commute with the
    conditions on them (see the module docstring); empty for instantaneous
    tasks.  Computed once per actions tuple (:class:`~planner.grounding.task.ActionTables`:
    the kernel's arrays and the scheduler each ask, see
    docs/tuning.md#grounding-measurements)."""
    tables = tables_of(task)
    if tables.commuting is None:
        tables.commuting = _commuting_fluents(task)
    return tables.commuting


def _commuting_fluents(task: GroundTask) -> frozenset[int]:
    if not task.durative or task.num_fluents == 0:
        return frozenset()
    N = task.num_fluents
    direction = [0] * N          # +1 only up, -1 only down, 0 untouched
    bad = [False] * N
    conds = []
    for a in task.actions:
        if not a.durative:
            for ne in a.start_effect.numeric:
                bad[ne.fluent] = True
        for e, at_end in ((a.start_effect, False), (a.end_effect, True)):
            for ce in e.conditional:
                for ne in ce.effect.numeric:
                    bad[ne.fluent] = True
                for c in ce.condition:
                    for nc in c.numeric:
                        for i in _fluents(nc.expr):
                            bad[i] = True
            for ne in e.numeric:
                for i in _fluents(ne.value):
                    bad[i] = True
                s = _amount_sign(ne.value)
                d = s if ne.op == "increase" else -s if ne.op == "decrease" else 0
                if not at_end or d == 0 or (direction[ne.fluent] not in (0, d)):
                    bad[ne.fluent] = True
                else:
                    direction[ne.fluent] = d
        for c in a.duration:
            for i in _fluents(c.value):
                bad[i] = True
        for c in (a.start, a.overall, a.end):
            conds.extend(c.numeric)
    changed = True
    while changed:
        changed = False
        for nc in conds:
            terms = [(i, k) for i, k in zip(nc.expr.index.tolist(), nc.expr.coef.tolist())
                     if i >= 0]
            if not any(not bad[i] for i, _ in terms):
                continue
            ok = nc.op != "=" and all(not bad[i] for i, _ in terms)
            if ok:
                for i, k in terms:
                    # moving i against its direction (fewer changes applied) must help
                    up_helps = k >= 0 if nc.op in (">=", ">") else k <= 0
                    if direction[i] != 0 and up_helps != (direction[i] < 0):
                        ok = False
            if not ok:
                for i, _ in terms:
                    if not bad[i]:
                        bad[i] = True
                        changed = True
    return frozenset(i for i in range(N) if not bad[i] and direction[i] != 0)


__all__ = ["ADDITIVE", "Interference", "Part", "Touch", "commuting_fluents", "condition_of",
           "duration_expr", "effect_of", "interference", "reads_writes", "reads_writes_table",
           "sequential_duration",
           "touch"]
