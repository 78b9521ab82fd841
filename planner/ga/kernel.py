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
ordered rule of :mod:`planner.plans.schedule` (whose final schedule may be
tighter still, after checking with the validator).
"""

from __future__ import annotations

from typing import NamedTuple

import numpy as np
from numba import njit

TOL = 1e-9
#: about how long a cold compile of the search kernels takes (seconds, a
#: 2-core machine: ``python bench/bench_compile.py``), for the first run's notice
COMPILE_SECONDS = 40

# columns of the counts matrix; the first N_HARD are the hard penalties
C_PRE, C_POST, C_GOAL, C_NO_AGENT, C_ORPHAN, C_UNBOUND, C_IDLE, C_APPLIED, C_USED, C_USEFUL = range(10)
N_COUNTS = 10
N_HARD = 6

# failure kinds
F_NONE, F_MISSING, F_PRESENT, F_NUMERIC, F_STRUCT = 0, 1, 2, 3, 4

# comparator codes of numeric conditions ``expr op 0``
OP_GE, OP_GT, OP_LE, OP_LT, OP_EQ = range(5)
# numeric effect codes ``fluent op= value``
EFF_ASSIGN, EFF_INCREASE, EFF_DECREASE, EFF_SCALE_UP, EFF_SCALE_DOWN = range(5)

# slots of the walk's scalar state (Walk.scal), also kept in snapshots
S_AGENT, S_SEEN_AGENT, S_STEPS, S_ENERGY = range(4)


# The kernel's arguments come in small named bundles: numba passes a tuple
# argument as all its members, and each member of each bundle costs compile
# time in every function that takes it (a 37-array bundle costs ~1.5 s a
# function), so each stage takes only the bundles it reads.

class Steps(NamedTuple):
    """How genes become steps: the encoding's binding table, the initial
    state, the duration expression of each action and the task's kind."""

    n_agents: int
    bind: np.ndarray          # int32[T, n_agents], grounded action or -1
    init: np.ndarray          # bool[F]
    init_values: np.ndarray   # float64[N]
    dur_idx: np.ndarray
    dur_coef: np.ndarray
    dur_const: np.ndarray
    durative: bool
    energy_is_duration: bool


class Conditions(NamedTuple):
    """Conditions laid out by :mod:`planner.ga.compiled`: the actions' (indexed
    by action and slot: start, over all, end) or the goal's alternatives."""

    pos: np.ndarray
    neg: np.ndarray
    nidx: np.ndarray
    ncoef: np.ndarray
    nconst: np.ndarray
    nop: np.ndarray     # OP_* codes
    nn: np.ndarray


class Effects(NamedTuple):
    """The actions' effects by action and slot (start, end); ``energy_coef``
    weighs the fluents' changes into the energy."""

    add: np.ndarray
    delete: np.ndarray
    fluent: np.ndarray
    op: np.ndarray      # EFF_* codes
    idx: np.ndarray
    coef: np.ndarray
    const: np.ndarray
    n: np.ndarray
    energy_coef: np.ndarray


class Interference(NamedTuple):
    """What the scheduler reads: each action's reads and writes over facts
    then fluents, the commuting ones (``soft``) and the separation."""

    reads: np.ndarray
    writes: np.ndarray
    soft: np.ndarray
    eps: float


class TaskArrays(NamedTuple):
    """The compiled task as the kernel reads it (built once a run)."""

    steps: Steps
    cond: Conditions
    eff: Effects
    inter: Interference
    goal: Conditions
    goal_mask: np.ndarray   # bool[F + N]: what a goal names


class RowResults(NamedTuple):
    """The kernel's outputs, row ``i`` = population row ``i``; see :func:`evaluate_rows`."""

    counts: np.ndarray
    makespan: np.ndarray
    sum_agent_time: np.ndarray
    energy: np.ndarray
    fail: np.ndarray
    final_facts: np.ndarray
    fail_facts: np.ndarray
    agent_ends: np.ndarray


