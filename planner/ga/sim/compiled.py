"""The grounded task as padded numpy arrays, the form the fitness kernel reads.

A :class:`~planner.grounding.task.GroundTask` keeps each condition and effect
as a small index array; the fitness function visits thousands of grounded
actions a generation, so they are laid out once as rectangular arrays padded
with ``-1`` (index arrays gathered per gene beat dense ``A x F`` masks and
compile well with numba: docs/tuning.md#the-simulation-kernels).

Layout (``A`` actions, ``F`` facts, ``N`` fluents)
--------------------------------------------------
- ``cond_pos, cond_neg: int32[A, 3, k]``: the facts that must be true / false
  at start (0), over all (1) and at end (2).
- ``add, delete: int32[A, 2, k]``: the effects at start (0) and at end (1).
  An instantaneous action uses only the start slots.
- Numeric conditions ``expr op 0``: ``ncond_idx: int32[A, 3, c, k]`` with the
  fluent of each term (``N`` stands for ``?duration``), ``ncond_coef``,
  ``ncond_const: float64[A, 3, c]``, ``ncond_op: int8[A, 3, c]`` (:data:`OPS`),
  ``ncond_n: int32[A, 3]`` how many.  A task with bounded fluents
  (``GroundTask.bounds``) has their derived conditions here too
  (:func:`planner.grounding.bounds.bound_conditions`): the kernel keeps the
  bounds as it keeps any numeric condition, with no stage of its own.
- Numeric effects ``fluent op= value``: ``neff_fluent: int32[A, 2, e]``,
  ``neff_op: int8[A, 2, e]`` (:data:`EFFECT_OPS`), ``neff_idx/neff_coef`` the
  linear value, ``neff_const``, ``neff_n: int32[A, 2]``.
- Duration: one linear expression per action (``dur_idx, dur_coef,
  dur_const``); the "=" constraint if there is one, else the first lower
  bound, else the first upper bound (the sequence is compressed, so the
  shortest admissible duration is the natural choice).
- Scheduling: ``reads, writes: int32[A, k]`` over the joint index space
  facts ``0..F-1`` then fluents ``F..F+N-1``.  Two actions interfere when one
  writes what the other reads or writes, except through the commuting
  fluents ``soft: bool[F + N]`` (see :mod:`planner.grounding.interference`).
  ``parts: int32[A, 5, k]``: the same per event of a durative step (start
  reads and writes, over-all reads, end reads and writes), which the snap
  walk orders its happenings by.
- Goal as a DNF: ``goal_pos, goal_neg: int32[G, k]`` and numeric goal
  conditions ``goal_nidx/goal_ncoef/goal_nconst/goal_nop/goal_nn``.
- ``energy_coef: float64[N]``: the per-action energy is the change of
  ``energy_coef . values`` caused by the action (see
  :func:`planner.ga.sim.fitness.energy_terms`); when ``energy_is_duration`` it is
  the action's duration instead.

Conditional effects are not compiled: :func:`compile_task` raises
:class:`~planner.errors.GroundingError` for a task that has them.
"""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np

from planner.errors import GroundingError
from planner.ga.sim import rules
from planner.grounding.bounds import bound_conditions
from planner.grounding.interference import (EW, IR, commuting_fluents, reads_writes_table,
                                            sequential_duration, snap_parts_table)
from planner.grounding.task import (DURATION, TOTAL_TIME, GroundAction, GroundTask,
                                    LinearExpr, NumericCondition, NumericEffect)

#: comparator codes of numeric conditions (the kernel's ``OP_*``)
OPS = {">=": rules.OP_GE, ">": rules.OP_GT, "<=": rules.OP_LE, "<": rules.OP_LT,
       "=": rules.OP_EQ}
#: numeric effect codes (the kernel's ``EFF_*``)
EFFECT_OPS = {"assign": rules.EFF_ASSIGN, "increase": rules.EFF_INCREASE,
              "decrease": rules.EFF_DECREASE, "scale-up": rules.EFF_SCALE_UP,
              "scale-down": rules.EFF_SCALE_DOWN}


