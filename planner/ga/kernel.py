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
other reads or writes), plus ``eps`` — the rule of
:func:`planner.plans.schedule.schedule`.
"""

from __future__ import annotations

import numpy as np
from numba import njit

TOL = 1e-9

# columns of the counts matrix
C_PRE, C_POST, C_GOAL, C_NO_AGENT, C_ORPHAN, C_UNBOUND, C_IDLE, C_APPLIED, C_USED, C_USEFUL = range(10)
N_COUNTS = 10

# failure kinds
F_NONE, F_MISSING, F_PRESENT, F_NUMERIC, F_STRUCT = 0, 1, 2, 3, 4


@njit(cache=True, inline="always")
def _cmp(v, op):
    if v != v:
        return False
    if op == 0:
        return v >= -TOL
    if op == 1:
        return v > TOL
    if op == 2:
        return v <= TOL
    if op == 3:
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


@njit(cache=True)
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
        if op == 0:
            nv = rhs
        elif op == 1:
            nv = old + rhs
        elif op == 2:
            nv = old - rhs
        elif op == 3:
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
                  dur_idx, dur_coef, dur_const, reads, writes,
                  goal_pos, goal_neg, goal_nidx, goal_ncoef, goal_nconst, goal_nop, goal_nn,
                  goal_mask, energy_coef, energy_is_duration, eps,
                  counts, makespan, sum_agent_time, energy, fail, final_facts):
    """Evaluate population rows ``rows`` into the output arrays (same row index).

    counts: int32[P, N_COUNTS]; makespan, sum_agent_time, energy: float64[P];
    fail: int32[P, 4] = (position, kind, fact, agent) of the first failing
    task gene (position -1 if none); final_facts: bool[P, F].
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
    for r in range(rows.shape[0]):
        row = rows[r]
        facts[:] = init
        values[:N] = init_values
        values[N] = np.nan
        lw[:] = 0.0
        la[:] = 0.0
        producer[:] = -1
        agent_end[:] = 0.0
        used[:] = False
        useful[:] = False
        for c in range(counts.shape[1]):
            counts[row, c] = 0
        fail[row, 0] = -1
        fail[row, 1] = F_NONE
        fail[row, 2] = -1
        fail[row, 3] = -1
        en = 0.0
        agent = -1
        seen_agent = False
        for j in range(L):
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
            for k in range(reads.shape[1]):
                i = reads[a, k]
                if i < 0:
                    break
                if lw[i] > st:
                    st = lw[i]
                p = producer[i]
                if p >= 0 and p != agent:
                    useful[p] = True
            for k in range(writes.shape[1]):
                i = writes[a, k]
                if i < 0:
                    break
                if la[i] > st:
                    st = la[i]
            if st > 0.0:
                st += eps
            dd = d if d > eps else eps
            end = st + dd
            for k in range(reads.shape[1]):
                i = reads[a, k]
                if i < 0:
                    break
                if end > la[i]:
                    la[i] = end
            for k in range(writes.shape[1]):
                i = writes[a, k]
                if i < 0:
                    break
                if end > la[i]:
                    la[i] = end
                if end > lw[i]:
                    lw[i] = end
                producer[i] = agent
            if end > agent_end[agent]:
                agent_end[agent] = end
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
        energy[row] = en
        final_facts[row, :] = facts
