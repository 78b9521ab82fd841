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
    no such time exists the step fails on the timed fact.  The rule is
    :func:`planner.grounding.timed.earliest_window`, compiled here; the
    scheduler runs it for the written plan.
    After the last step every literal still to come happens, before the goal.
Derived predicates
    After every effect (and after a failed step is undone) the derived facts
    are recomputed from the others, stratum by stratum, to the least fixpoint
    (:func:`planner.grounding.derived.close` is the reference).
"""

from __future__ import annotations

from typing import NamedTuple

import types

import numpy as np
from numba import njit

from planner.ga.sim.rules import F_NONE, F_NUMERIC, _apply, _has, _undo, _unsat
from planner.grounding import timed


class Ext(NamedTuple):
    """The timed literals and derived rules as the kernel reads them (built by
    :func:`planner.ga.sim.compiled.ext_bundle`)."""

    ev_time: np.ndarray     # float64[E] literal times, ascending
    ev_add: np.ndarray      # bool[E] adds (else deletes)
    fev_ptr: np.ndarray     # int64[F + 1] per fact, its literals (CSR, time order)
    fev: np.ndarray         # int32[*] literal indices
    tf_ptr: np.ndarray      # int64[A + 1] per action, the timed facts it reads or writes
    tf: np.ndarray          # int32[*]
    tf_need: np.ndarray     # int8[3 * len(tf)] per timed fact and slot: 1 needed true, 2 false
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


def _compiled(fn, calls: dict, **options):
    """``fn`` (a function of the window rule, :mod:`planner.grounding.timed`)
    compiled for the kernel, its calls to the rule's other functions bound
    to their compiled versions (``calls``): one rule, the scheduler runs it
    as Python."""
    copy = types.FunctionType(fn.__code__, {**fn.__globals__, **calls}, fn.__name__,
                              fn.__defaults__, fn.__closure__)
    copy.__qualname__, copy.__module__, copy.__doc__ = fn.__qualname__, fn.__module__, fn.__doc__
    return njit(cache=True, **options)(copy)


_value = _compiled(timed.timed_value, {}, inline="always")
_fits = _compiled(timed.window_fits, {"timed_value": _value},
                  no_cpython_wrapper=True, _nrt=False)
_window = _compiled(timed.earliest_window, {"window_fits": _fits},
                    no_cpython_wrapper=True, _nrt=False)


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
        st, bad = _window(st0, dd, eps, x.tf_ptr[a], x.tf_ptr[a + 1], x, x.saved, w.lw)
        if st < 0:
            # no window left after its ordered start: waiting cannot help, so
            # it fails as a step short of a resource does (the repair moves
            # it earlier in its agent's plan, where a window may still come)
            w.first[0] = F_NUMERIC
            w.first[1] = bad
            return 1, 0, 0.0, st0
        for k in range(x.tf_ptr[a], x.tf_ptr[a + 1]):
            f = x.tf[k]
            w.facts[f] = _value(f, st, x.saved[f], w.lw[f], x)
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
def _writes_in(a, s, f, eff):
    """Whether effect slot ``s`` of ``a`` adds or deletes ``f``."""
    return _has(eff.add[a, s], f) or _has(eff.delete[a, s], f)


@njit(cache=True, inline="always")
def _writes(a, f, eff):
    """Whether either effect slot of ``a`` adds or deletes ``f``."""
    return _writes_in(a, 0, f, eff) or _writes_in(a, 1, f, eff)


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


# the snap walk's view of the timed literals (planner.ga.sim.snap): each
# happening sees its action's timed facts at its own time


@njit(cache=True, no_cpython_wrapper=True, _nrt=False)
def window(a, t, d, eps, w, x):
    """The earliest start >= ``t`` of ``a`` (duration ``d``) that the window
    rule allows, and -1; (-1.0, the fact) when none is left."""
    if x.tf_ptr[a + 1] == x.tf_ptr[a]:
        return t, -1
    for k in range(x.timed.shape[0]):
        x.saved[x.timed[k]] = w.facts[x.timed[k]]
    st, bad = _window(t, d, eps, x.tf_ptr[a], x.tf_ptr[a + 1], x, x.saved, w.lw)
    if st < 0:
        return -1.0, bad
    return st, -1


@njit(cache=True, no_cpython_wrapper=True, _nrt=False)
def at_time(a, t, w, x):
    """Keep the steps' values of the timed facts and give those of ``a``
    their values at time ``t`` (:func:`back` gives them back)."""
    if x.tf_ptr[a + 1] == x.tf_ptr[a]:
        return
    for k in range(x.timed.shape[0]):
        x.saved[x.timed[k]] = w.facts[x.timed[k]]
    for k in range(x.tf_ptr[a], x.tf_ptr[a + 1]):
        f = x.tf[k]
        w.facts[f] = _value(f, t, x.saved[f], w.lw[f], x)


@njit(cache=True, no_cpython_wrapper=True, _nrt=False)
def back(a, s, applied, w, eff, x):
    """Give the timed facts of ``a`` the steps' values again, except those
    effect slot ``s`` wrote when it ``applied``."""
    for k in range(x.tf_ptr[a], x.tf_ptr[a + 1]):
        f = x.tf[k]
        if applied and _writes_in(a, s, f, eff):
            continue
        w.facts[f] = x.saved[f]
