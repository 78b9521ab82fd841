"""The fitness kernel's PDDL 2.2 stages: timed initial literals and derived
predicates (issue 12).

They run only when :func:`planner.ga.sim.kernel.evaluate_rows` gets a
:class:`Ext` bundle; a plain task passes ``None``, numba prunes the branch
that calls them, and its compiled kernel is the one it was (nothing here is
compiled for it).

Timed literals
    ``w.facts`` keeps, for a fact a literal changes (a *timed fact*), the
    value the plan's own steps gave it, and ``w.lw`` when they last wrote it.
    Its value at time ``t`` is that of the last literal on it after that
    write and before ``t`` (the steps' value if none): steps are scheduled
    in time while the walk is in sequence order, so a literal can fall
    before or after a step later in the sequence.  A step that reads or
    writes timed facts starts at the earliest time at or after its ordered
    start (:func:`planner.ga.sim.timeline._earliest_start`) where its conditions on
    them hold (at start, over all, at end) and no literal on them falls
    within ``eps`` of its start or end (VAL's mutex): it waits for a window,
    and ends before a deadline that deletes what it needs over all.  Where
    no such time exists the step fails on the timed fact.  The same rule
    schedules the written plan (:func:`planner.grounding.timed.window_start`).
    After the last step every literal still to come happens, before the goal.
Derived predicates
    After every effect (and after a failed step is undone) the derived facts
    are recomputed from the others, stratum by stratum, to the least fixpoint
    (:func:`planner.grounding.derived.close` is the reference).
"""

from __future__ import annotations

from typing import NamedTuple

import numpy as np
from numba import njit

from planner.ga.sim.rules import F_NONE, F_NUMERIC, _apply, _undo, _unsat


class Ext(NamedTuple):
    """The timed literals and derived rules as the kernel reads them (built by
    :func:`planner.ga.sim.compiled.ext_bundle`)."""

    ev_time: np.ndarray     # float64[E] literal times, ascending
    ev_add: np.ndarray      # bool[E] adds (else deletes)
    fev_ptr: np.ndarray     # int64[F + 1] per fact, its literals (CSR, time order)
    fev: np.ndarray         # int32[*] literal indices
    tf_ptr: np.ndarray      # int64[A + 1] per action, the timed facts it reads or writes
    tf: np.ndarray          # int32[*]
    timed: np.ndarray       # int32[T] every timed fact
    saved: np.ndarray       # bool[F] scratch: the steps' values of timed facts
    cand: np.ndarray        # float64[*] scratch: candidate starts
    r_head: np.ndarray      # int32[R]
    r_strata: np.ndarray    # int32[S + 1]
    r_pos_ptr: np.ndarray   # int32[R + 1]
    r_pos: np.ndarray       # int32[*]
    r_neg_ptr: np.ndarray   # int32[R + 1]
    r_neg: np.ndarray       # int32[*]
    derived: np.ndarray     # int32[D] every derived fact
    r_back: np.ndarray      # bool[R] a rule not after r reads r's head (another pass)


@njit(cache=True, no_cpython_wrapper=True, _nrt=False)
def close(facts, x):
    """Recompute the derived facts of ``facts`` in place."""
    if x.r_head.shape[0] == 0:
        return
    for k in range(x.derived.shape[0]):
        facts[x.derived[k]] = False
    for s in range(x.r_strata.shape[0] - 1):
        changed = True
        while changed:
            changed = False
            for r in range(x.r_strata[s], x.r_strata[s + 1]):
                h = x.r_head[r]
                if facts[h]:
                    continue
                ok = True
                for k in range(x.r_pos_ptr[r], x.r_pos_ptr[r + 1]):
                    if not facts[x.r_pos[k]]:
                        ok = False
                        break
                if ok:
                    for k in range(x.r_neg_ptr[r], x.r_neg_ptr[r + 1]):
                        if facts[x.r_neg[k]]:
                            ok = False
                            break
                if ok:
                    facts[h] = True
                    if x.r_back[r]:
                        changed = True


@njit(cache=True, inline="always")
def _value(f, t, w, x):
    """Timed fact ``f`` just before time ``t`` (see the module docstring)."""
    v = x.saved[f]
    for k in range(x.fev_ptr[f], x.fev_ptr[f + 1]):
        e = x.fev[k]
        te = x.ev_time[e]
        if te >= t:
            break
        if te > w.lw[f]:
            v = x.ev_add[e]
    return v


@njit(cache=True, inline="always")
def _need(a, s, f, cond):
    """1: action ``a`` needs ``f`` true in condition slot ``s``, 2: false, 0: neither."""
    for k in range(cond.pos.shape[2]):
        g = cond.pos[a, s, k]
        if g < 0:
            break
        if g == f:
            return 1
    for k in range(cond.neg.shape[2]):
        g = cond.neg[a, s, k]
        if g < 0:
            break
        if g == f:
            return 2
    return 0


