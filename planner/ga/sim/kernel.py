"""The compiled fitness kernel: simulate every chromosome of a population.

One call walks each row of the population gene by gene (numba compiles the
loops; nothing here runs per gene in Python).  The semantics are those of
:mod:`planner.grounding.semantics`, on the "compressed" sequential plan:

- an instantaneous step checks its condition, then applies its effect;
- a durative step checks its start condition (state ``s0``), applies its
  start effect (``s1``), checks its over-all and end conditions in ``s1``,
  then applies its end effect;
- a step whose conditions fail counts one penalty per unsatisfied fact or
  numeric condition (start ones as preconditions, over-all/end ones as
  postconditions) and is skipped: the state is as before the step.

Every applied step is also scheduled: it starts at the latest end of the
earlier applied steps it interferes with (one writes a fact or fluent the
other reads or writes), plus ``eps``; steps that share only commuting
fluents (an AUV's battery) overlap, their ends in sequence order — the
ordered rule of the scheduler of the plans layer (whose final schedule may be
tighter still, after checking with the validator).

:func:`evaluate_rows` walks the genes and calls small stages over named
bundles of arrays (:class:`Conditions`, :class:`Effects`, :class:`Timing`,
:class:`Goal` in, :class:`Out` out, :class:`Snapshots`, :class:`Work`).  The
stages allocate nothing and are compiled without reference counting or a
Python wrapper (``_nrt=False``, ``no_cpython_wrapper``), and numba compiles
each stage once.  A call copies its bundles' array descriptors, so the
step (:func:`_step`) and the helpers it calls several times
(:func:`_unsat`, :func:`_apply`, :func:`_undo`) are inlined; see
docs/design.md for what made the compile and the staged calls slow.
"""

from __future__ import annotations

import sys
from typing import NamedTuple

import numpy as np
from numba import njit

from planner.ga.sim import kernel22
# the step's rules (shared with kernel22); the codes and TOL are read as kernel.* too
from planner.ga.sim.rules import (EFF_ASSIGN, EFF_DECREASE, EFF_INCREASE, EFF_SCALE_DOWN,
                                  EFF_SCALE_UP, F_MISSING, F_NONE, F_NUMERIC, F_PRESENT,
                                  F_STRUCT, OP_EQ, OP_GE, OP_GT, OP_LE, OP_LT, TOL, _apply,
                                  _cmp, _lin, _undo, _unsat)
from planner.grounding.semantics import TIME_TOLERANCE

#: two scores (sums of weighted terms: an insertion's, a fitness cost) closer
#: than this are equal: the rounding of their sums, not an improvement
SCORE_TOLERANCE = 1e-9


def _load_numba_without_blas() -> None:
    """Load numba's array library with scipy's BLAS hidden.  Numba imports
    ``scipy.linalg`` when it first compiles or loads a cached function, only
    to offer ``np.dot`` and kin, which no kernel here uses; that import is
    about a second of every run's start (when scipy is installed, as
    unified-planning's engines install it).  Nothing changes for a process
    that imported either module already, and scipy imports normally later."""
    blas = "scipy.linalg.cython_blas"
    if blas in sys.modules or "numba.np.arraymath" in sys.modules:
        return
    sys.modules[blas] = None   # makes ``import scipy.linalg.cython_blas`` fail
    try:
        import numba.np.arraymath  # noqa: F401
    finally:
        del sys.modules[blas]


_load_numba_without_blas()

#: about how long a cold compile of the search kernels takes (seconds of
#: wall time), for the first run's notice: ``python bench/bench_compile.py
#: --runs 3``, 2026-12-24, quiet 2-core machine (load 1): the whole first
#: run 5.4-5.5 s wall, 8.0 s of processor time (the run and the child
#: compiling on the second core, :mod:`planner.ga.warmup`, share it); 3.9 s
#: before the step was inlined into evaluate_rows (whose walk it made 1.8
#: times faster on a 20 x 60 mission), 8.8 s on 2026-12-21
COMPILE_SECONDS = 6

# columns of the counts matrix; the first N_HARD are the hard penalties
C_PRE, C_POST, C_GOAL, C_NO_AGENT, C_ORPHAN, C_UNBOUND, C_IDLE, C_APPLIED, C_USED, C_USEFUL = range(10)
N_COUNTS = 10
N_HARD = 6



@njit(cache=True, no_cpython_wrapper=True, no_cfunc_wrapper=True, _nrt=False)
def _copy(dst, src):
    """dst[:len(src)] = src as a loop: numba compiles a slice assignment with
    its broadcasting and shape-error machinery, which made up about a fifth
    of the kernel's cold compile."""
    for i in range(src.shape[0]):
        dst[i] = src[i]


@njit(cache=True, no_cpython_wrapper=True, no_cfunc_wrapper=True, _nrt=False)
def _fill(dst, v):
    """dst[:] = v as a loop (see :func:`_copy`)."""
    for i in range(dst.shape[0]):
        dst[i] = v


class Conditions(NamedTuple):
    """The actions' conditions, slot 0 at start, 1 over all, 2 at end
    (layout: :mod:`planner.ga.compiled`)."""

    pos: np.ndarray      # int32[A, 3, k] facts that must hold
    neg: np.ndarray      # int32[A, 3, k] facts that must not
    nidx: np.ndarray     # int32[A, 3, c, k] numeric ``expr op 0``: fluent of each term
    ncoef: np.ndarray    # float64[A, 3, c, k]
    nconst: np.ndarray   # float64[A, 3, c]
    nop: np.ndarray      # int8[A, 3, c] OP_*
    nn: np.ndarray       # int32[A, 3] how many numeric conditions


