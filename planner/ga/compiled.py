"""The grounded task as padded numpy arrays, the form the fitness kernel reads.

A :class:`~planner.grounding.task.GroundTask` keeps each condition and effect
as a small index array; the fitness function visits thousands of grounded
actions a generation, so they are laid out once as rectangular arrays padded
with ``-1`` (DESIGN.md's probe: index arrays gathered per gene beat dense
``A x F`` masks by 3x, and compile well with numba).

Layout (``A`` actions, ``F`` facts, ``N`` fluents)
--------------------------------------------------
- ``cond_pos, cond_neg: int32[A, 3, k]``: the facts that must be true / false
  at start (0), over all (1) and at end (2).
- ``add, delete: int32[A, 2, k]``: the effects at start (0) and at end (1).
  An instantaneous action uses only the start slots.
- Numeric conditions ``expr op 0``: ``ncond_idx: int32[A, 3, c, k]`` with the
  fluent of each term (``N`` stands for ``?duration``), ``ncond_coef``,
  ``ncond_const: float64[A, 3, c]``, ``ncond_op: int8[A, 3, c]`` (:data:`OPS`),
  ``ncond_n: int32[A, 3]`` how many.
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
- Goal as a DNF: ``goal_pos, goal_neg: int32[G, k]`` and numeric goal
  conditions ``goal_nidx/goal_ncoef/goal_nconst/goal_nop/goal_nn``.
- ``energy_coef: float64[N]``: the per-action energy is the change of
  ``energy_coef . values`` caused by the action (see
  :func:`planner.ga.fitness.energy_terms`); when ``energy_is_duration`` it is
  the action's duration instead.

Conditional effects are not compiled: :func:`compile_task` raises
:class:`~planner.errors.GroundingError` for a task that has them.
"""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np

from planner.errors import GroundingError
from planner.ga import kernel
from planner.grounding.interference import commuting_fluents, reads_writes, sequential_duration
from planner.grounding.task import (DURATION, TOTAL_TIME, Condition, GroundAction,
                                    GroundTask, LinearExpr)

#: comparator codes of numeric conditions (the kernel's ``OP_*``)
OPS = {">=": kernel.OP_GE, ">": kernel.OP_GT, "<=": kernel.OP_LE, "<": kernel.OP_LT,
       "=": kernel.OP_EQ}
#: numeric effect codes (the kernel's ``EFF_*``)
EFFECT_OPS = {"assign": kernel.EFF_ASSIGN, "increase": kernel.EFF_INCREASE,
              "decrease": kernel.EFF_DECREASE, "scale-up": kernel.EFF_SCALE_UP,
              "scale-down": kernel.EFF_SCALE_DOWN}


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
    soft: np.ndarray = None  # bool[F + N]: commuting fluents (interference.commuting_fluents)

    def __post_init__(self) -> None:
        if self.soft is None:
            object.__setattr__(self, "soft",
                               np.zeros(self.num_facts + self.num_fluents, dtype=np.bool_))


def _pad(rows: list[np.ndarray], width: int | None = None, fill: int = -1,
         dtype=np.int32) -> np.ndarray:
    w = max([len(r) for r in rows] + [1]) if width is None else width
    out = np.full((len(rows), w), fill, dtype=dtype)
    for i, r in enumerate(rows):
        out[i, :len(r)] = r
    return out


def _lin_terms(expr: LinearExpr, n: int, where: str) -> tuple[list[int], list[float]]:
    idx, coef = [], []
    for i, c in zip(expr.index.tolist(), expr.coef.tolist()):
        if i == TOTAL_TIME:
            raise GroundingError(f"total-time cannot appear in {where}")
        idx.append(n if i == DURATION else int(i))
        coef.append(float(c))
    return idx, coef


def _conditions(a: GroundAction) -> tuple[Condition, Condition, Condition]:
    return a.start, a.overall, a.end


def _numeric_block(lists: list[list[list[tuple[list[int], list[float], float, int]]]],
                   slots: int):
    """Pad nested lists [action][slot][item] of (idx, coef, const, op)."""
    A = len(lists)
    c = max([len(s) for per in lists for s in per] + [1])
    k = max([len(it[0]) for per in lists for s in per for it in s] + [1])
    idx = np.full((A, slots, c, k), -1, dtype=np.int32)
    coef = np.zeros((A, slots, c, k), dtype=np.float64)
    const = np.zeros((A, slots, c), dtype=np.float64)
    op = np.zeros((A, slots, c), dtype=np.int8)
    n = np.zeros((A, slots), dtype=np.int32)
    for a, per in enumerate(lists):
        for s, items in enumerate(per):
            n[a, s] = len(items)
            for j, (ii, cc, k0, o) in enumerate(items):
                idx[a, s, j, :len(ii)] = ii
                coef[a, s, j, :len(cc)] = cc
                const[a, s, j] = k0
                op[a, s, j] = o
    return idx, coef, const, op, n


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