@dataclass(frozen=True, eq=False)
class CompiledTask:
    """Padded arrays of one grounded task; see the module docstring."""

    num_facts: int
    num_fluents: int
    durative: bool
    init: np.ndarray
    init_values: np.ndarray
    cond_pos: np.ndarray
    cond_neg: np.ndarray
    add: np.ndarray
    delete: np.ndarray
    ncond_idx: np.ndarray
    ncond_coef: np.ndarray
    ncond_const: np.ndarray
    ncond_op: np.ndarray
    ncond_n: np.ndarray
    neff_fluent: np.ndarray
    neff_op: np.ndarray
    neff_idx: np.ndarray
    neff_coef: np.ndarray
    neff_const: np.ndarray
    neff_n: np.ndarray
    dur_idx: np.ndarray
    dur_coef: np.ndarray
    dur_const: np.ndarray
    reads: np.ndarray
    writes: np.ndarray
    goal_pos: np.ndarray
    goal_neg: np.ndarray
    goal_nidx: np.ndarray
    goal_ncoef: np.ndarray
    goal_nconst: np.ndarray
    goal_nop: np.ndarray
    goal_nn: np.ndarray
    goal_facts: np.ndarray  # bool[F]: facts named positively by some goal alternative
    energy_coef: np.ndarray
    energy_is_duration: bool
    soft: np.ndarray   # bool[F + N]: commuting fluents (interference.commuting_fluents)
    parts: np.ndarray  # int32[A, 5, k]: each event's items (interference.snap_parts_table)
    overlap: np.ndarray   # int8[A]: 1 an end may write what it needs over all, 2 its end
    # writes what some action needs over all, 4 its start makes a fact as some end condition
    # needs it (snap.py's stretch, invariant checks and provider windows)


def _check_unconditional(actions: tuple[GroundAction, ...]) -> None:
    for a in actions:
        if a.start_effect.conditional or a.end_effect.conditional:
            raise GroundingError(
                f"action {a.label} has conditional effects, which the genetic planner's "
                "fitness does not support")


def _ragged_rows(counts: np.ndarray) -> tuple[np.ndarray, np.ndarray]:
    """``(row, col)`` of each item of rows holding ``counts[i]`` items each,
    items numbered row by row: where a flat array of them lands when padded."""
    counts = np.asarray(counts, dtype=np.int64)
    row = np.repeat(np.arange(len(counts)), counts)
    starts = np.cumsum(counts) - counts
    return row, np.arange(len(row)) - starts[row]


def _pad_slots(slots: list[list[np.ndarray]]) -> np.ndarray:
    """``int32[A, S, k]``: ``slots[s][a]`` (a fact set) padded with -1.

    Each slot's sets are joined into one flat array and scattered at once,
    so no per-action row is built in Python (see compile_task)."""
    A, S = len(slots[0]), len(slots)
    counts = [np.fromiter(map(len, col), dtype=np.int64, count=A) for col in slots]
    k = max([int(c.max()) for c in counts if len(c)] + [1])
    out = np.full((A, S, k), -1, dtype=np.int32)
    for s, (col, c) in enumerate(zip(slots, counts)):
        if c.sum():
            row, j = _ragged_rows(c)
            out[row, s, j] = np.concatenate(col)
    return out