class Effects(NamedTuple):
    """The actions' effects, slot 0 at start, 1 at end."""

    add: np.ndarray      # int32[A, 2, k]
    delete: np.ndarray   # int32[A, 2, k]
    fluent: np.ndarray   # int32[A, 2, e] numeric ``fluent op= value``
    op: np.ndarray       # int8[A, 2, e] EFF_*
    idx: np.ndarray      # int32[A, 2, e, k] the value's terms
    coef: np.ndarray     # float64[A, 2, e, k]
    const: np.ndarray    # float64[A, 2, e]
    n: np.ndarray        # int32[A, 2] how many numeric effects
    energy_coef: np.ndarray   # float64[N]: energy = energy_coef . values


class Timing(NamedTuple):
    """Durations and interference, for scheduling each applied step."""

    dur_idx: np.ndarray     # int32[A, k] the duration as a linear expression
    dur_coef: np.ndarray    # float64[A, k]
    dur_const: np.ndarray   # float64[A]
    reads: np.ndarray       # int32[A, k] over facts 0..F-1, fluents F..F+N-1
    writes: np.ndarray      # int32[A, k]
    soft: np.ndarray        # bool[F + N] commuting fluents


class Goal(NamedTuple):
    """The goal as a DNF of alternatives (the fewest unmet parts count)."""

    pos: np.ndarray      # int32[G, k]
    neg: np.ndarray      # int32[G, k]
    nidx: np.ndarray     # int32[G, c, k]
    ncoef: np.ndarray    # float64[G, c, k]
    nconst: np.ndarray   # float64[G, c]
    nop: np.ndarray      # int8[G, c]
    nn: np.ndarray       # int32[G]
    mask: np.ndarray     # bool[F + N] facts and fluents a goal names


class Out(NamedTuple):
    """What :func:`evaluate_rows` writes, one row per population row."""

    counts: np.ndarray          # int32[P, N_COUNTS]
    makespan: np.ndarray        # float64[P]
    sum_agent_time: np.ndarray  # float64[P]
    energy: np.ndarray          # float64[P]
    fail: np.ndarray            # int32[P, 4] (position, kind, fact, agent)
    final_facts: np.ndarray     # bool[P, F]
    fail_facts: np.ndarray      # bool[P, F]
    agent_ends: np.ndarray      # float64[P, n_agents]


class Snapshots(NamedTuple):
    """The walk's state before each gene ``j`` of one base row (and after
    the last), for the rows that share a prefix with it; :func:`snapshots`
    allocates them."""

    facts: np.ndarray       # bool[L + 1, F]
    values: np.ndarray      # float64[L + 1, N + 1]
    lw: np.ndarray          # float64[L + 1, F + N] last write end per fact / fluent
    la: np.ndarray          # float64[L + 1, F + N] last access end
    producer: np.ndarray    # int32[L + 1, F + N] agent of the last write
    agent: np.ndarray       # float64[L + 1, 3, n_agents] end, used, useful
    counts: np.ndarray      # int32[L + 1, N_COUNTS]
    soft_end: np.ndarray    # float64[L + 1, F + N]
    soft_cnt: np.ndarray    # int32[L + 1, F + N]
    scal: np.ndarray        # float64[L + 1, 4] agent, seen an agent, steps, energy
    soft_q: np.ndarray      # int32[F + N, L] the base's steps per commuting fluent
    steps: np.ndarray       # float64[2, L] the base's step starts and ends


def snapshots(F: int, N: int, n_agents: int, L: int) -> Snapshots:
    """Room for the snapshots of an ``L``-gene base row; ``L`` = 0 gives the
    placeholders of a call that records none (the kernel only reads them)."""
    n = L + 1
    return Snapshots(
        np.zeros((n, F), dtype=np.bool_), np.zeros((n, N + 1)), np.zeros((n, F + N)),
        np.zeros((n, F + N)), np.zeros((n, F + N), dtype=np.int32), np.zeros((n, 3, n_agents)),
        np.zeros((n, N_COUNTS), dtype=np.int32), np.zeros((n, F + N)),
        np.zeros((n, F + N), dtype=np.int32), np.zeros((n, 4)),
        np.zeros((F + N, max(L, 1)), dtype=np.int32), np.zeros((2, max(L, 1))))


class Work(NamedTuple):
    """One row's walk state (reused from row to row)."""

    facts: np.ndarray       # bool[F]
    values: np.ndarray      # float64[N + 1], the last one ``?duration``
    lw: np.ndarray          # float64[F + N] end of the last step writing it
    la: np.ndarray          # float64[F + N] end of the last step touching it
    producer: np.ndarray    # int32[F + N] agent of its last writer
    agent_end: np.ndarray   # float64[n_agents]
    used: np.ndarray        # bool[n_agents] has an applied step
    useful: np.ndarray      # bool[n_agents] some other agent or the goal needs it
    tmp: np.ndarray         # float64[e] new fluent values of one effect
    undo_f: np.ndarray      # int32[k] facts a start effect changed
    undo_fv: np.ndarray     # bool[k] their old values
    undo_n: np.ndarray      # int32[e] fluents it changed
    undo_nv: np.ndarray     # float64[e] their old values
    first: np.ndarray       # int32[2] kind and fact of the first failing part
    st_start: np.ndarray    # float64[L] start of each step on a commuting fluent
    st_end: np.ndarray      # float64[L] its end
    soft_q: np.ndarray      # int32[F + N, L] those steps, per commuting fluent
    soft_cnt: np.ndarray    # int32[F + N] how many
    soft_end: np.ndarray    # float64[F + N] the latest end among them
    seen_q: np.ndarray      # int64[L] stamp of the last gathering that saw a step
    w_ev: np.ndarray        # float64[4 L] eps windows: event times
    w_off: np.ndarray       # float64[4 L] and offsets