class Snapshots(NamedTuple):
    """The walk's state before every gene ``j`` of one base row (row ``j``
    of each array but the last two): facts, values, last write / access
    times, producers, agents (end time, used, useful), counts, the commuting
    fluents' ends and list lengths, the ``S_*`` scalars; and, at the end of
    the row, the commuting fluents' step lists and the steps' start / end
    times (lists only grow, so a prefix of them is the state at any gene)."""

    facts: np.ndarray
    values: np.ndarray
    lw: np.ndarray
    la: np.ndarray
    producer: np.ndarray
    agent: np.ndarray
    counts: np.ndarray
    soft_end: np.ndarray
    soft_cnt: np.ndarray
    scal: np.ndarray
    soft_q: np.ndarray
    st: np.ndarray


def snapshots(F: int, N: int, n_agents: int, L: int) -> Snapshots:
    """Arrays for the state before each of ``L`` genes (+ the end) of a task
    with ``F`` facts and ``N`` fluents; ``L`` = 0 gives the placeholders of a
    call that records none (the kernel only reads them then)."""
    n = L + 1
    return Snapshots(np.zeros((n, F), dtype=np.bool_), np.zeros((n, N + 1)), np.zeros((n, F + N)),
                     np.zeros((n, F + N)), np.zeros((n, F + N), dtype=np.int32),
                     np.zeros((n, 3, n_agents)), np.zeros((n, N_COUNTS), dtype=np.int32),
                     np.zeros((n, F + N)), np.zeros((n, F + N), dtype=np.int32), np.zeros((n, 4)),
                     np.zeros((F + N, max(L, 1)), dtype=np.int32), np.zeros((2, max(L, 1))))


class State(NamedTuple):
    """The walk's state."""

    facts: np.ndarray      # bool[F]
    values: np.ndarray     # float64[N + 1], values[N] = the current step's ?duration
    first: np.ndarray      # int32[2]: kind and fact of a condition's first failure


class Undo(NamedTuple):
    """Scratch space of applying one effect slot, to take it back."""

    tmp: np.ndarray        # float64[e], the slot's new values
    f: np.ndarray          # int32 / bool: facts the slot wrote, old values
    fv: np.ndarray
    n: np.ndarray          # int32 / float64: fluents it wrote, old values
    nv: np.ndarray


class Times(NamedTuple):
    """The walk's schedule: last write / access end of each fact and fluent,
    its writer, the agents' ends, which are used and useful, ``S_*`` scalars."""

    lw: np.ndarray         # float64[F + N]
    la: np.ndarray         # float64[F + N]
    producer: np.ndarray   # int32[F + N], agent of the last write (-1 none)
    agent_end: np.ndarray  # float64[n_agents]
    used: np.ndarray       # bool[n_agents]
    useful: np.ndarray     # bool[n_agents]
    scal: np.ndarray       # float64[4]: S_AGENT, S_SEEN_AGENT, S_STEPS, S_ENERGY


class Soft(NamedTuple):
    """The commuting fluents' ordered rule: the steps listed under each, their
    latest end, the listed steps' start / end, and scratch to gather their events."""

    q: np.ndarray          # int32[F + N, L]
    cnt: np.ndarray        # int32[F + N]
    end: np.ndarray        # float64[F + N] (-1 none)
    st_start: np.ndarray   # float64[L]
    st_end: np.ndarray     # float64[L]
    seen_q: np.ndarray     # int64[L], stamps: a listed step gathered once per step
    stamp: np.ndarray      # int64[1]
    w_ev: np.ndarray       # float64[4L], the gathered events' windows
    w_off: np.ndarray


@njit(cache=True)
def _copy(dst, src):
    """dst[:len(src)] = src for 1-D arrays (an explicit loop: numba's slice
    assignment costs seconds of compile time per use)."""
    for i in range(src.shape[0]):
        dst[i] = src[i]


@njit(cache=True)
def _fill(dst, v):
    for i in range(dst.shape[0]):
        dst[i] = v


@njit(cache=True)
def _cmp(v, op):
    if v != v:
        return False
    if op == OP_GE:
        return v >= -TOL
    if op == OP_GT:
        return v > TOL
    if op == OP_LE:
        return v <= TOL
    if op == OP_LT:
        return v < -TOL
    return abs(v) <= TOL


