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
"""

from __future__ import annotations

import numpy as np
from numba import njit

TOL = 1e-9
#: about how long a cold compile of the search kernels takes (seconds, a
#: 2-core machine: ``python bench/bench_compile.py``, 53-70 s whole process), for
#: the first run's notice
COMPILE_SECONDS = 60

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


@njit(cache=True)
def _copy(dst, src):
    """dst[:len(src)] = src as a loop: numba compiles a slice assignment with
    its broadcasting and shape-error machinery, which made up about a fifth
    of the kernel's cold compile."""
    for i in range(src.shape[0]):
        dst[i] = src[i]


@njit(cache=True)
def _fill(dst, v):
    """dst[:] = v as a loop (see :func:`_copy`)."""
    for i in range(dst.shape[0]):
        dst[i] = v


@njit(cache=True, inline="always")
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


@njit(cache=True, inline="always")
def _lin(idx, coef, const, values):
    t = const
    for k in range(idx.shape[0]):
        i = idx[k]
        if i < 0:
            break
        t += coef[k] * values[i]
    return t


@njit(cache=True, inline="always")
def _unsat(a, s, facts, values, cond_pos, cond_neg, ncond_idx, ncond_coef, ncond_const,
           ncond_op, ncond_n, first):
    """Number of unsatisfied parts of condition slot ``s`` of action ``a``;
    first[0], first[1] receive the kind and fact of the first failure."""
    n = 0
    for k in range(cond_pos.shape[2]):
        f = cond_pos[a, s, k]
        if f < 0:
            break
        if not facts[f]:
            if n == 0:
                first[0] = F_MISSING
                first[1] = f
            n += 1
    for k in range(cond_neg.shape[2]):
        f = cond_neg[a, s, k]
        if f < 0:
            break
        if facts[f]:
            if n == 0:
                first[0] = F_PRESENT
                first[1] = f
            n += 1
    for c in range(ncond_n[a, s]):
        v = _lin(ncond_idx[a, s, c], ncond_coef[a, s, c], ncond_const[a, s, c], values)
        if not _cmp(v, ncond_op[a, s, c]):
            if n == 0:
                first[0] = F_NUMERIC
                first[1] = -1
            n += 1
    return n


@njit(cache=True, inline="always")
def _apply(a, s, facts, values, add, delete, neff_fluent, neff_op, neff_idx, neff_coef,
           neff_const, neff_n, energy_coef, tmp, undo_f, undo_fv, undo_n, undo_nv, log):
    """Apply effect slot ``s`` of action ``a``; returns the energy change.
    When ``log`` the old values are recorded in the undo arrays; the counts
    of recorded facts / fluents go to undo_f[0]... via the returned tuple."""
    nf = 0
    for k in range(delete.shape[2]):
        f = delete[a, s, k]
        if f < 0:
            break
        if log:
            undo_f[nf] = f
            undo_fv[nf] = facts[f]
            nf += 1
        facts[f] = False
    for k in range(add.shape[2]):
        f = add[a, s, k]
        if f < 0:
            break
        if log:
            undo_f[nf] = f
            undo_fv[nf] = facts[f]
            nf += 1
        facts[f] = True
    m = neff_n[a, s]
    de = 0.0
    for c in range(m):
        rhs = _lin(neff_idx[a, s, c], neff_coef[a, s, c], neff_const[a, s, c], values)
        j = neff_fluent[a, s, c]
        old = values[j]
        op = neff_op[a, s, c]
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
        tmp[c] = nv
    for c in range(m):
        j = neff_fluent[a, s, c]
        if log:
            undo_n[c] = j
            undo_nv[c] = values[j]
        de += energy_coef[j] * (tmp[c] - values[j])
        values[j] = tmp[c]
    return de, nf, m


