"""The state-update rules the compiled kernels share.

One place for what a ground action's condition slot asks and what its
effect slot does, on the kernel's work arrays (:class:`planner.ga.sim.kernel.Work`):
:func:`_unsat` counts the unsatisfied parts of a condition, :func:`_apply`
applies an effect (deletes, then adds: add effects win; numeric effects
read the values before the step, :func:`_effect_value`), :func:`_undo`
takes one back, over
linear forms (:func:`_lin`) compared with ``expr op 0`` at :data:`TOL`
(:func:`_cmp`).  The semantics are :mod:`planner.grounding.semantics`'s.
Both the plain kernel (:mod:`planner.ga.sim.kernel`) and the PDDL 2.2
stages (:mod:`planner.ga.sim.kernel22`) inline these, so neither imports
the other's module for them; the constructor
(:mod:`planner.ga.heuristics.construct`) calls :func:`_lin`, :func:`_cmp` and
:func:`_effect_value` from Python, so that its simulation is the kernel's.
:func:`_copy` and :func:`_fill`, the two array loops every stage uses, are
here too, with :func:`_has` (a padded row's membership), and :func:`_fail_at`
and :func:`_fault`, the failure record both walks keep (the kernel's walk
writes :func:`_fault`'s two lines out where a gene fails: a call there would
copy the walk's whole bundle).
"""

from __future__ import annotations

import numpy as np
from numba import njit

from planner.grounding.semantics import NUMERIC_TOLERANCE

#: the tolerance of a numeric condition ``expr op 0``: the oracle's
TOL = NUMERIC_TOLERANCE
#: two scores (sums of weighted terms: an insertion's, a fitness cost) closer
#: than this are equal: the rounding of their sums, not an improvement
SCORE_TOLERANCE = 1e-9

# failure kinds
F_NONE, F_MISSING, F_PRESENT, F_NUMERIC, F_STRUCT = 0, 1, 2, 3, 4

# comparator codes of numeric conditions ``expr op 0``
OP_GE, OP_GT, OP_LE, OP_LT, OP_EQ = range(5)
# numeric effect codes ``fluent op= value``
EFF_ASSIGN, EFF_INCREASE, EFF_DECREASE, EFF_SCALE_UP, EFF_SCALE_DOWN = range(5)


@njit(cache=True, no_cfunc_wrapper=True, inline="always")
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


@njit(cache=True, no_cfunc_wrapper=True, inline="always")
def _lin(idx, coef, const, values):
    t = const
    for k in range(idx.shape[0]):
        i = idx[k]
        if i < 0:
            break
        t += coef[k] * values[i]
    return t


@njit(cache=True, no_cfunc_wrapper=True, inline="always")
def _effect_value(op, old, rhs):
    """A numeric effect's new value: ``old op= rhs`` (a division by zero is
    NaN, which no condition holds on)."""
    if op == EFF_ASSIGN:
        return rhs
    if op == EFF_INCREASE:
        return old + rhs
    if op == EFF_DECREASE:
        return old - rhs
    if op == EFF_SCALE_UP:
        return old * rhs
    return old / rhs if rhs != 0 else np.nan


@njit(cache=True, no_cfunc_wrapper=True, inline="always")
def _unsat(a, s, w, cond):
    """Number of unsatisfied parts of condition slot ``s`` of action ``a``;
    w.first receives the kind and fact of the first failure."""
    facts = w.facts
    n = 0
    for k in range(cond.pos.shape[2]):
        f = cond.pos[a, s, k]
        if f < 0:
            break
        if not facts[f]:
            if n == 0:
                w.first[0] = F_MISSING
                w.first[1] = f
            n += 1
    for k in range(cond.neg.shape[2]):
        f = cond.neg[a, s, k]
        if f < 0:
            break
        if facts[f]:
            if n == 0:
                w.first[0] = F_PRESENT
                w.first[1] = f
            n += 1
    for c in range(cond.nn[a, s]):
        v = _lin(cond.nidx[a, s, c], cond.ncoef[a, s, c], cond.nconst[a, s, c], w.values)
        if not _cmp(v, cond.nop[a, s, c]):
            if n == 0:
                w.first[0] = F_NUMERIC
                w.first[1] = -1
            n += 1
    return n