@njit(cache=True)
def _lin(idx, coef, const, values):
    t = const
    for k in range(idx.shape[0]):
        i = idx[k]
        if i < 0:
            break
        t += coef[k] * values[i]
    return t


@njit(cache=True)
def _unsat(facts, values, pos, neg, nidx, ncoef, nconst, nop, nn, first):
    """Number of unsatisfied parts of one condition (facts ``pos`` true,
    ``neg`` false, ``nn`` numeric conditions); first[0], first[1] receive
    the kind and fact of the first failure."""
    n = 0
    for k in range(pos.shape[0]):
        f = pos[k]
        if f < 0:
            break
        if not facts[f]:
            if n == 0:
                first[0] = F_MISSING
                first[1] = f
            n += 1
    for k in range(neg.shape[0]):
        f = neg[k]
        if f < 0:
            break
        if facts[f]:
            if n == 0:
                first[0] = F_PRESENT
                first[1] = f
            n += 1
    for c in range(nn):
        if not _cmp(_lin(nidx[c], ncoef[c], nconst[c], values), nop[c]):
            if n == 0:
                first[0] = F_NUMERIC
                first[1] = -1
            n += 1
    return n


@njit(cache=True)
def _slots_unsat(cond, state, a, s0, s1):
    """:func:`_unsat` summed over condition slots ``s0..s1-1`` of action ``a``."""
    n = 0
    for s in range(s0, s1):
        n += _unsat(state.facts, state.values, cond.pos[a, s], cond.neg[a, s], cond.nidx[a, s],
                    cond.ncoef[a, s], cond.nconst[a, s], cond.nop[a, s], cond.nn[a, s],
                    state.first)
    return n


@njit(cache=True)
def _apply(eff, state, undo, a, s):
    """Apply effect slot ``s`` (start, end) of action ``a``, the old values
    kept in the undo arrays; returns the energy change and the numbers of
    facts and fluents written (for :func:`_undo`)."""
    facts = state.facts
    values = state.values
    nf = 0
    for k in range(eff.delete.shape[2]):
        f = eff.delete[a, s, k]
        if f < 0:
            break
        undo.f[nf] = f
        undo.fv[nf] = facts[f]
        nf += 1
        facts[f] = False
    for k in range(eff.add.shape[2]):
        f = eff.add[a, s, k]
        if f < 0:
            break
        undo.f[nf] = f
        undo.fv[nf] = facts[f]
        nf += 1
        facts[f] = True
    m = eff.n[a, s]
    for c in range(m):
        rhs = _lin(eff.idx[a, s, c], eff.coef[a, s, c], eff.const[a, s, c], values)
        old = values[eff.fluent[a, s, c]]
        op = eff.op[a, s, c]
        if op == EFF_ASSIGN:
            nv = rhs
        elif op == EFF_INCREASE:
            nv = old + rhs
        elif op == EFF_DECREASE:
            nv = old - rhs
        elif op == EFF_SCALE_UP:
            nv = old * rhs
        else:
            nv = old / rhs if rhs != 0 else np.nan
        undo.tmp[c] = nv
    de = 0.0
    for c in range(m):
        j = eff.fluent[a, s, c]
        undo.n[c] = j
        undo.nv[c] = values[j]
        de += eff.energy_coef[j] * (undo.tmp[c] - values[j])
        values[j] = undo.tmp[c]
    return de, nf, m


@njit(cache=True)
def _undo(state, undo, nf, nn):
    """Restore what the last :func:`_apply` wrote."""
    for k in range(nn - 1, -1, -1):
        state.values[undo.n[k]] = undo.nv[k]
    for k in range(nf - 1, -1, -1):
        state.facts[undo.f[k]] = undo.fv[k]


@njit(cache=True)
def _note_failure(fail, j, kind, fact, agent):
    """Keep (position, kind, fact, agent) of a row's first failing gene."""
    if fail[0] < 0:
        fail[0] = j
        fail[1] = kind
        fail[2] = fact
        fail[3] = agent