def work(F: int, N: int, L: int, n_agents: int, n_eff: int, n_undo: int) -> Work:
    """Room for :func:`evaluate_rows`'s walk of ``L``-gene rows (``n_eff``:
    the most numeric effects of an action slot, at least 1; ``n_undo``: the
    most facts one effect slot changes).  Allocated in Python, not in the
    kernel: numba compiles each allocation's own code, a second of the first
    run's compile."""
    return Work(np.empty(F, dtype=np.bool_), np.empty(N + 1), np.empty(F + N),
                np.empty(F + N), np.empty(F + N, dtype=np.int32), np.empty(n_agents),
                np.empty(n_agents, dtype=np.bool_), np.empty(n_agents, dtype=np.bool_),
                np.empty(n_eff), np.empty(n_undo, dtype=np.int32),
                np.empty(n_undo, dtype=np.bool_), np.empty(n_eff, dtype=np.int32),
                np.empty(n_eff), np.zeros(2, dtype=np.int32), np.empty(L), np.empty(L),
                np.empty((F + N, L), dtype=np.int32), np.zeros(F + N, dtype=np.int32),
                np.empty(F + N), np.zeros(L, dtype=np.int64), np.empty(4 * L),
                np.empty(4 * L))


@njit(cache=True, no_cfunc_wrapper=True, inline="always")
def _step(a, w, cond, eff, durative):
    """Apply action ``a`` to the state in ``w`` (the semantics of the module
    docstring): returns (unsatisfied start conditions, unsatisfied over-all
    and end conditions, energy change); a step that fails leaves the state
    as it was, and w.first says why."""
    w.first[0] = F_NONE
    w.first[1] = -1
    n0 = _unsat(a, np.int64(0), w, cond)
    if n0 > 0:
        return n0, 0, 0.0
    de, nf, nn = _apply(a, np.int64(0), w, eff, durative)
    if not durative:
        return 0, 0, de
    n1 = 0
    for s in range(1, 3):
        n1 += _unsat(a, s, w, cond)
    if n1 > 0:
        _undo(w, nf, nn)
        return 0, n1, 0.0
    de2, _, _ = _apply(a, np.int64(1), w, eff, np.bool_(False))
    return 0, 0, de + de2


@njit(cache=True, no_cpython_wrapper=True, no_cfunc_wrapper=True, _nrt=False)
def _gather_windows(a, st, dd, eps, w, tm, stamp):
    """The eps windows around the events of the earlier steps that share a
    commuting fluent with ``a`` (each once) that can still hold a start at
    or after ``st``: each event ev forbids the starts within eps of
    ev - off (off = 0 for this step's start, dd for its end); returns how
    many (in w.w_ev, w.w_off)."""
    nw = 0
    for side in range(2):
        width = tm.reads.shape[1] if side == 0 else tm.writes.shape[1]
        for k in range(width):
            i = tm.reads[a, k] if side == 0 else tm.writes[a, k]
            if i < 0:
                break
            if not tm.soft[i]:
                continue
            for c in range(w.soft_cnt[i]):
                q = w.soft_q[i, c]
                if w.seen_q[q] == stamp:
                    continue
                w.seen_q[q] = stamp
                for e in range(2):
                    ev = w.st_start[q] if e == 0 else w.st_end[q]
                    for o in range(2):
                        off = 0.0 if o == 0 else dd
                        if ev - off + eps > st:   # else st is past it for good
                            w.w_ev[nw] = ev
                            w.w_off[nw] = off
                            nw += 1
    return nw


@njit(cache=True, no_cpython_wrapper=True, no_cfunc_wrapper=True, _nrt=False)
def _earliest_start(a, d, agent, w, tm, eps, stamp):
    """The start of applied step ``a`` (duration ``d``, of ``agent``) by the
    ordered rule: after every earlier step it interferes with, plus eps;
    steps sharing only commuting fluents overlap, their ends in sequence
    order and their events eps apart.  Returns (start, the step's length,
    whether it touches a commuting fluent, the new stamp)."""
    st = 0.0
    has_soft = False
    prev = -1.0
    for k in range(tm.reads.shape[1]):
        i = tm.reads[a, k]
        if i < 0:
            break
        p = w.producer[i]
        if p >= 0 and p != agent:
            w.useful[p] = True
        if tm.soft[i]:
            has_soft = True
            if w.soft_end[i] > prev:
                prev = w.soft_end[i]
            continue
        if w.lw[i] > st:
            st = w.lw[i]
    for k in range(tm.writes.shape[1]):
        i = tm.writes[a, k]
        if i < 0:
            break
        if tm.soft[i]:
            has_soft = True
            if w.soft_end[i] > prev:
                prev = w.soft_end[i]
            continue
        if w.la[i] > st:
            st = w.la[i]
    if st > 0.0:
        st += eps
    dd = d if d > eps else eps
    if has_soft:
        if prev >= 0.0 and prev + eps - dd > st:
            st = prev + eps - dd
        # jump past every window holding st until none does: the least
        # allowed start >= st (per-fluent lists of the earlier steps keep
        # this linear in the steps on the same fluents, not in all steps)
        stamp += 1
        nw = _gather_windows(a, st, dd, eps, w, tm, stamp)
        moved = nw > 0
        while moved:
            moved = False
            for q in range(nw):
                if abs(st + w.w_off[q] - w.w_ev[q]) < eps - TIME_TOLERANCE:
                    st = w.w_ev[q] + eps - w.w_off[q]
                    moved = True
    return st, dd, has_soft, stamp