def compile_task(task: GroundTask, energy_fluent: str | None = None) -> CompiledTask:
    """Lay out ``task`` as padded arrays (see the module docstring)."""
    F, N = task.num_facts, task.num_fluents
    acts = task.actions
    cpos, cneg, adds, dels = [], [], [], []
    ncond_lists, neff_lists = [], []
    fl, fo = [], []
    durs = []
    reads, writes = [], []
    # The per-action lists are held until the arrays are padded at the end:
    # equal parts share one entry (numbering shares the numeric conditions
    # and effects, keyed here by identity; index sets by value): on a 40 x 120
    # mission (94,520 actions) the lists took 170 MB, now 90 MB (peak RSS of
    # compiling 541 -> 463 MB).  The arrays are the same.
    terms: dict = {}
    index_sets: dict = {}

    def numeric_terms(x, expr: LinearExpr, op: int, where: str) -> tuple:
        t = terms.get(id(x))
        if t is None:
            t = terms[id(x)] = (*_lin_terms(expr, N, where), expr.const, op)
        return t

    def index_set(values) -> np.ndarray:
        key = tuple(sorted(values))
        arr = index_sets.get(key)
        if arr is None:
            arr = index_sets[key] = np.array(key, dtype=np.int32)
        return arr

    for a in acts:
        conds = _conditions(a)
        effs = (a.start_effect, a.end_effect)
        for e in effs:
            if e.conditional:
                raise GroundingError(
                    f"action {a.label} has conditional effects, which the genetic planner's "
                    "fitness does not support")
        cpos.append([c.pos for c in conds])
        cneg.append([c.neg for c in conds])
        adds.append([e.add for e in effs])
        dels.append([e.delete for e in effs])
        ncond_lists.append([[numeric_terms(nc, nc.expr, OPS[nc.op], "a condition")
                             for nc in c.numeric] for c in conds])
        per_eff = []
        fl_a, fo_a = [], []
        for e in effs:
            items, fls, ops = [], [], []
            for ne in e.numeric:
                items.append(numeric_terms(ne, ne.value, EFFECT_OPS[ne.op], "an effect"))
                fls.append(ne.fluent)
                ops.append(EFFECT_OPS[ne.op])
            per_eff.append(items)
            fl_a.append(fls)
            fo_a.append(ops)
        neff_lists.append(per_eff)
        fl.append(fl_a)
        fo.append(fo_a)
        d = sequential_duration(a, bool(task.durative))
        durs.append((*_lin_terms(d, N, "a duration"), d.const))
        r, w = reads_writes(task, a)
        reads.append(index_set(r))
        writes.append(index_set(w))

    def pad3(lists, slots):
        k = max([len(x) for per in lists for x in per] + [1])
        out = np.full((len(lists), slots, k), -1, dtype=np.int32)
        for i, per in enumerate(lists):
            for s, x in enumerate(per):
                out[i, s, :len(x)] = x
        return out

    A = len(acts)
    ncond = _numeric_block(ncond_lists, 3)
    neff = _numeric_block(neff_lists, 2)
    e = neff[0].shape[2]
    neff_fluent = np.full((A, 2, e), -1, dtype=np.int32)
    for i in range(A):
        for s in range(2):
            neff_fluent[i, s, :len(fl[i][s])] = fl[i][s]
    kd = max([len(d[0]) for d in durs] + [1])
    dur_idx = np.full((A, kd), -1, dtype=np.int32)
    dur_coef = np.zeros((A, kd))
    dur_const = np.zeros(A)
    for i, (ii, cc, k0) in enumerate(durs):
        dur_idx[i, :len(ii)] = ii
        dur_coef[i, :len(cc)] = cc
        dur_const[i] = k0

    goal = task.goal
    gnum = _numeric_block([[[(*_lin_terms(nc.expr, N, "the goal"), nc.expr.const, OPS[nc.op])
                             for nc in g.numeric]] for g in goal] or [[[]]], 1)
    goal_facts = np.zeros(F, dtype=bool)
    for g in goal:
        goal_facts[g.pos] = True
    ecoef, by_dur = energy_coefficients(task, energy_fluent)
    soft = np.zeros(F + N, dtype=np.bool_)
    soft[[F + i for i in sorted(commuting_fluents(task))]] = True
    return CompiledTask(
        num_facts=F, num_fluents=N, durative=bool(task.durative),
        init=np.asarray(task.init, dtype=np.bool_).copy(),
        init_values=np.asarray(task.init_values, dtype=np.float64).copy(),
        cond_pos=pad3(cpos, 3), cond_neg=pad3(cneg, 3), add=pad3(adds, 2), delete=pad3(dels, 2),
        ncond_idx=ncond[0], ncond_coef=ncond[1], ncond_const=ncond[2], ncond_op=ncond[3],
        ncond_n=ncond[4],
        neff_fluent=neff_fluent, neff_op=neff[3], neff_idx=neff[0], neff_coef=neff[1],
        neff_const=neff[2], neff_n=neff[4],
        dur_idx=dur_idx, dur_coef=dur_coef, dur_const=dur_const,
        reads=_pad(reads), writes=_pad(writes),
        goal_pos=_pad([g.pos for g in goal] or [np.zeros(0, np.int32)]),
        goal_neg=_pad([g.neg for g in goal] or [np.zeros(0, np.int32)]),
        goal_nidx=gnum[0][:, 0], goal_ncoef=gnum[1][:, 0], goal_nconst=gnum[2][:, 0],
        goal_nop=gnum[3][:, 0], goal_nn=gnum[4][:, 0],
        goal_facts=goal_facts, energy_coef=ecoef, energy_is_duration=by_dur, soft=soft)