class _Terms:
    """The distinct linear terms of a task's numeric conditions, effects or
    durations, each laid out once: items are keyed by identity (grounding
    shares equal ones between actions, and the task keeps them alive while
    it is compiled), the actions then gather their rows from the table.
    Only references are kept per item; the table is built from the
    expressions' arrays joined, not from per-item lists of Python numbers
    (their memory on large missions: docs/tuning.md#the-simulation-kernels)."""

    def __init__(self, num_fluents: int, where: str) -> None:
        self.N, self.where = num_fluents, where
        self._row: dict[int, int] = {}
        self._exprs: list[LinearExpr] = []
        self._ops: list[int] = []
        self._fluents: list[int] = []

    def row(self, x, expr: LinearExpr, op: int = 0, fluent: int = -1) -> int:
        """The table row of item ``x`` (its value ``expr``), added on first sight."""
        r = self._row.get(id(x))
        if r is None:
            r = self._row[id(x)] = len(self._exprs)
            self._exprs.append(expr)
            self._ops.append(op)
            self._fluents.append(fluent)
        return r

    def table(self) -> tuple[np.ndarray, ...]:
        """``idx int32[U, k]`` (-1 padded; ``?duration`` is ``N``), ``coef
        float64[U, k]``, ``const``, ``op int8[U]``, ``fluent int32[U]`` of
        the ``U`` distinct items."""
        exprs, U = self._exprs, len(self._exprs)
        counts = np.fromiter((len(e.index) for e in exprs), dtype=np.int64, count=U)
        k = max(int(counts.max()) if U else 0, 1)
        idx = np.full((U, k), -1, dtype=np.int32)
        coef = np.zeros((U, k), dtype=np.float64)
        if counts.sum():
            flat = np.concatenate([e.index for e in exprs]).astype(np.int64)
            if (flat == TOTAL_TIME).any():
                raise GroundingError(f"total-time cannot appear in {self.where}")
            flat[flat == DURATION] = self.N
            row, j = _ragged_rows(counts)
            idx[row, j] = flat
            coef[row, j] = np.concatenate([e.coef for e in exprs])
        const = np.fromiter((e.const for e in exprs), dtype=np.float64, count=U)
        return (idx, coef, const, np.array(self._ops, dtype=np.int8),
                np.array(self._fluents, dtype=np.int32))


def _numeric_slots(slots: list[list[tuple]], terms: _Terms, item_row) -> tuple[np.ndarray, ...]:
    """Pad ``slots[s][a]`` (the numeric conditions or effects of action
    ``a`` in slot ``s``): ``idx int32[A, S, c, k]``, ``coef``, ``const
    float64[A, S, c]``, ``op int8[A, S, c]``, ``n int32[A, S]`` and
    ``fluent int32[A, S, c]`` (-1 padded); ``item_row(terms, x)`` is the
    table row of item ``x``."""
    A, S = len(slots[0]), len(slots)
    n = np.zeros((A, S), dtype=np.int32)
    rows = []
    for s, col in enumerate(slots):
        n[:, s] = np.fromiter(map(len, col), dtype=np.int32, count=A)
        rows.append(np.array([item_row(terms, x) for items in col for x in items],
                             dtype=np.int64))
    t_idx, t_coef, t_const, t_op, t_fluent = terms.table()
    c, k = max(int(n.max()) if n.size else 0, 1), t_idx.shape[1]
    idx = np.full((A, S, c, k), -1, dtype=np.int32)
    coef = np.zeros((A, S, c, k), dtype=np.float64)
    const = np.zeros((A, S, c), dtype=np.float64)
    op = np.zeros((A, S, c), dtype=np.int8)
    fluent = np.full((A, S, c), -1, dtype=np.int32)
    for s, r in enumerate(rows):
        if len(r):
            a, j = _ragged_rows(n[:, s])
            idx[a, s, j] = t_idx[r]
            coef[a, s, j] = t_coef[r]
            const[a, s, j] = t_const[r]
            op[a, s, j] = t_op[r]
            fluent[a, s, j] = t_fluent[r]
    return idx, coef, const, op, n, fluent


def _condition_row(terms: _Terms, nc: NumericCondition) -> int:
    return terms.row(nc, nc.expr, OPS[nc.op])


def _effect_row(terms: _Terms, ne: NumericEffect) -> int:
    return terms.row(ne, ne.value, EFFECT_OPS[ne.op], ne.fluent)


def _durations(task: GroundTask) -> tuple[np.ndarray, np.ndarray, np.ndarray]:
    """``dur_idx int32[A, k]``, ``dur_coef``, ``dur_const float64[A]``: the
    duration of each action in the compressed sequential plan."""
    terms = _Terms(task.num_fluents, "a duration")
    durative = bool(task.durative)
    rows = np.array([terms.row(d, d) for d in
                     (sequential_duration(a, durative) for a in task.actions)], dtype=np.int64)
    idx, coef, const, _, _ = terms.table()
    return idx[rows], coef[rows], const[rows]