@njit(cache=True, no_cpython_wrapper=True, no_cfunc_wrapper=True, _nrt=False)
def _book(a, agent, st, end, has_soft, n_st, w, tm):
    """Record applied step ``a`` (``st`` to ``end``, of ``agent``) in the
    schedule state; returns the new count of steps on commuting fluents."""
    if has_soft:
        w.st_start[n_st] = st
        w.st_end[n_st] = end
        for side in range(2):
            width = tm.reads.shape[1] if side == 0 else tm.writes.shape[1]
            for k in range(width):
                i = tm.reads[a, k] if side == 0 else tm.writes[a, k]
                if i < 0:
                    break
                if tm.soft[i]:
                    m = w.soft_cnt[i]
                    if m == 0 or w.soft_q[i, m - 1] != n_st:
                        w.soft_q[i, m] = n_st
                        w.soft_cnt[i] = m + 1
        n_st += 1
    for k in range(tm.reads.shape[1]):
        i = tm.reads[a, k]
        if i < 0:
            break
        if tm.soft[i]:
            if end > w.soft_end[i]:
                w.soft_end[i] = end
            continue
        if end > w.la[i]:
            w.la[i] = end
    for k in range(tm.writes.shape[1]):
        i = tm.writes[a, k]
        if i < 0:
            break
        w.producer[i] = agent
        if tm.soft[i]:
            if end > w.soft_end[i]:
                w.soft_end[i] = end
            continue
        if end > w.la[i]:
            w.la[i] = end
        if end > w.lw[i]:
            w.lw[i] = end
    if end > w.agent_end[agent]:
        w.agent_end[agent] = end
    return n_st


@njit(cache=True, no_cpython_wrapper=True, no_cfunc_wrapper=True, _nrt=False)
def _reset(w, init, init_values, counts_row):
    """The state before the first gene."""
    N = init_values.shape[0]
    _copy(w.facts, init)
    _copy(w.values[:N], init_values)
    w.values[N] = np.nan
    _fill(w.lw, 0.0)
    _fill(w.la, 0.0)
    _fill(w.producer, np.int32(-1))
    _fill(w.agent_end, 0.0)
    _fill(w.used, np.bool_(False))
    _fill(w.useful, np.bool_(False))
    _fill(counts_row, np.int32(0))
    _fill(w.soft_end, -1.0)
    _fill(w.soft_cnt, np.int32(0))


@njit(cache=True, no_cpython_wrapper=True, no_cfunc_wrapper=True, _nrt=False)
def _restore(w, snap, j, counts_row):
    """The base row's state before gene ``j``; returns its scalars (agent,
    seen an agent, steps on commuting fluents, energy)."""
    _copy(w.facts, snap.facts[j])
    _copy(w.values, snap.values[j])
    _copy(w.lw, snap.lw[j])
    _copy(w.la, snap.la[j])
    _copy(w.producer, snap.producer[j])
    _copy(w.agent_end, snap.agent[j, 0])
    for ag in range(w.used.shape[0]):
        w.used[ag] = snap.agent[j, 1, ag] > 0.5
        w.useful[ag] = snap.agent[j, 2, ag] > 0.5
    _copy(counts_row, snap.counts[j])
    _copy(w.soft_end, snap.soft_end[j])
    _copy(w.soft_cnt, snap.soft_cnt[j])
    for i in range(w.soft_cnt.shape[0]):
        for c in range(w.soft_cnt[i]):
            w.soft_q[i, c] = snap.soft_q[i, c]
    n_st = int(snap.scal[j, 2])
    _copy(w.st_start, snap.steps[0, :n_st])
    _copy(w.st_end, snap.steps[1, :n_st])
    return int(snap.scal[j, 0]), snap.scal[j, 1] > 0.5, n_st, snap.scal[j, 3]


@njit(cache=True, no_cpython_wrapper=True, no_cfunc_wrapper=True, _nrt=False)
def _record(w, snap, j, counts_row, agent, seen_agent, n_st, en):
    """Keep the state before gene ``j`` (see :func:`_restore`)."""
    _copy(snap.facts[j], w.facts)
    _copy(snap.values[j], w.values)
    _copy(snap.lw[j], w.lw)
    _copy(snap.la[j], w.la)
    _copy(snap.producer[j], w.producer)
    _copy(snap.agent[j, 0], w.agent_end)
    for ag in range(w.used.shape[0]):
        snap.agent[j, 1, ag] = 1.0 if w.used[ag] else 0.0
        snap.agent[j, 2, ag] = 1.0 if w.useful[ag] else 0.0
    _copy(snap.counts[j], counts_row)
    _copy(snap.soft_end[j], w.soft_end)
    _copy(snap.soft_cnt[j], w.soft_cnt)
    snap.scal[j, 0] = agent
    snap.scal[j, 1] = 1.0 if seen_agent else 0.0
    snap.scal[j, 2] = n_st
    snap.scal[j, 3] = en