@njit(cache=True, no_cpython_wrapper=True, _nrt=False)
def _fits(a, st, dd, eps, w, cond, x):
    """-1 when a start at ``st`` satisfies every condition of ``a`` on timed
    facts and keeps its events ``eps`` away from their literals, else the
    first timed fact that fails."""
    for k in range(x.tf_ptr[a], x.tf_ptr[a + 1]):
        f = x.tf[k]
        for q in range(x.fev_ptr[f], x.fev_ptr[f + 1]):
            te = x.ev_time[x.fev[q]]
            if abs(te - st) < eps - 1e-9 or abs(te - st - dd) < eps - 1e-9:
                return f
        for s in range(3):
            n = _need(a, s, f, cond)
            if n == 0:
                continue
            want = n == 1
            if s == 0:
                if _value(f, st, w, x) != want:
                    return f
            elif s == 2:
                if _value(f, st + dd, w, x) != want:
                    return f
            else:
                if _value(f, st + 1e-9, w, x) != want:
                    return f
                for q in range(x.fev_ptr[f], x.fev_ptr[f + 1]):
                    e = x.fev[q]
                    te = x.ev_time[e]
                    if te > st and te < st + dd and te > w.lw[f] and x.ev_add[e] != want:
                        return f
    return -1


@njit(cache=True, no_cpython_wrapper=True, _nrt=False)
def _window(a, st0, dd, eps, w, cond, x):
    """The earliest start >= ``st0`` that :func:`_fits` (candidates: ``st0``
    and every start or end just past a literal on a timed fact of ``a``);
    -1 with the failing fact when none."""
    bad = _fits(a, st0, dd, eps, w, cond, x)
    if bad < 0:
        return st0, -1
    n = 0
    for k in range(x.tf_ptr[a], x.tf_ptr[a + 1]):
        f = x.tf[k]
        for q in range(x.fev_ptr[f], x.fev_ptr[f + 1]):
            te = x.ev_time[x.fev[q]] + eps
            for off in range(2):
                c = te - (dd if off == 1 else 0.0)
                c = np.ceil(c * 1000.0 - 1e-6) / 1000.0
                if c > st0 and n < x.cand.shape[0]:
                    x.cand[n] = c
                    n += 1
    best = -1.0
    for i in range(n):
        c = x.cand[i]
        if (best < 0 or c < best) and _fits(a, c, dd, eps, w, cond, x) < 0:
            best = c
    return best, bad


@njit(cache=True, no_cpython_wrapper=True, _nrt=False)
def step(a, st0, dd, eps, w, cond, eff, durative, x):
    """:func:`planner.ga.sim.kernel._step` with timed literals and derived facts:
    returns (unsatisfied start conditions, unsatisfied over-all and end
    conditions, energy change, start time)."""
    w.first[0] = F_NONE
    w.first[1] = -1
    nt = x.tf_ptr[a + 1] - x.tf_ptr[a]
    st = st0
    if nt > 0:
        for k in range(x.timed.shape[0]):
            x.saved[x.timed[k]] = w.facts[x.timed[k]]
        st, bad = _window(a, st0, dd, eps, w, cond, x)
        if st < 0:
            # no window left after its ordered start: waiting cannot help, so
            # it fails as a step short of a resource does (the repair moves
            # it earlier in its agent's plan, where a window may still come)
            w.first[0] = F_NUMERIC
            w.first[1] = bad
            return 1, 0, 0.0, st0
        for k in range(x.tf_ptr[a], x.tf_ptr[a + 1]):
            f = x.tf[k]
            w.facts[f] = _value(f, st, w, x)
    n0 = _unsat(a, np.int64(0), w, cond)
    if n0 > 0:
        _unmaterialize(a, w, eff, x, False)
        return n0, 0, 0.0, st
    de, nf, nn = _apply(a, np.int64(0), w, eff, durative)
    close(w.facts, x)
    if not durative:
        _unmaterialize(a, w, eff, x, True)
        close(w.facts, x)
        return 0, 0, de, st
    n1 = 0
    for s in range(1, 3):
        n1 += _unsat(a, s, w, cond)
    if n1 > 0:
        _undo(w, nf, nn)
        _unmaterialize(a, w, eff, x, False)
        close(w.facts, x)
        return 0, n1, 0.0, st
    de2, _, _ = _apply(a, np.int64(1), w, eff, np.bool_(False))
    _unmaterialize(a, w, eff, x, True)
    close(w.facts, x)
    return 0, 0, de + de2, st


@njit(cache=True, inline="always")
def _writes(a, f, eff):
    for s in range(2):
        for k in range(eff.add.shape[2]):
            g = eff.add[a, s, k]
            if g < 0:
                break
            if g == f:
                return True
        for k in range(eff.delete.shape[2]):
            g = eff.delete[a, s, k]
            if g < 0:
                break
            if g == f:
                return True
    return False


@njit(cache=True, no_cpython_wrapper=True, _nrt=False)
def _unmaterialize(a, w, eff, x, applied):
    """Give the timed facts of ``a`` back the steps' values (those ``a``
    wrote keep theirs when it applied)."""
    for k in range(x.tf_ptr[a], x.tf_ptr[a + 1]):
        f = x.tf[k]
        if applied and _writes(a, f, eff):
            continue
        w.facts[f] = x.saved[f]


@njit(cache=True, no_cpython_wrapper=True, _nrt=False)
def finish(w, x):
    """The literals still to come after the last step happen (each timed
    fact takes the value of its last literal after the steps' last write),
    then the derived facts are recomputed: the state the goal is checked in."""
    for k in range(x.timed.shape[0]):
        f = x.timed[k]
        p0, p1 = x.fev_ptr[f], x.fev_ptr[f + 1]
        if p1 > p0:
            e = x.fev[p1 - 1]
            if x.ev_time[e] > w.lw[f]:
                w.facts[f] = x.ev_add[e]
    close(w.facts, x)