def energy_coefficients(task: GroundTask, energy_fluent: str | None) -> tuple[np.ndarray, bool]:
    """Which fluent combination measures energy (eq. 3 of the paper).

    - ``energy_fluent`` given: the *decrease* of every fluent of that
      function (``fuel``: each satellite's fuel), so coefficients are -1.
    - else a ``:metric`` over fluents: its increase (minimize) or decrease
      (maximize); ``total-time`` terms are left to the makespan.
    - else: durations (for instantaneous actions 1 each, i.e. plan length);
      flagged by the second return value.
    """
    coef = np.zeros(task.num_fluents, dtype=np.float64)
    if energy_fluent is not None:
        names = [f for f, _ in task.fluents]
        hit = [i for i, f in enumerate(names) if f == energy_fluent.lower()]
        if not hit:
            known = sorted(set(names))
            raise GroundingError(f"energy fluent {energy_fluent!r} is not a fluent of the task",
                                 hint=f"numeric fluents: {', '.join(known) or 'none'}")
        coef[hit] = -1.0
        return coef, False
    m = task.metric
    if m is not None:
        sign = 1.0 if m.sense == "minimize" else -1.0
        used = False
        for i, c in zip(m.expr.index.tolist(), m.expr.coef.tolist()):
            if i >= 0:
                coef[i] += sign * c
                used = True
        if used:
            return coef, False
    return coef, True


def _with_bound_conditions(task: GroundTask, conds: list[list]) -> list[list[tuple]]:
    """The numeric conditions per slot and action, with the derived
    conditions that keep ``task.bounds`` (:mod:`planner.grounding.bounds`):
    a start effect's in slot 0, an end effect's in slot 2, each checked in
    the walk's state before that effect.  A task without bounds gets its
    own conditions, the same objects (its arrays are the same)."""
    numeric = [[c.numeric for c in col] for col in conds]
    if task.bounds is None:
        return numeric
    for i, a in enumerate(task.actions):
        numeric[0][i] = numeric[0][i] + bound_conditions(task, a.start_effect)
        if a.durative:
            numeric[2][i] = numeric[2][i] + bound_conditions(task, a.end_effect)
    return numeric


def compile_task(task: GroundTask, energy_fluent: str | None = None) -> CompiledTask:
    """Lay out ``task`` as padded arrays (see the module docstring).

    Built slot by slot from flat arrays and tables of distinct numeric
    items, never per-action Python lists, which dominate the heap of a large
    mission (docs/tuning.md#the-simulation-kernels)."""
    F, N = task.num_facts, task.num_fluents
    acts = task.actions
    _check_unconditional(acts)
    conds = [[a.start for a in acts], [a.overall for a in acts], [a.end for a in acts]]
    effs = [[a.start_effect for a in acts], [a.end_effect for a in acts]]
    cond_pos = _pad_slots([[c.pos for c in col] for col in conds])
    cond_neg = _pad_slots([[c.neg for c in col] for col in conds])
    add = _pad_slots([[e.add for e in col] for col in effs])
    delete = _pad_slots([[e.delete for e in col] for col in effs])
    ncond = _numeric_slots(_with_bound_conditions(task, conds),
                           _Terms(N, "a condition"), _condition_row)
    neff = _numeric_slots([[e.numeric for e in col] for col in effs],
                          _Terms(N, "an effect"), _effect_row)
    del conds, effs
    dur_idx, dur_coef, dur_const = _durations(task)
    reads, writes = reads_writes_table(task)
    soft = np.zeros(F + N, dtype=np.bool_)
    soft[[F + i for i in sorted(commuting_fluents(task))]] = True
    parts = snap_parts_table(task)
    return CompiledTask(
        num_facts=F, num_fluents=N, durative=bool(task.durative),
        cond_pos=cond_pos, cond_neg=cond_neg, add=add, delete=delete,
        ncond_idx=ncond[0], ncond_coef=ncond[1], ncond_const=ncond[2], ncond_op=ncond[3],
        ncond_n=ncond[4],
        neff_fluent=neff[5], neff_op=neff[3], neff_idx=neff[0], neff_coef=neff[1],
        neff_const=neff[2], neff_n=neff[4],
        dur_idx=dur_idx, dur_coef=dur_coef, dur_const=dur_const,
        reads=reads, writes=writes, soft=soft, parts=parts,
        overlap=_overlap(parts, soft, F, add, delete, cond_pos, cond_neg),
        **state_fields(task, energy_fluent))