@njit(cache=True, no_cpython_wrapper=True, no_cfunc_wrapper=True, _nrt=False)
def _unmet_goal(w, goal):
    """The fewest unmet parts over the goal's alternatives."""
    best = 1 << 30
    for gi in range(goal.pos.shape[0]):
        n = 0
        for k in range(goal.pos.shape[1]):
            f = goal.pos[gi, k]
            if f < 0:
                break
            if not w.facts[f]:
                n += 1
        for k in range(goal.neg.shape[1]):
            f = goal.neg[gi, k]
            if f < 0:
                break
            if w.facts[f]:
                n += 1
        for c in range(goal.nn[gi]):
            v = _lin(goal.nidx[gi, c], goal.ncoef[gi, c], goal.nconst[gi, c], w.values)
            if not _cmp(v, goal.nop[gi, c]):
                n += 1
        if n < best:
            best = n
    return best


@njit(cache=True, no_cpython_wrapper=True, no_cfunc_wrapper=True, _nrt=False)
def _finish(row, w, goal, out, seen_agent, en):
    """The mission-level terms of ``row``: goal, agents, makespan, energy."""
    counts = out.counts
    counts[row, C_GOAL] = _unmet_goal(w, goal)
    for i in range(goal.mask.shape[0]):
        if goal.mask[i] and w.producer[i] >= 0:
            w.useful[w.producer[i]] = True
    if not seen_agent:
        counts[row, C_NO_AGENT] = 1
    ms = 0.0
    tot = 0.0
    for ag in range(w.agent_end.shape[0]):
        if w.used[ag]:
            counts[row, C_USED] += 1
            if w.useful[ag]:
                counts[row, C_USEFUL] += 1
            else:
                counts[row, C_IDLE] += 1
        tot += w.agent_end[ag]
        if w.agent_end[ag] > ms:
            ms = w.agent_end[ag]
    out.makespan[row] = ms
    out.sum_agent_time[row] = tot
    _copy(out.agent_ends[row], w.agent_end)
    out.energy[row] = en
    _copy(out.final_facts[row], w.facts)
    if out.fail[row, 0] < 0 or out.fail[row, 1] == F_STRUCT:
        _copy(out.fail_facts[row], w.facts)


@njit(cache=True, no_cpython_wrapper=True, no_cfunc_wrapper=True, _nrt=False)
def _fail_at(out, row, j, kind, fact, agent):
    """Note the first failing gene of ``row`` (later ones only count)."""
    if out.fail[row, 0] < 0:
        out.fail[row, 0] = j
        out.fail[row, 1] = kind
        out.fail[row, 2] = fact
        out.fail[row, 3] = agent
        return True
    return False


@njit(cache=True, no_cfunc_wrapper=True, nogil=True, _nrt=False)
def evaluate_rows(pop, rows, bind, init, init_values, durative, energy_is_duration, eps,
                  cond, eff, tm, goal, out, start, record, snap, w, ext=None):
    """Evaluate population rows ``rows`` into ``out`` (same row index).

    ``bind``: int32[T, n_agents], the grounded action of task t for agent i
    (-1: none; :class:`planner.ga.encoding.Encoding`); ``cond``, ``eff``,
    ``tm``, ``goal``: the task's :class:`Conditions`, :class:`Effects`,
    :class:`Timing` and :class:`Goal`.  ``start``: int32[P], the gene each
    row's walk begins at: with ``start[row]`` > 0 the state before that gene
    is restored from ``snap`` (recorded by a call with ``record`` = that
    base row, -1 = none; valid for rows whose genes before ``start`` are
    the base's and where the base has not failed yet: the local search's
    neighbours share their prefix with the chromosome).  out.fail: the
    (position, kind, fact, agent) of each row's first failing task gene
    (position -1 if none); out.fail_facts: the state before it (the final
    state if none).  ``w``: room for the walk (:func:`work`).  ``ext``: the
    PDDL 2.2 tables (:class:`kernel22.Ext`), None for a task without timed
    literals or derived predicates.
    """
    n_agents = bind.shape[1]
    F = init.shape[0]
    N = init_values.shape[0]
    L = pop.shape[1]
    stamp = np.int64(0)
    for r in range(rows.shape[0]):
        row = rows[r]
        counts = out.counts[row]
        j0 = start[row]
        if j0 > 0 and (snap.counts[j0, C_PRE] + snap.counts[j0, C_POST]
                       + snap.counts[j0, C_ORPHAN] + snap.counts[j0, C_UNBOUND]) > 0:
            j0 = 0   # the base failed before j0: its state there is not kept whole
        out.fail[row, 0] = -1
        out.fail[row, 1] = F_NONE
        out.fail[row, 2] = -1
        out.fail[row, 3] = -1
        if j0 > 0:
            agent, seen_agent, n_st, en = _restore(w, snap, j0, counts)
        else:
            _reset(w, init, init_values, counts)
            agent, seen_agent, n_st, en = -1, False, 0, 0.0
        for j in range(j0, L + 1):
            if row == record:
                _record(w, snap, j, counts, agent, seen_agent, n_st, en)
            if j == L:
                break
            g = pop[row, j]
            if g == 0:
                continue
            if g <= n_agents:
                agent = g - 1
                seen_agent = True
                continue
            if agent < 0:
                counts[C_ORPHAN] += 1
                _fail_at(out, row, j, np.int32(F_STRUCT), np.int32(-1), np.int32(-1))
                continue
            a = bind[g - n_agents - 1, agent]
            if a < 0:
                counts[C_UNBOUND] += 1
                _fail_at(out, row, j, np.int32(F_STRUCT), np.int32(-1), np.int32(agent))
                continue
            d = _lin(tm.dur_idx[a], tm.dur_coef[a], tm.dur_const[a], w.values)
            w.values[N] = d
            if ext is None:
                n_pre, n_post, de = _step(a, w, cond, eff, durative)
            else:
                st, dd, has_soft, stamp = _earliest_start(a, d, agent, w, tm, eps, stamp)
                n_pre, n_post, de, st = kernel22.step(a, st, dd, eps, w, cond, eff, durative, ext)
            if n_pre + n_post > 0:
                counts[C_PRE] += n_pre
                counts[C_POST] += n_post
                if _fail_at(out, row, j, w.first[0], w.first[1], np.int32(agent)):
                    _copy(out.fail_facts[row], w.facts)
                continue
            en += d if energy_is_duration else de
            counts[C_APPLIED] += 1
            w.used[agent] = True
            if ext is None:
                st, dd, has_soft, stamp = _earliest_start(a, d, agent, w, tm, eps, stamp)
            n_st = _book(a, agent, st, st + dd, has_soft, n_st, w, tm)
        if row == record:
            for i in range(F + N):
                _copy(snap.soft_q[i], w.soft_q[i])
            _copy(snap.steps[0], w.st_start)
            _copy(snap.steps[1], w.st_end)
        if ext is not None:
            kernel22.finish(w, ext)
        _finish(row, w, goal, out, seen_agent, en)