@njit(cache=True)
def _apply_step(steps, cond, eff, state, undo, a, j, agent, counts, fail, fail_facts):
    """Check and apply the step of action ``a`` (gene ``j``, of ``agent``)
    as the module docstring says; a failing step counts its penalties into
    ``counts``, notes its failure in the row's ``fail`` and ``fail_facts``
    and leaves the state as before.  Returns (applied, duration, energy)."""
    d = _lin(steps.dur_idx[a], steps.dur_coef[a], steps.dur_const[a], state.values)
    state.values[state.values.shape[0] - 1] = d
    state.first[0] = F_NONE
    state.first[1] = -1
    n0 = _slots_unsat(cond, state, a, 0, 1)
    if n0 > 0:
        counts[C_PRE] += n0
        if fail[0] < 0:
            _note_failure(fail, j, state.first[0], state.first[1], agent)
            _copy(fail_facts, state.facts)
        return False, d, 0.0
    de, nf, nn = _apply(eff, state, undo, a, 0)
    if not steps.durative:
        return True, d, de
    n1 = _slots_unsat(cond, state, a, 1, 3)
    if n1 > 0:
        counts[C_POST] += n1
        first_failure = fail[0] < 0
        _note_failure(fail, j, state.first[0], state.first[1], agent)
        _undo(state, undo, nf, nn)
        if first_failure:
            _copy(fail_facts, state.facts)
        return False, d, 0.0
    de2, nf, nn = _apply(eff, state, undo, a, 1)
    return True, d, de + de2


@njit(cache=True)
def _soft_start(inter, soft, a, st, dd):
    """The least start >= ``st`` of a step of action ``a`` lasting ``dd``
    that keeps ``eps`` from every event of the earlier steps listed under a
    commuting fluent it reads or writes.  Each event ev forbids the starts
    within eps of ev - off (off = 0 for this step's start, dd for its end);
    the events are gathered once (a step listed under two shared fluents
    once), then st jumps past every window holding it until none does.
    Linear in the steps on the same fluents (an agent's battery), not in all
    earlier steps."""
    eps = inter.eps
    soft.stamp[0] += 1
    stamp = soft.stamp[0]
    nw = 0
    for side in range(2):
        ids = inter.reads[a] if side == 0 else inter.writes[a]
        for k in range(ids.shape[0]):
            i = ids[k]
            if i < 0:
                break
            if not inter.soft[i]:
                continue
            for c in range(soft.cnt[i]):
                q = soft.q[i, c]
                if soft.seen_q[q] == stamp:
                    continue
                soft.seen_q[q] = stamp
                for e in range(2):
                    ev = soft.st_start[q] if e == 0 else soft.st_end[q]
                    for o in range(2):
                        off = 0.0 if o == 0 else dd
                        if ev - off + eps > st:   # else st is past it for good
                            soft.w_ev[nw] = ev
                            soft.w_off[nw] = off
                            nw += 1
    moved = nw > 0
    while moved:
        moved = False
        for q in range(nw):
            if abs(st + soft.w_off[q] - soft.w_ev[q]) < eps - 1e-9:
                st = soft.w_ev[q] + eps - soft.w_off[q]
                moved = True
    return st


@njit(cache=True)
def _earliest_start(inter, times, soft, a, agent, dd):
    """The start of an applied step of action ``a`` lasting ``dd``: after
    the latest end of the earlier steps it interferes with, plus ``eps``,
    and after the commuting fluents' ordered rule; marks the agents whose
    writes it reads as useful.  Also whether it touches a commuting fluent."""
    eps = inter.eps
    reads = inter.reads[a]
    writes = inter.writes[a]
    st = 0.0
    has_soft = False
    prev = -1.0
    for k in range(reads.shape[0]):
        i = reads[k]
        if i < 0:
            break
        p = times.producer[i]
        if p >= 0 and p != agent:
            times.useful[p] = True
        if inter.soft[i]:
            has_soft = True
            if soft.end[i] > prev:
                prev = soft.end[i]
            continue
        if times.lw[i] > st:
            st = times.lw[i]
    for k in range(writes.shape[0]):
        i = writes[k]
        if i < 0:
            break
        if inter.soft[i]:
            has_soft = True
            if soft.end[i] > prev:
                prev = soft.end[i]
            continue
        if times.la[i] > st:
            st = times.la[i]
    if st > 0.0:
        st += eps
    if has_soft:
        if prev >= 0.0 and prev + eps - dd > st:
            st = prev + eps - dd
        st = _soft_start(inter, soft, a, st, dd)
    return st, has_soft


