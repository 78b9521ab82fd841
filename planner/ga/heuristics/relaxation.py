"""The delete relaxation's costs for the constructor, compiled.

:func:`_h_add` computes the additive heuristic (h_add) from a state by a
generalised Dijkstra over CSR tables built once per task (:func:`by_fact`:
each fact's consumers; the caller's add table: each action's adds), its
binary heap in two preallocated arrays (:func:`_push`, :func:`_sift_down`):
numba compiles each allocation's own code, a cost of the first run.
:func:`close_derived` recomputes a state's derived facts stratum by stratum.
The entry points release the GIL (``nogil``): a constructor's call does not
hold up a time limit's timer thread.
"""

from __future__ import annotations

import numpy as np
from numba import njit


@njit(cache=True, no_cpython_wrapper=True, no_cfunc_wrapper=True, _nrt=False)
def _push(heap_c, heap_f, n, c, f):
    """Add (c, f) to the binary min-heap of the first ``n`` entries (sift
    up); returns its new size."""
    i = n
    while i > 0 and heap_c[(i - 1) // 2] > c:
        heap_c[i] = heap_c[(i - 1) // 2]
        heap_f[i] = heap_f[(i - 1) // 2]
        i = (i - 1) // 2
    heap_c[i] = c
    heap_f[i] = f
    return n + 1


@njit(cache=True, no_cpython_wrapper=True, no_cfunc_wrapper=True, _nrt=False)
def _sift_down(heap_c, heap_f, i, n, c0, f0):
    """Put (c0, f0) at slot ``i`` of the heap of the first ``n`` entries and
    move it down until both children are no cheaper (a slot past ``n`` is
    scratch: the popped root's)."""
    while True:
        j = 2 * i + 1
        if j >= n:
            break
        if j + 1 < n and heap_c[j + 1] < heap_c[j]:
            j += 1
        if heap_c[j] >= c0:
            break
        heap_c[i] = heap_c[j]
        heap_f[i] = heap_f[j]
        i = j
    heap_c[i] = c0
    heap_f[i] = f0


@njit(cache=True, no_cfunc_wrapper=True, nogil=True, _nrt=False)
def _h_add(pre_ptr, pre_act, add_ptr, add_fact, cost, h, ha, left, acc, done, heap_c, heap_f):
    """The h_add costs by a generalised Dijkstra, in place: ``h`` float[F + 1]
    holds 0 for the true facts (and the padding slot F), inf for the others;
    ``ha`` float[A] receives each action's cost plus its preconditions' (inf
    if unreachable).  ``pre_ptr/pre_act``: CSR of the actions each fact is a
    precondition of; ``add_ptr/add_fact``: CSR of each action's added facts.
    Scratch, allocated by the caller (numba compiles each allocation's own
    code, a cost of the first run): ``left`` int64[A] each action's number of
    preconditions, ``acc`` zero float[A], ``done`` False bool[F + 1] and the
    heap ``heap_c`` float, ``heap_f`` int64, both [F + len(add_fact) + 1]."""
    F = h.shape[0] - 1
    A = ha.shape[0]
    n = np.int64(0)   # not the literal 0: one compiled _push and _sift_down, not three
    for f in range(F):
        if h[f] == 0.0:
            heap_c[n] = 0.0
            heap_f[n] = f
            n += 1
    for a in range(A):
        ha[a] = np.inf
        if left[a] == 0:    # no precondition: reachable at its own cost
            ha[a] = cost[a]
            for k in range(add_ptr[a], add_ptr[a + 1]):
                g = add_fact[k]
                if cost[a] < h[g]:
                    h[g] = cost[a]
                    n = _push(heap_c, heap_f, n, cost[a], g)
    # the initial entries were appended unordered: heapify
    for start in range(n // 2 - 1, -1, -1):
        _sift_down(heap_c, heap_f, start, n, heap_c[start], heap_f[start])
    while n > 0:
        c, f = heap_c[0], heap_f[0]
        n -= 1
        # pop: move the last to the root and sift down
        _sift_down(heap_c, heap_f, np.int64(0), n, heap_c[n], heap_f[n])
        if done[f] or c > h[f]:
            continue
        done[f] = True
        for k in range(pre_ptr[f], pre_ptr[f + 1]):
            a = pre_act[k]
            acc[a] += c
            left[a] -= 1
            if left[a] == 0:
                ca = acc[a] + cost[a]
                ha[a] = ca
                for q in range(add_ptr[a], add_ptr[a + 1]):
                    g = add_fact[q]
                    if ca < h[g]:
                        h[g] = ca
                        n = _push(heap_c, heap_f, n, ca, g)


@njit(cache=True, no_cfunc_wrapper=True, nogil=True, _nrt=False)
def _relaxed_plan(ach_ptr, ach_act, ha, pre_ptr, pre_fact, done, todo, n, out):
    """FF's relaxed plan extraction (without derived rules), in place: the
    first ``n`` entries of ``todo`` are the facts to reach, a stack popped
    from its end (room for every push: each fact's cheapest achiever
    pushes its preconditions not ``done``); ``done`` bool[F + 1] marks the
    facts reached or true; ``out`` receives each reached fact's cheapest
    achiever under ``ha`` (the first of equal cost, in ``ach_act``'s
    order), one entry per fact.  Returns how many, -1 if a fact has no
    achiever of finite cost."""
    m = 0
    while n > 0:
        n -= 1
        f = todo[n]
        if done[f]:
            continue
        done[f] = True
        lo, hi = ach_ptr[f], ach_ptr[f + 1]
        if lo == hi:
            return -1
        best = ach_act[lo]
        bc = ha[best]
        for k in range(lo + 1, hi):
            a = ach_act[k]
            if ha[a] < bc:
                best = a
                bc = ha[a]
        if not np.isfinite(bc):
            return -1
        out[m] = best
        m += 1
        for k in range(pre_ptr[best], pre_ptr[best + 1]):
            p = pre_fact[k]
            if not done[p]:
                todo[n] = p
                n += 1
    return m


@njit(cache=True, no_cfunc_wrapper=True, nogil=True, _nrt=False)
def close_derived(facts, derived, strata, head, pos_ptr, pos, neg_ptr, neg):
    """The derived facts of ``facts`` recomputed in place, stratum by stratum
    to the least fixpoint (:func:`planner.grounding.derived.close`'s
    semantics, rules without numeric conditions)."""
    for k in range(derived.shape[0]):
        facts[derived[k]] = False
    for s in range(strata.shape[0] - 1):
        changed = True
        while changed:
            changed = False
            for r in range(strata[s], strata[s + 1]):
                if facts[head[r]]:
                    continue
                ok = True
                for k in range(pos_ptr[r], pos_ptr[r + 1]):
                    if not facts[pos[k]]:
                        ok = False
                        break
                if ok:
                    for k in range(neg_ptr[r], neg_ptr[r + 1]):
                        if facts[neg[k]]:
                            ok = False
                            break
                if ok:
                    facts[head[r]] = True
                    changed = True


def by_fact(pre_lists: list[np.ndarray], F: int) -> tuple[np.ndarray, np.ndarray, np.ndarray]:
    """The h_add Dijkstra's table of preconditions by fact: ``pre_act`` and
    ``pre_ptr`` (the CSR of the actions each fact, and the padding slot F,
    is a precondition of) and ``n_pre``, each action's number of them."""
    n_pre = np.array([len(x) for x in pre_lists], dtype=np.int64)
    acts = np.repeat(np.arange(len(pre_lists)), n_pre)
    facts = np.concatenate(pre_lists + [np.zeros(0, np.int64)]).astype(np.int64)
    order = np.argsort(facts, kind="stable")
    return acts[order], np.searchsorted(facts[order], np.arange(F + 2)).astype(np.int64), n_pre