@njit(cache=True)
def evaluate_rows(pop, rows, n_agents, bind, init, init_values, durative_task,
                  cond_pos, cond_neg, add, delete,
                  ncond_idx, ncond_coef, ncond_const, ncond_op, ncond_n,
                  neff_fluent, neff_op, neff_idx, neff_coef, neff_const, neff_n,
                  dur_idx, dur_coef, dur_const, reads, writes, soft,
                  goal_pos, goal_neg, goal_nidx, goal_ncoef, goal_nconst, goal_nop, goal_nn,
                  goal_mask, energy_coef, energy_is_duration, eps,
                  counts, makespan, sum_agent_time, energy, fail, final_facts, fail_facts,
                  agent_ends, start, record, snap_facts, snap_values, snap_lw, snap_la,
                  snap_producer, snap_agent, snap_counts, snap_soft_end, snap_soft_cnt,
                  snap_scal, base_soft_q, base_st):
    """Evaluate population rows ``rows`` into the output arrays (same row index).

    counts: int32[P, N_COUNTS]; makespan, sum_agent_time, energy: float64[P];
    agent_ends: float64[P, n_agents], each agent's finish time ``A_i``;
    start: int32[P], the gene each row's walk begins at: with ``start[row]``
    > 0 the state before that gene is restored from the ``snap_*`` arrays
    (the state before every gene of one base row, recorded by a call with
    ``record`` = that row, -1 = none; valid for rows whose genes before
    ``start`` are the base's and where the base has not failed yet: the
    local search's neighbours share their prefix with the chromosome);
    fail: int32[P, 4] = (position, kind, fact, agent) of the first failing
    task gene (position -1 if none); final_facts: bool[P, F]; fail_facts:
    bool[P, F], the state before that failing step (the final state if none).
    soft: bool[F + N], the commuting fluents of
    :func:`planner.grounding.interference.commuting_fluents` (the ordered rule of
    the scheduler: steps sharing only those need not wait for each other, but
    their ends keep sequence order and their events stay ``eps`` apart).
    """
    F = init.shape[0]
    N = init_values.shape[0]
    L = pop.shape[1]
    facts = np.empty(F, dtype=np.bool_)
    values = np.empty(N + 1, dtype=np.float64)
    lw = np.empty(F + N, dtype=np.float64)
    la = np.empty(F + N, dtype=np.float64)
    producer = np.empty(F + N, dtype=np.int32)
    agent_end = np.empty(n_agents, dtype=np.float64)
    used = np.empty(n_agents, dtype=np.bool_)
    useful = np.empty(n_agents, dtype=np.bool_)
    ne = max(neff_fluent.shape[2], 1)
    tmp = np.empty(ne, dtype=np.float64)
    ku = add.shape[2] + delete.shape[2]
    undo_f = np.empty(ku, dtype=np.int32)
    undo_fv = np.empty(ku, dtype=np.bool_)
    undo_n = np.empty(ne, dtype=np.int32)
    undo_nv = np.empty(ne, dtype=np.float64)
    first = np.zeros(2, dtype=np.int32)
    st_start = np.empty(L, dtype=np.float64)
    st_end = np.empty(L, dtype=np.float64)
    soft_q = np.empty((F + N, L), dtype=np.int32)
    soft_cnt = np.zeros(F + N, dtype=np.int32)
    soft_end = np.empty(F + N, dtype=np.float64)
    seen_q = np.zeros(L, dtype=np.int64)
    stamp = 0
    w_ev = np.empty(4 * L, dtype=np.float64)
    w_off = np.empty(4 * L, dtype=np.float64)
    for r in range(rows.shape[0]):
        row = rows[r]
        j0 = start[row]
        if j0 > 0 and (snap_counts[j0, C_PRE] + snap_counts[j0, C_POST]
                       + snap_counts[j0, C_ORPHAN] + snap_counts[j0, C_UNBOUND]) > 0:
            j0 = 0   # the base failed before j0: its state there is not kept whole
        fail[row, 0] = -1
        fail[row, 1] = F_NONE
        fail[row, 2] = -1
        fail[row, 3] = -1
        _fill(used, False)
        _fill(useful, False)
        if j0 > 0:
            _copy(facts, snap_facts[j0])
            _copy(values, snap_values[j0])
            _copy(lw, snap_lw[j0])
            _copy(la, snap_la[j0])
            _copy(producer, snap_producer[j0])
            _copy(agent_end, snap_agent[j0, 0])
            for ag in range(n_agents):
                used[ag] = snap_agent[j0, 1, ag] > 0.5
                useful[ag] = snap_agent[j0, 2, ag] > 0.5
            _copy(counts[row], snap_counts[j0])
            _copy(soft_end, snap_soft_end[j0])
            _copy(soft_cnt, snap_soft_cnt[j0])
            for i in range(F + N):
                for c in range(soft_cnt[i]):
                    soft_q[i, c] = base_soft_q[i, c]
            agent = int(snap_scal[j0, 0])
            seen_agent = snap_scal[j0, 1] > 0.5
            n_st = int(snap_scal[j0, 2])
            en = snap_scal[j0, 3]
            _copy(st_start[:n_st], base_st[0, :n_st])
            _copy(st_end[:n_st], base_st[1, :n_st])
        else:
            _copy(facts, init)
            _copy(values[:N], init_values)
            values[N] = np.nan
            _fill(lw, 0.0)
            _fill(la, 0.0)
            _fill(producer, -1)
            _fill(agent_end, 0.0)
            for c in range(counts.shape[1]):
                counts[row, c] = 0
            _fill(soft_end, -1.0)
            _fill(soft_cnt, 0)
            n_st = 0
            en = 0.0
            agent = -1
            seen_agent = False
        for j in range(j0, L + 1):
            if row == record:
                _copy(snap_facts[j], facts)
                _copy(snap_values[j], values)
                _copy(snap_lw[j], lw)
                _copy(snap_la[j], la)
                _copy(snap_producer[j], producer)
                _copy(snap_agent[j, 0], agent_end)
                for ag in range(n_agents):
                    snap_agent[j, 1, ag] = 1.0 if used[ag] else 0.0
                    snap_agent[j, 2, ag] = 1.0 if useful[ag] else 0.0
                _copy(snap_counts[j], counts[row])
                _copy(snap_soft_end[j], soft_end)
                _copy(snap_soft_cnt[j], soft_cnt)
                snap_scal[j, 0] = agent
                snap_scal[j, 1] = 1.0 if seen_agent else 0.0
                snap_scal[j, 2] = n_st
                snap_scal[j, 3] = en
            if j == L:
                break
            g = pop[row, j]
            if g == 0:
                continue
            if g <= n_agents:
                agent = g - 1
                seen_agent = True
                continue
            t = g - n_agents - 1
            if agent < 0:
                counts[row, C_ORPHAN] += 1
                if fail[row, 0] < 0:
                    fail[row, 0] = j
                    fail[row, 1] = F_STRUCT
                continue
            a = bind[t, agent]
            if a < 0:
                counts[row, C_UNBOUND] += 1
                if fail[row, 0] < 0:
                    fail[row, 0] = j
                    fail[row, 1] = F_STRUCT
                    fail[row, 3] = agent
                continue
            d = _lin(dur_idx[a], dur_coef[a], dur_const[a], values)
            values[N] = d
            first[0] = F_NONE
            first[1] = -1
            n0 = _unsat(a, 0, facts, values, cond_pos, cond_neg, ncond_idx, ncond_coef,
                        ncond_const, ncond_op, ncond_n, first)
            if n0 > 0:
                counts[row, C_PRE] += n0
                if fail[row, 0] < 0:
                    fail[row, 0] = j
                    fail[row, 1] = first[0]
                    fail[row, 2] = first[1]
                    fail[row, 3] = agent
                    _copy(fail_facts[row], facts)
                continue
            if durative_task:
                de, nf, nn = _apply(a, 0, facts, values, add, delete, neff_fluent, neff_op,
                                    neff_idx, neff_coef, neff_const, neff_n, energy_coef, tmp,
                                    undo_f, undo_fv, undo_n, undo_nv, True)
                n1 = _unsat(a, 1, facts, values, cond_pos, cond_neg, ncond_idx, ncond_coef,
                            ncond_const, ncond_op, ncond_n, first)
                n1 += _unsat(a, 2, facts, values, cond_pos, cond_neg, ncond_idx, ncond_coef,
                             ncond_const, ncond_op, ncond_n, first)
                if n1 > 0:
                    counts[row, C_POST] += n1
                    if fail[row, 0] < 0:
                        fail[row, 0] = j
                        fail[row, 1] = first[0]
                        fail[row, 2] = first[1]
                        fail[row, 3] = agent
                    for k in range(nn - 1, -1, -1):
                        values[undo_n[k]] = undo_nv[k]
                    for k in range(nf - 1, -1, -1):
                        facts[undo_f[k]] = undo_fv[k]
                    if fail[row, 0] == j:
                        _copy(fail_facts[row], facts)
                    continue
                de2, nf, nn = _apply(a, 1, facts, values, add, delete, neff_fluent, neff_op,
                                     neff_idx, neff_coef, neff_const, neff_n, energy_coef, tmp,
                                     undo_f, undo_fv, undo_n, undo_nv, False)
                de += de2
            else:
                de, nf, nn = _apply(a, 0, facts, values, add, delete, neff_fluent, neff_op,
                                    neff_idx, neff_coef, neff_const, neff_n, energy_coef, tmp,
                                    undo_f, undo_fv, undo_n, undo_nv, False)
            if energy_is_duration:
                en += d
            else:
                en += de
            counts[row, C_APPLIED] += 1
            used[agent] = True
            # schedule: earliest start after every interfering earlier step
            st = 0.0
            has_soft = False
            prev = -1.0
            for k in range(reads.shape[1]):
                i = reads[a, k]
                if i < 0:
                    break
                p = producer[i]
                if p >= 0 and p != agent:
                    useful[p] = True
                if soft[i]:
                    has_soft = True
                    if soft_end[i] > prev:
                        prev = soft_end[i]
                    continue
                if lw[i] > st:
                    st = lw[i]
            for k in range(writes.shape[1]):
                i = writes[a, k]
                if i < 0:
                    break
                if soft[i]:
                    has_soft = True
                    if soft_end[i] > prev:
                        prev = soft_end[i]
                    continue
                if la[i] > st:
                    st = la[i]
            if st > 0.0:
                st += eps
            dd = d if d > eps else eps
            if has_soft:
                if prev >= 0.0 and prev + eps - dd > st:
                    st = prev + eps - dd
                # keep eps from every event of an earlier step sharing a
                # commuting fluent (per-fluent lists of those steps: linear
                # in the steps on the same fluents, an agent's battery, not
                # in all earlier steps): each event ev forbids the starts
                # within eps of ev - off (off = 0 for this step's start, dd
                # for its end); gathered once (a step listed under two shared
                # fluents once), then st jumps past every window holding it
                # until none does: the least allowed start >= st
                stamp += 1
                nw = 0
                for side in range(2):
                    width = reads.shape[1] if side == 0 else writes.shape[1]
                    for k in range(width):
                        i = reads[a, k] if side == 0 else writes[a, k]
                        if i < 0:
                            break
                        if not soft[i]:
                            continue
                        for c in range(soft_cnt[i]):
                            q = soft_q[i, c]
                            if seen_q[q] == stamp:
                                continue
                            seen_q[q] = stamp
                            for e in range(2):
                                ev = st_start[q] if e == 0 else st_end[q]
                                for o in range(2):
                                    off = 0.0 if o == 0 else dd
                                    if ev - off + eps > st:   # else st is past it for good
                                        w_ev[nw] = ev
                                        w_off[nw] = off
                                        nw += 1
                moved = nw > 0
                while moved:
                    moved = False
                    for q in range(nw):
                        if abs(st + w_off[q] - w_ev[q]) < eps - 1e-9:
                            st = w_ev[q] + eps - w_off[q]
                            moved = True
            end = st + dd
            if has_soft:
                st_start[n_st] = st
                st_end[n_st] = end
                for side in range(2):
                    width = reads.shape[1] if side == 0 else writes.shape[1]
                    for k in range(width):
                        i = reads[a, k] if side == 0 else writes[a, k]
                        if i < 0:
                            break
                        if soft[i]:
                            m = soft_cnt[i]
                            if m == 0 or soft_q[i, m - 1] != n_st:
                                soft_q[i, m] = n_st
                                soft_cnt[i] = m + 1
                n_st += 1
            for k in range(reads.shape[1]):
                i = reads[a, k]
                if i < 0:
                    break
                if soft[i]:
                    if end > soft_end[i]:
                        soft_end[i] = end
                    continue
                if end > la[i]:
                    la[i] = end
            for k in range(writes.shape[1]):
                i = writes[a, k]
                if i < 0:
                    break
                producer[i] = agent
                if soft[i]:
                    if end > soft_end[i]:
                        soft_end[i] = end
                    continue
                if end > la[i]:
                    la[i] = end
                if end > lw[i]:
                    lw[i] = end
            if end > agent_end[agent]:
                agent_end[agent] = end
        if row == record:
            for i in range(F + N):
                _copy(base_soft_q[i], soft_q[i])
            _copy(base_st[0], st_start)
            _copy(base_st[1], st_end)
        # mission level
        best = 1 << 30
        for gi in range(goal_pos.shape[0]):
            n = 0
            for k in range(goal_pos.shape[1]):
                f = goal_pos[gi, k]
                if f < 0:
                    break
                if not facts[f]:
                    n += 1
            for k in range(goal_neg.shape[1]):
                f = goal_neg[gi, k]
                if f < 0:
                    break
                if facts[f]:
                    n += 1
            for c in range(goal_nn[gi]):
                v = _lin(goal_nidx[gi, c], goal_ncoef[gi, c], goal_nconst[gi, c], values)
                if not _cmp(v, goal_nop[gi, c]):
                    n += 1
            if n < best:
                best = n
        counts[row, C_GOAL] = best
        for i in range(F + N):
            if goal_mask[i] and producer[i] >= 0:
                useful[producer[i]] = True
        if not seen_agent:
            counts[row, C_NO_AGENT] = 1
        ms = 0.0
        tot = 0.0
        for ag in range(n_agents):
            if used[ag]:
                counts[row, C_USED] += 1
                if useful[ag]:
                    counts[row, C_USEFUL] += 1
                else:
                    counts[row, C_IDLE] += 1
            tot += agent_end[ag]
            if agent_end[ag] > ms:
                ms = agent_end[ag]
        makespan[row] = ms
        sum_agent_time[row] = tot
        _copy(agent_ends[row], agent_end)
        energy[row] = en
        _copy(final_facts[row], facts)
        if fail[row, 0] < 0 or fail[row, 1] == F_STRUCT:
            _copy(fail_facts[row], facts)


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
                        _copy(out[r], buf)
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
                    _copy(out[r, q + 1:pos + 1], row[q:pos])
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
            _fill(load, 0.0)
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
            _copy(out[r], buf)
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