@njit(cache=True)
def _schedule_step(inter, times, soft, a, agent, d):
    """Schedule the applied step of action ``a`` (of ``agent``, lasting
    ``d``) at :func:`_earliest_start`; it becomes the last access / write of
    what it reads and writes, and a listed step of its commuting fluents."""
    reads = inter.reads[a]
    writes = inter.writes[a]
    dd = d if d > inter.eps else inter.eps
    st, has_soft = _earliest_start(inter, times, soft, a, agent, dd)
    end = st + dd
    if has_soft:
        n_st = int(times.scal[S_STEPS])
        soft.st_start[n_st] = st
        soft.st_end[n_st] = end
        for side in range(2):
            ids = reads if side == 0 else writes
            for k in range(ids.shape[0]):
                i = ids[k]
                if i < 0:
                    break
                if inter.soft[i]:
                    m = soft.cnt[i]
                    if m == 0 or soft.q[i, m - 1] != n_st:
                        soft.q[i, m] = n_st
                        soft.cnt[i] = m + 1
        times.scal[S_STEPS] = n_st + 1
    for k in range(reads.shape[0]):
        i = reads[k]
        if i < 0:
            break
        if inter.soft[i]:
            if end > soft.end[i]:
                soft.end[i] = end
            continue
        if end > times.la[i]:
            times.la[i] = end
    for k in range(writes.shape[0]):
        i = writes[k]
        if i < 0:
            break
        times.producer[i] = agent
        if inter.soft[i]:
            if end > soft.end[i]:
                soft.end[i] = end
            continue
        if end > times.la[i]:
            times.la[i] = end
        if end > times.lw[i]:
            times.lw[i] = end
    if end > times.agent_end[agent]:
        times.agent_end[agent] = end


@njit(cache=True)
def _goal_distance(goal, state):
    """The fewest unsatisfied parts of any goal alternative in ``state``."""
    best = 1 << 30
    for gi in range(goal.pos.shape[0]):
        n = _unsat(state.facts, state.values, goal.pos[gi], goal.neg[gi], goal.nidx[gi],
                   goal.ncoef[gi], goal.nconst[gi], goal.nop[gi], goal.nn[gi], state.first)
        if n < best:
            best = n
    return best


@njit(cache=True)
def _reset(steps, state, times, soft, counts):
    """The walk's state at the initial state, before gene 0."""
    N = steps.init_values.shape[0]
    _copy(state.facts, steps.init)
    _copy(state.values, steps.init_values)   # the first N; values[N] is ?duration
    state.values[N] = np.nan
    _fill(times.lw, 0.0)
    _fill(times.la, 0.0)
    _fill(times.producer, -1)
    _fill(times.agent_end, 0.0)
    _fill(times.used, False)
    _fill(times.useful, False)
    _fill(times.scal, 0.0)
    times.scal[S_AGENT] = -1.0
    _fill(counts, 0)
    _fill(soft.end, -1.0)
    _fill(soft.cnt, 0)


@njit(cache=True)
def _restore(state, times, soft, snaps, j, counts):
    """The walk's state before gene ``j`` of the recorded base row."""
    _copy(state.facts, snaps.facts[j])
    _copy(state.values, snaps.values[j])
    _copy(times.lw, snaps.lw[j])
    _copy(times.la, snaps.la[j])
    _copy(times.producer, snaps.producer[j])
    _copy(times.agent_end, snaps.agent[j, 0])
    for ag in range(times.used.shape[0]):
        times.used[ag] = snaps.agent[j, 1, ag] > 0.5
        times.useful[ag] = snaps.agent[j, 2, ag] > 0.5
    _copy(times.scal, snaps.scal[j])
    _copy(counts, snaps.counts[j])
    _copy(soft.end, snaps.soft_end[j])
    _copy(soft.cnt, snaps.soft_cnt[j])
    for i in range(soft.cnt.shape[0]):
        for c in range(soft.cnt[i]):
            soft.q[i, c] = snaps.soft_q[i, c]
    for q in range(int(times.scal[S_STEPS])):
        soft.st_start[q] = snaps.st[0, q]
        soft.st_end[q] = snaps.st[1, q]


