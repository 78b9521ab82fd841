"""The walk's schedule: when each applied step starts, by the ordered rule.

Every step the fitness kernel (:func:`planner.ga.sim.kernel.evaluate_rows`)
applies is scheduled as it goes: it starts at the latest end of the earlier
applied steps it interferes with (one writes a fact or fluent the other
reads or writes, over the joint index space of
:class:`~planner.ga.sim.bundles.Timing`), plus ``eps``; steps that share
only commuting fluents (an AUV's battery) overlap, their ends in sequence
order and their events ``eps`` apart: the ordered rule of the scheduler of
the plans layer (whose final schedule may be tighter still, after checking
with the validator).  :func:`_earliest_start` finds the start,
:func:`_book` records the step in the walk's
:class:`~planner.ga.sim.bundles.Work`.  They stay calls, not inlined into
the walk: inlining them gained nothing measurable (see
docs/tuning.md#the-simulation-kernels).
"""

from __future__ import annotations

from numba import njit

from planner.grounding.semantics import TIME_TOLERANCE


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
def _soft_windows(a, st, dd, prev, eps, w, tm, stamp):
    """The least start >= ``st`` of step ``a`` (length ``dd``) whose end
    comes ``eps`` after ``prev`` (the latest end of the earlier steps on its
    commuting fluents) and whose events are ``eps`` away from theirs."""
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
    return st, stamp


@njit(cache=True, no_cpython_wrapper=True, no_cfunc_wrapper=True, _nrt=False)
def _on_soft(a, tm):
    """Whether step ``a`` reads or writes a commuting fluent."""
    for side in range(2):
        width = tm.reads.shape[1] if side == 0 else tm.writes.shape[1]
        for k in range(width):
            i = tm.reads[a, k] if side == 0 else tm.writes[a, k]
            if i < 0:
                break
            if tm.soft[i]:
                return True
    return False


@njit(cache=True, no_cpython_wrapper=True, no_cfunc_wrapper=True, _nrt=False)
def _soft_start(a, st, dd, eps, w, tm, stamp):
    """:func:`_soft_windows` of a step of the snap walk
    (:mod:`planner.ga.sim.snap`), ``st`` unchanged when it touches no
    commuting fluent."""
    prev = -1.0
    has_soft = False
    for side in range(2):
        width = tm.reads.shape[1] if side == 0 else tm.writes.shape[1]
        for k in range(width):
            i = tm.reads[a, k] if side == 0 else tm.writes[a, k]
            if i < 0:
                break
            if tm.soft[i]:
                has_soft = True
                if w.soft_end[i] > prev:
                    prev = w.soft_end[i]
    if not has_soft:
        return st, stamp
    return _soft_windows(a, st, dd, prev, eps, w, tm, stamp)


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
        st, stamp = _soft_windows(a, st, dd, prev, eps, w, tm, stamp)
    return st, dd, has_soft, stamp


@njit(cache=True, no_cpython_wrapper=True, no_cfunc_wrapper=True, _nrt=False)
def _book(a, agent, st, end, has_soft, n_st, w, tm):
    """Record applied step ``a`` (``st`` to ``end``, of ``agent``) in the
    schedule state; returns the new count of steps on commuting fluents."""
    if has_soft:
        n_st = _book_soft(a, st, end, n_st, w, tm)
    for k in range(tm.reads.shape[1]):
        i = tm.reads[a, k]
        if i < 0:
            break
        if tm.soft[i]:
            continue
        if end > w.la[i]:
            w.la[i] = end
    for k in range(tm.writes.shape[1]):
        i = tm.writes[a, k]
        if i < 0:
            break
        w.producer[i] = agent
        if tm.soft[i]:
            continue
        if end > w.la[i]:
            w.la[i] = end
        if end > w.lw[i]:
            w.lw[i] = end
    if end > w.agent_end[agent]:
        w.agent_end[agent] = end
    return n_st



@njit(cache=True, no_cpython_wrapper=True, no_cfunc_wrapper=True, _nrt=False)
def _book_soft(a, st, end, n_st, w, tm):
    """Record step ``a`` (``st`` to ``end``) among the steps on each of its
    commuting fluents, and their latest end; returns the new count."""
    has_soft = False
    for side in range(2):
        width = tm.reads.shape[1] if side == 0 else tm.writes.shape[1]
        for k in range(width):
            i = tm.reads[a, k] if side == 0 else tm.writes[a, k]
            if i < 0:
                break
            if tm.soft[i]:
                has_soft = True
                m = w.soft_cnt[i]
                if m == 0 or w.soft_q[i, m - 1] != n_st:
                    w.soft_q[i, m] = n_st
                    w.soft_cnt[i] = m + 1
                if end > w.soft_end[i]:
                    w.soft_end[i] = end
    if not has_soft:
        return n_st
    w.st_start[n_st] = st
    w.st_end[n_st] = end
    return n_st + 1