def _overlap(parts: np.ndarray, soft: np.ndarray, F: int, add: np.ndarray, delete: np.ndarray,
             cond_pos: np.ndarray, cond_neg: np.ndarray) -> np.ndarray:
    """Per action, whether an end may change what it needs over all (1),
    whether its end changes what some action needs over all (2), and
    whether its start makes a fact as some action's end condition needs it
    (4: adds one it needs true, deletes one it needs false): the snap walk's
    stretch, invariant checks and provider windows skip the others
    (:data:`interference.IR`, :data:`interference.EW`, commuting fluents
    included)."""
    width = soft.shape[0]

    def seen(p: int) -> np.ndarray:
        items = parts[:, p, :]
        mask = np.zeros(width + 1, dtype=np.bool_)
        mask[items[items >= 0]] = True
        mask[width] = False
        return mask

    def meets(p: int, mask: np.ndarray) -> np.ndarray:
        items = parts[:, p, :]
        return mask[np.where(items >= 0, items, width)].any(axis=1)

    out = np.zeros(parts.shape[0], dtype=np.int8)
    out[meets(IR, seen(EW))] |= 1
    out[meets(EW, seen(IR))] |= 2

    def needed(table: np.ndarray) -> np.ndarray:
        mask = np.zeros(F + 1, dtype=np.bool_)
        mask[table[table >= 0]] = True
        mask[F] = False
        return mask

    def makes(effect: np.ndarray, mask: np.ndarray) -> np.ndarray:
        return mask[np.where(effect >= 0, effect, F)].any(axis=1)

    at_end_pos, at_end_neg = needed(cond_pos[:, 2, :]), needed(cond_neg[:, 2, :])
    out[makes(add[:, 0, :], at_end_pos) | makes(delete[:, 0, :], at_end_neg)] |= 4
    return out


def state_fields(task: GroundTask, energy_fluent: str | None) -> dict[str, object]:
    """The fields of :class:`CompiledTask` that depend on ``task``'s initial
    state, goal and metric rather than on its actions: a re-plan's restated
    task (:mod:`planner.ga.sim.restated`) swaps only these."""
    F, N = task.num_facts, task.num_fluents
    goal = task.goal
    gnum = _numeric_slots([[g.numeric for g in goal] or [()]], _Terms(N, "the goal"),
                          _condition_row)
    goal_facts = np.zeros(F, dtype=bool)
    for g in goal:
        goal_facts[g.pos] = True
    ecoef, by_dur = energy_coefficients(task, energy_fluent)
    return dict(
        init=np.asarray(task.init, dtype=np.bool_).copy(),
        init_values=np.asarray(task.init_values, dtype=np.float64).copy(),
        goal_pos=_pad_slots([[g.pos for g in goal] or [np.zeros(0, np.int32)]])[:, 0],
        goal_neg=_pad_slots([[g.neg for g in goal] or [np.zeros(0, np.int32)]])[:, 0],
        goal_nidx=gnum[0][:, 0], goal_ncoef=gnum[1][:, 0], goal_nconst=gnum[2][:, 0],
        goal_nop=gnum[3][:, 0], goal_nn=gnum[4][:, 0],
        goal_facts=goal_facts, energy_coef=ecoef, energy_is_duration=by_dur)


def actions_by_item(table: np.ndarray, F: int) -> tuple[np.ndarray, np.ndarray]:
    """The actions by item of ``table`` (int[A, ...], each action's items,
    -1 padded: the facts it adds or deletes, the fluents it changes), as a
    CSR: ``ptr`` (int64[F + 1]) where each item's actions start in ``act``
    (int32, each item's ascending, no repeats)."""
    A = table.shape[0]
    flat = table.reshape(A, -1)
    a_idx = np.repeat(np.arange(A, dtype=np.int32), flat.shape[1])
    f_idx = flat.ravel()
    keep = f_idx >= 0
    # the (fact, action) pairs sorted and unique, as one int64 key each (a
    # 2-column np.unique sorts rows as records, much slower)
    key = np.unique(f_idx[keep].astype(np.int64) * max(A, 1) + a_idx[keep])
    f, a = np.divmod(key, max(A, 1))
    ptr = np.zeros(F + 1, dtype=np.int64)
    np.add.at(ptr, f + 1, 1)
    return np.cumsum(ptr), a.astype(np.int32)