@njit(cache=True)
def _record(state, times, soft, snaps, j, counts):
    """Keep the walk's state before gene ``j`` (``j`` = L: the end)."""
    _copy(snaps.facts[j], state.facts)
    _copy(snaps.values[j], state.values)
    _copy(snaps.lw[j], times.lw)
    _copy(snaps.la[j], times.la)
    _copy(snaps.producer[j], times.producer)
    _copy(snaps.agent[j, 0], times.agent_end)
    for ag in range(times.used.shape[0]):
        snaps.agent[j, 1, ag] = 1.0 if times.used[ag] else 0.0
        snaps.agent[j, 2, ag] = 1.0 if times.useful[ag] else 0.0
    _copy(snaps.scal[j], times.scal)
    _copy(snaps.counts[j], counts)
    _copy(snaps.soft_end[j], soft.end)
    _copy(snaps.soft_cnt[j], soft.cnt)


@njit(cache=True)
def _record_lists(soft, snaps):
    """Keep the commuting fluents' step lists at the end of the base row."""
    for i in range(soft.q.shape[0]):
        _copy(snaps.soft_q[i], soft.q[i])
    _copy(snaps.st[0], soft.st_start)
    _copy(snaps.st[1], soft.st_end)


@njit(cache=True)
def _finish_row(goal, goal_mask, state, times, out, row):
    """The mission level of a walked row: goal distance, useful agents (one
    whose writes a goal names, or another agent read), agent counts, the
    makespan, and the row's outputs."""
    counts = out.counts[row]
    counts[C_GOAL] = _goal_distance(goal, state)
    for i in range(goal_mask.shape[0]):
        if goal_mask[i] and times.producer[i] >= 0:
            times.useful[times.producer[i]] = True
    if times.scal[S_SEEN_AGENT] == 0.0:
        counts[C_NO_AGENT] = 1
    ms = 0.0
    tot = 0.0
    for ag in range(times.agent_end.shape[0]):
        if times.used[ag]:
            counts[C_USED] += 1
            if times.useful[ag]:
                counts[C_USEFUL] += 1
            else:
                counts[C_IDLE] += 1
        tot += times.agent_end[ag]
        if times.agent_end[ag] > ms:
            ms = times.agent_end[ag]
    out.makespan[row] = ms
    out.sum_agent_time[row] = tot
    _copy(out.agent_ends[row], times.agent_end)
    out.energy[row] = times.scal[S_ENERGY]
    _copy(out.final_facts[row], state.facts)
    if out.fail[row, 0] < 0 or out.fail[row, 1] == F_STRUCT:
        _copy(out.fail_facts[row], state.facts)


@njit(cache=True)
def _walk_state(F, N, nA, ne, ku, L):
    """The walk's arrays for ``F`` facts, ``N`` fluents, ``nA`` agents, effect
    slots of ``ne`` fluents and ``ku`` facts, rows of ``L`` genes (allocated
    once a call; sizes, not bundles, to keep its compile short)."""
    state = State(np.empty(F, dtype=np.bool_), np.empty(N + 1, dtype=np.float64),
                  np.zeros(2, dtype=np.int32))
    undo = Undo(np.empty(ne, dtype=np.float64), np.empty(ku, dtype=np.int32),
                np.empty(ku, dtype=np.bool_), np.empty(ne, dtype=np.int32),
                np.empty(ne, dtype=np.float64))
    times = Times(np.empty(F + N, dtype=np.float64), np.empty(F + N, dtype=np.float64),
                  np.empty(F + N, dtype=np.int32), np.empty(nA, dtype=np.float64),
                  np.empty(nA, dtype=np.bool_), np.empty(nA, dtype=np.bool_),
                  np.zeros(4, dtype=np.float64))
    soft = Soft(np.empty((F + N, L), dtype=np.int32), np.zeros(F + N, dtype=np.int32),
                np.empty(F + N, dtype=np.float64), np.empty(L, dtype=np.float64),
                np.empty(L, dtype=np.float64), np.zeros(L, dtype=np.int64),
                np.zeros(1, dtype=np.int64), np.empty(4 * L, dtype=np.float64),
                np.empty(4 * L, dtype=np.float64))
    return state, undo, times, soft