@njit(cache=True, no_cpython_wrapper=True, no_cfunc_wrapper=True, _nrt=False)
def _insert_genes(row, pos, genes, k, out, drop):
    """out = row with genes[:k] inserted before pos, consuming k inactive
    genes (nearest after pos first, then nearest before); False if too few.
    ``drop``: bool[L] room for the consumed genes."""
    L = row.shape[0]
    zeros = 0
    for i in range(L):
        if row[i] == 0:
            zeros += 1
    if zeros < k:
        return False
    _fill(drop, np.bool_(False))
    need = k
    for i in range(pos, L):
        if need == 0:
            break
        if row[i] == 0:
            drop[i] = True
            need -= 1
    before = 0
    i = pos - 1
    while need > 0 and i >= 0:
        if row[i] == 0:
            drop[i] = True
            need -= 1
            before += 1
        i -= 1
    p = pos - before
    w = 0
    written = False
    for i in range(L):
        if drop[i]:
            continue
        if w == p and not written:
            for q in range(k):
                out[w] = genes[q]
                w += 1
            written = True
        out[w] = row[i]
        w += 1
    if not written:
        for q in range(k):
            out[w] = genes[q]
            w += 1
    return True


@njit(cache=True, no_cpython_wrapper=True, no_cfunc_wrapper=True, _nrt=False)
def _applicable(a, facts, cond_pos, cond_neg):
    for k in range(cond_pos.shape[2]):
        f = cond_pos[a, 0, k]
        if f < 0:
            break
        if not facts[f]:
            return False
    for k in range(cond_neg.shape[2]):
        f = cond_neg[a, 0, k]
        if f < 0:
            break
        if facts[f]:
            return False
    return True


@njit(cache=True, no_cpython_wrapper=True, no_cfunc_wrapper=True, _nrt=False)
def _pick(p0, p1, idx, action_agent, agent, u, facts, cond_pos, cond_neg, level, explore):
    """A random achiever from ``idx[p0:p1]`` (-1 if none).

    Unless ``explore``, the choice is among the best by the key: one that
    ``agent`` can do (any agent when ``agent`` < 0) and whose start facts
    hold in ``facts`` first; then the lowest relaxed level (closest to the
    initial state, so chains of repairs regress towards it instead of
    cycling), the agent's own before another's.
    """
    n = p1 - p0
    if n == 0:
        return -1
    if explore:
        return idx[p0 + int(u * n)]
    best = 1 << 30
    count = 0
    for q in range(p0, p1):
        a = idx[q]
        ag = action_agent[a]
        mine = agent < 0 or ag < 0 or ag == agent
        if mine and _applicable(a, facts, cond_pos, cond_neg):
            key = 0
        else:
            key = 1 + 2 * level[a] + (0 if mine else 1)
        if key < best:
            best = key
            count = 1
        elif key == best:
            count += 1
    target = int(u * count)
    for q in range(p0, p1):
        a = idx[q]
        ag = action_agent[a]
        mine = agent < 0 or ag < 0 or ag == agent
        if mine and _applicable(a, facts, cond_pos, cond_neg):
            key = 0
        else:
            key = 1 + 2 * level[a] + (0 if mine else 1)
        if key == best:
            if target == 0:
                return a
            target -= 1
    return idx[p0]