@njit(cache=True, no_cfunc_wrapper=True, inline="always")
def _apply(a, s, w, eff, log):
    """Apply effect slot ``s`` of action ``a``; returns the energy change and
    how many facts and fluents were recorded in the undo arrays (when
    ``log``)."""
    facts = w.facts
    values = w.values
    nf = 0
    for k in range(eff.delete.shape[2]):
        f = eff.delete[a, s, k]
        if f < 0:
            break
        if log:
            w.undo_f[nf] = f
            w.undo_fv[nf] = facts[f]
            nf += 1
        facts[f] = False
    for k in range(eff.add.shape[2]):
        f = eff.add[a, s, k]
        if f < 0:
            break
        if log:
            w.undo_f[nf] = f
            w.undo_fv[nf] = facts[f]
            nf += 1
        facts[f] = True
    m = eff.n[a, s]
    de = 0.0
    for c in range(m):
        rhs = _lin(eff.idx[a, s, c], eff.coef[a, s, c], eff.const[a, s, c], values)
        j = eff.fluent[a, s, c]
        old = values[j]
        w.tmp[c] = _effect_value(eff.op[a, s, c], old, rhs)
    for c in range(m):
        j = eff.fluent[a, s, c]
        if log:
            w.undo_n[c] = j
            w.undo_nv[c] = values[j]
        de += eff.energy_coef[j] * (w.tmp[c] - values[j])
        values[j] = w.tmp[c]
    return de, nf, m


@njit(cache=True, no_cfunc_wrapper=True, inline="always")
def _undo(w, nf, nn):
    """Take back the ``nf`` facts and ``nn`` fluents that :func:`_apply`
    recorded (a step whose later conditions fail leaves the state as it was)."""
    for k in range(nn - 1, -1, -1):
        w.values[w.undo_n[k]] = w.undo_nv[k]
    for k in range(nf - 1, -1, -1):
        w.facts[w.undo_f[k]] = w.undo_fv[k]


@njit(cache=True, no_cpython_wrapper=True, no_cfunc_wrapper=True, _nrt=False)
def _fail_at(out, row, j, kind, fact, agent):
    """Note the first failing gene of ``row`` in ``out`` (later ones only
    count); whether this one was the first."""
    if out.fail[row, 0] < 0:
        out.fail[row, 0] = j
        out.fail[row, 1] = kind
        out.fail[row, 2] = fact
        out.fail[row, 3] = agent
        return True
    return False


@njit(cache=True, no_cpython_wrapper=True, no_cfunc_wrapper=True, _nrt=False)
def _fault(out, row, j, agent, w):
    """Note a fault at gene ``j`` (``w.first`` says why) if it is ``row``'s
    first, with the state where it happened (later ones only count)."""
    if _fail_at(out, row, j, w.first[0], w.first[1], agent):
        _copy(out.fail_facts[row], w.facts)


@njit(cache=True, inline="always")
def _has(row, i):
    """Whether the -1 padded ``row`` holds ``i``."""
    for k in range(row.shape[0]):
        if row[k] < 0:
            return False
        if row[k] == i:
            return True
    return False


@njit(cache=True, no_cpython_wrapper=True, no_cfunc_wrapper=True, _nrt=False)
def _copy(dst, src):
    """dst[:len(src)] = src as a loop: numba compiles a slice assignment with
    its broadcasting and shape-error machinery, a large part of a cold
    compile (see docs/tuning.md#the-simulation-kernels)."""
    for i in range(src.shape[0]):
        dst[i] = src[i]


@njit(cache=True, no_cpython_wrapper=True, no_cfunc_wrapper=True, _nrt=False)
def _fill(dst, v):
    """dst[:] = v as a loop (see :func:`_copy`)."""
    for i in range(dst.shape[0]):
        dst[i] = v