@njit(cache=True)
def evaluate_rows(t, pop, rows, start, record, out, snaps):
    """Evaluate population rows ``rows`` of ``pop`` (int32[P, L]) for the
    task ``t`` (:class:`TaskArrays`) into ``out`` (:class:`RowResults`, same
    row index).

    counts: int32[P, N_COUNTS]; makespan, sum_agent_time, energy: float64[P];
    agent_ends: float64[P, n_agents], each agent's finish time ``A_i``;
    start: int32[P], the gene each row's walk begins at: with ``start[row]``
    > 0 the state before that gene is restored from ``snaps``
    (:class:`Snapshots`: the state before every gene of one base row,
    recorded by a call with ``record`` = that row, -1 = none; valid for rows
    whose genes before ``start`` are the base's and where the base has not
    failed yet: the local search's neighbours share their prefix with the
    chromosome); fail: int32[P, 4] = (position, kind, fact, agent) of the
    first failing task gene (position -1 if none); final_facts: bool[P, F];
    fail_facts: bool[P, F], the state before that failing step (the final
    state if none).  ``t.inter.soft``: bool[F + N], the commuting fluents of
    :func:`planner.plans.schedule.commuting_fluents` (the ordered rule of
    that module: steps sharing only those need not wait for each other, but
    their ends keep sequence order and their events stay ``eps`` apart).
    """
    steps = t.steps
    L = pop.shape[1]
    state, undo, times, soft = _walk_state(
        steps.init.shape[0], steps.init_values.shape[0], steps.n_agents,
        max(t.eff.fluent.shape[2], 1), t.eff.add.shape[2] + t.eff.delete.shape[2], L)
    for r in range(rows.shape[0]):
        row = rows[r]
        counts = out.counts[row]
        fail = out.fail[row]
        j0 = start[row]
        if j0 > 0 and (snaps.counts[j0, C_PRE] + snaps.counts[j0, C_POST]
                       + snaps.counts[j0, C_ORPHAN] + snaps.counts[j0, C_UNBOUND]) > 0:
            j0 = 0   # the base failed before j0: its state there is not kept whole
        fail[0] = -1
        fail[1] = F_NONE
        fail[2] = -1
        fail[3] = -1
        if j0 > 0:
            _restore(state, times, soft, snaps, j0, counts)
        else:
            _reset(steps, state, times, soft, counts)
        for j in range(j0, L + 1):
            if row == record:
                _record(state, times, soft, snaps, j, counts)
            if j == L:
                break
            g = pop[row, j]
            if g == 0:
                continue
            if g <= steps.n_agents:
                times.scal[S_AGENT] = g - 1
                times.scal[S_SEEN_AGENT] = 1.0
                continue
            agent = int(times.scal[S_AGENT])
            a = steps.bind[g - steps.n_agents - 1, agent] if agent >= 0 else -1
            if a < 0:   # a task gene before any agent gene, or one its agent cannot do
                counts[C_ORPHAN if agent < 0 else C_UNBOUND] += 1
                _note_failure(fail, j, F_STRUCT, -1, agent)
                continue
            applied, d, de = _apply_step(steps, t.cond, t.eff, state, undo, a, j, agent, counts,
                                         fail, out.fail_facts[row])
            if applied:
                times.scal[S_ENERGY] += d if steps.energy_is_duration else de
                counts[C_APPLIED] += 1
                times.used[agent] = True
                _schedule_step(t.inter, times, soft, a, agent, d)
        if row == record:
            _record_lists(soft, snaps)
        _finish_row(t.goal, t.goal_mask, state, times, out, row)