@njit(cache=True, no_cpython_wrapper=True, no_cfunc_wrapper=True, _nrt=False)
def _pick_balanced(p0, p1, idx, action_agent, facts, cond_pos, cond_neg, add_ptr, add_idx,
                   load, dur, u):
    """The achiever in ``idx[p0:p1]`` that its agent would finish first
    (-1 if none binds an agent): the fewest start facts that no one-step
    achiever of the same agent, applicable in ``facts``, provides; then the
    least ``load[agent] + reach + dur[a]``, where ``reach`` sums the
    durations of the quickest such one-step achievers (getting there).
    Load balancing, which a makespan objective needs; ties at random by
    ``u``."""
    best = 1e300
    count = 0
    for rep in range(2):
        target = int(u * count) if rep else 0
        for q in range(p0, p1):
            a = idx[q]
            ag = action_agent[a]
            if ag < 0:
                continue
            miss = 0
            reach = 0.0
            for k in range(cond_pos.shape[2]):
                f = cond_pos[a, 0, k]
                if f < 0:
                    break
                if facts[f]:
                    continue
                quick = 1e300
                for r in range(add_ptr[f], add_ptr[f + 1]):
                    b = add_idx[r]
                    bg = action_agent[b]
                    if (bg == ag or bg < 0) and dur[b] < quick and _applicable(b, facts, cond_pos,
                                                                               cond_neg):
                        quick = dur[b]
                if quick >= 1e300:
                    miss += 1
                else:
                    reach += quick
            score = miss * 1e12 + load[ag] + reach + dur[a]
            if rep == 0:
                if score < best - SCORE_TOLERANCE:
                    best = score
                    count = 1
                elif score <= best + SCORE_TOLERANCE:
                    count += 1
            elif score <= best + SCORE_TOLERANCE:
                if target == 0:
                    return a
                target -= 1
        if count == 0:
            return -1
    return -1


@njit(cache=True, no_cpython_wrapper=True, no_cfunc_wrapper=True, _nrt=False)
def _repair_failure(r, row, pos, kind, fact, agent, out, u, fail_facts, add_ptr, add_idx,
                    del_ptr, del_idx, action_agent, action_task, n_agents, cond_pos, cond_neg,
                    level, explore_rate, genes, buf, drop):
    """Row ``r`` fails at gene ``pos``: insert an achiever of the missing
    (deleter of the present) fact before it, move a step failing a numeric
    condition earlier in its agent's plan, else drop the gene."""
    if kind == F_MISSING or kind == F_PRESENT:
        if kind == F_MISSING:
            a = _pick(add_ptr[fact], add_ptr[fact + 1], add_idx, action_agent, agent,
                      u[r, 1], fail_facts[r], cond_pos, cond_neg, level,
                      u[r, 2] < explore_rate)
        else:
            a = _pick(del_ptr[fact], del_ptr[fact + 1], del_idx, action_agent, agent,
                      u[r, 1], fail_facts[r], cond_pos, cond_neg, level,
                      u[r, 2] < explore_rate)
        if a >= 0:
            ag = action_agent[a]
            tg = n_agents + 1 + action_task[a]
            if ag < 0 or ag == agent:
                genes[0] = tg
                k = 1
            else:
                genes[0] = ag + 1
                genes[1] = tg
                k = 2
                if agent >= 0:
                    genes[2] = agent + 1
                    k = 3
            if _insert_genes(row, np.int64(pos), genes, k, buf, drop):   # one compile
                _copy(out[r], buf)
                return
    elif kind == F_NUMERIC:
        # a numeric condition fails (fuel, capacity): try the step
        # earlier in its agent's plan, where the resource may suffice
        start = pos - 1
        while start >= 0 and not (row[start] >= 1 and row[start] <= n_agents):
            start -= 1
        lo = start + 1
        if pos - lo >= 1:
            q = lo + int(u[r, 0] * (pos - lo))
            g = row[pos]
            _copy(out[r, q + 1:pos + 1], row[q:pos])
            out[r, q] = g
            return
    out[r, pos] = 0


@njit(cache=True, no_cpython_wrapper=True, no_cfunc_wrapper=True, _nrt=False)
def _unmet_goal_atom(r, u, final_facts, goal_pos, goal_neg):
    """A random goal atom that row ``r``'s final state misses (-1 if none),
    and whether it must be made true (else false)."""
    nmiss = 0
    for k in range(goal_pos.shape[0]):
        if not final_facts[r, goal_pos[k]]:
            nmiss += 1
    for k in range(goal_neg.shape[0]):
        if final_facts[r, goal_neg[k]]:
            nmiss += 1
    if nmiss == 0:
        return -1, True
    target = int(u[r, 2] * nmiss)
    for k in range(goal_pos.shape[0]):
        if not final_facts[r, goal_pos[k]]:
            if target == 0:
                return goal_pos[k], True
            target -= 1
    for k in range(goal_neg.shape[0]):
        if final_facts[r, goal_neg[k]]:
            if target == 0:
                return goal_neg[k], False
            target -= 1
    return -1, True


@njit(cache=True, no_cpython_wrapper=True, no_cfunc_wrapper=True, _nrt=False)
def _agent_loads(row, n_agents, bind, dur, load):
    """load[i] = the summed durations of agent i's steps in ``row``."""
    _fill(load, 0.0)
    cur = -1
    for j in range(row.shape[0]):
        g = row[j]
        if g == 0:
            continue
        if g <= n_agents:
            cur = g - 1
        elif cur >= 0:
            b = bind[g - n_agents - 1, cur]
            if b >= 0:
                load[cur] += dur[b]