@njit(cache=True)
def _insert_genes(row, pos, genes, k, out):
    """out = row with genes[:k] inserted before pos, consuming k inactive
    genes (nearest after pos first, then nearest before); False if too few."""
    L = row.shape[0]
    zeros = 0
    for i in range(L):
        if row[i] == 0:
            zeros += 1
    if zeros < k:
        return False
    drop = np.zeros(L, dtype=np.bool_)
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


@njit(cache=True)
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


@njit(cache=True)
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


@njit(cache=True)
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
                if score < best - 1e-9:
                    best = score
                    count = 1
                elif score <= best + 1e-9:
                    count += 1
            elif score <= best + 1e-9:
                if target == 0:
                    return a
                target -= 1
        if count == 0:
            return -1
    return -1


@njit(cache=True)
def insert_achievers(pop, fail, final_facts, fail_facts, u, add_ptr, add_idx, del_ptr,
                     del_idx, action_agent, action_task, goal_pos, goal_neg, n_agents,
                     cond_pos, cond_neg, level, explore_rate, bind, dur, balance_rate):
    """Informed growth of every row of ``pop`` (a copy is returned); see
    :func:`planner.ga.mutation.mut_insert_achiever`.  ``u``: float64[n, 5]
    uniform numbers drawn by the caller's generator; ``level``: int32[A]
    relaxed levels; ``explore_rate``: chance of a uniform achiever choice;
    ``bind``, ``dur``: the encoding's binding table and the actions'
    durations, for ``balance_rate``, the chance that a goal atom's achiever
    is chosen by :func:`_pick_balanced` (the agent that would finish it
    first)."""
    out = pop.copy()
    L = pop.shape[1]
    genes = np.zeros(3, dtype=np.int32)
    buf = np.zeros(L, dtype=np.int32)
    load = np.zeros(max(n_agents, 1))
    no_agent = np.int32(-1)   # typed as fail[:, 3]: one compiled _pick
    for r in range(pop.shape[0]):
        row = pop[r]
        pos = fail[r, 0]
        kind = fail[r, 1]
        fact = fail[r, 2]
        agent = fail[r, 3]
        if pos >= 0:
            done = False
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
                    if _insert_genes(row, int(pos), genes, k, buf):
                        out[r, :] = buf
                        done = True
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
                    out[r, q + 1:pos + 1] = row[q:pos]
                    out[r, q] = g
                    done = True
            if not done:
                out[r, pos] = 0
            continue
        # every step applies: work on an unsatisfied goal atom
        nmiss = 0
        for k in range(goal_pos.shape[0]):
            if not final_facts[r, goal_pos[k]]:
                nmiss += 1
        for k in range(goal_neg.shape[0]):
            if final_facts[r, goal_neg[k]]:
                nmiss += 1
        if nmiss == 0:
            continue
        target = int(u[r, 2] * nmiss)
        f = -1
        need_add = True
        for k in range(goal_pos.shape[0]):
            if not final_facts[r, goal_pos[k]]:
                if target == 0:
                    f = goal_pos[k]
                    break
                target -= 1
        if f < 0:
            need_add = False
            for k in range(goal_neg.shape[0]):
                if final_facts[r, goal_neg[k]]:
                    if target == 0:
                        f = goal_neg[k]
                        break
                    target -= 1
        a = -1
        if need_add and n_agents > 1 and u[r, 4] < balance_rate and not u[r, 0] < explore_rate:
            load[:] = 0.0
            cur = -1
            for j in range(L):
                g = row[j]
                if g == 0:
                    continue
                if g <= n_agents:
                    cur = g - 1
                elif cur >= 0:
                    b = bind[g - n_agents - 1, cur]
                    if b >= 0:
                        load[cur] += dur[b]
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
        if a < 0:
            continue
        ag = action_agent[a]
        tg = n_agents + 1 + action_task[a]
        # segment agents; last position of ag's segment, last active position
        cur = -1
        last_mine = -1
        last_active = -1
        first_agent = -1
        for j in range(L):
            g = row[j]
            if g == 0:
                continue
            last_active = j
            if g <= n_agents:
                cur = g - 1
                if first_agent < 0:
                    first_agent = cur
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
        if _insert_genes(row, at, genes, k, buf):
            out[r, :] = buf
    return out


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