@njit(cache=True, no_cpython_wrapper=True, no_cfunc_wrapper=True, _nrt=False)
def _append_step(r, row, a, out, action_agent, action_task, n_agents, genes, buf, drop):
    """Append achiever ``a`` to its agent's segment of row ``r`` (a new
    segment after the last active gene if the agent has none)."""
    ag = action_agent[a]
    tg = n_agents + 1 + action_task[a]
    cur = -1
    last_mine = -1
    last_active = -1
    for j in range(row.shape[0]):
        g = row[j]
        if g == 0:
            continue
        last_active = j
        if g <= n_agents:
            cur = g - 1
        if ag < 0 and cur >= 0:
            last_mine = j  # an agent-free task: the last segment will do
        elif cur == ag:
            last_mine = j
    if last_mine >= 0:
        genes[0] = tg
        at, k = last_mine + 1, 1
    else:
        genes[0] = (ag if ag >= 0 else 0) + 1
        genes[1] = tg
        at, k = last_active + 1, 2
    if _insert_genes(row, at, genes, k, buf, drop):
        _copy(out[r], buf)


class Scratch(NamedTuple):
    """:func:`insert_achievers`' room, allocated by :func:`scratch`."""

    genes: np.ndarray    # int32[3] the genes one insertion adds
    buf: np.ndarray      # int32[L] a row being rewritten
    drop: np.ndarray     # bool[L] the inactive genes it consumes
    load: np.ndarray     # float64[max(n_agents, 1)] each agent's summed durations


def scratch(L: int, n_agents: int) -> Scratch:
    """Room for :func:`insert_achievers` on ``L``-gene rows, allocated in
    Python (so that the kernel allocates nothing and compiles without
    reference counting, a second less of its compile)."""
    return Scratch(np.zeros(3, dtype=np.int32), np.zeros(L, dtype=np.int32),
                   np.zeros(L, dtype=np.bool_), np.zeros(max(n_agents, 1)))


@njit(cache=True, no_cfunc_wrapper=True, nogil=True, _nrt=False)
def insert_achievers(pop, out, fail, final_facts, fail_facts, u, add_ptr, add_idx, del_ptr,
                     del_idx, action_agent, action_task, goal_pos, goal_neg, n_agents,
                     cond_pos, cond_neg, level, explore_rate, bind, dur, balance_rate, room):
    """Informed growth of every row of ``pop`` into ``out`` (a copy of
    ``pop``); see :func:`planner.ga.mutation.mut_insert_achiever`.  ``room``:
    :func:`scratch`.  ``u``: float64[n, 5]
    uniform numbers drawn by the caller's generator; ``level``: int32[A]
    relaxed levels; ``explore_rate``: chance of a uniform achiever choice;
    ``bind``, ``dur``: the encoding's binding table and the actions'
    durations, for ``balance_rate``, the chance that a goal atom's achiever
    is chosen by :func:`_pick_balanced` (the agent that would finish it
    first)."""
    genes, buf, drop, load = room.genes, room.buf, room.drop, room.load
    no_agent = np.int32(-1)   # typed as fail[:, 3]: one compiled _pick
    for r in range(pop.shape[0]):
        row = pop[r]
        if fail[r, 0] >= 0:
            _repair_failure(r, row, int(fail[r, 0]), fail[r, 1], fail[r, 2], fail[r, 3], out, u,
                            fail_facts, add_ptr, add_idx, del_ptr, del_idx, action_agent,
                            action_task, n_agents, cond_pos, cond_neg, level, explore_rate,
                            genes, buf, drop)
            continue
        # every step applies: work on an unsatisfied goal atom
        f, need_add = _unmet_goal_atom(r, u, final_facts, goal_pos, goal_neg)
        if f < 0:
            continue
        a = -1
        if need_add and n_agents > 1 and u[r, 4] < balance_rate and not u[r, 0] < explore_rate:
            _agent_loads(row, n_agents, bind, dur, load)
            a = _pick_balanced(add_ptr[f], add_ptr[f + 1], add_idx, action_agent, final_facts[r],
                               cond_pos, cond_neg, add_ptr, add_idx, load, dur, u[r, 3])
        if a >= 0:
            pass
        elif need_add:
            a = _pick(add_ptr[f], add_ptr[f + 1], add_idx, action_agent, no_agent, u[r, 3],
                      final_facts[r], cond_pos, cond_neg, level, u[r, 0] < explore_rate)
        else:
            a = _pick(del_ptr[f], del_ptr[f + 1], del_idx, action_agent, no_agent, u[r, 3],
                      final_facts[r], cond_pos, cond_neg, level, u[r, 0] < explore_rate)
        if a >= 0:
            _append_step(r, row, a, out, action_agent, action_task, n_agents, genes, buf, drop)


def in_cache() -> bool:
    """Whether numba's on-disk cache holds this machine's compiled search
    kernels (:func:`evaluate_rows`, :func:`insert_achievers`) for the current
    source; False means the first search of this process compiles them,
    which takes tens of seconds.  Reads numba's cache index only (numba has
    no public call for it); True when that cannot be read (JIT disabled, an
    other numba), so that nothing is announced wrongly."""
    try:
        for disp in (evaluate_rows, insert_achievers):
            magic = disp.targetctx.codegen().magic_tuple()
            if not any(key[1] == magic for key in disp._cache._cache_file._load_index()):
                return False
    except (AttributeError, TypeError, IndexError):
        return True
    return True
