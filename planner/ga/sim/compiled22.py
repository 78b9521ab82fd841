"""The PDDL 2.2 tables of a grounded task for the fitness kernel
(:class:`planner.ga.sim.kernel22.Ext`), and the informed operators' view of them.

A task without timed literals or derived predicates has no :class:`Ext`
(``None``): its kernel is the plain one.
"""

from __future__ import annotations

import numpy as np

from planner.ga.sim.compiled import CompiledTask
from planner.ga.sim.kernel22 import Ext
from planner.grounding.task import GroundTask


def _csr(lists: list[list[int]], dtype=np.int64) -> tuple[np.ndarray, np.ndarray]:
    ptr = np.zeros(len(lists) + 1, dtype=dtype)
    ptr[1:] = np.cumsum([len(x) for x in lists])
    flat = np.array([v for x in lists for v in x], dtype=np.int32)
    return ptr, flat


def ext_bundle(task: GroundTask, c: CompiledTask) -> Ext | None:
    """The :class:`Ext` of ``task`` (compiled as ``c``), None when it has
    neither timed literals nor derived rules."""
    tl, dr = task.timed, task.derived
    has_tl = tl is not None and len(tl) > 0
    has_dr = dr is not None and len(dr) > 0
    if not has_tl and not has_dr:
        return None
    F = c.num_facts
    A = c.cond_pos.shape[0]
    if has_tl:
        ev_time = np.asarray(tl.time, dtype=np.float64)
        ev_add = np.asarray(tl.add, dtype=np.bool_)
        per_fact: list[list[int]] = [[] for _ in range(F)]
        for e, f in enumerate(np.asarray(tl.fact).tolist()):
            per_fact[f].append(e)
        timed_mask = np.zeros(F + 1, dtype=bool)
        timed_mask[np.asarray(tl.fact)] = True
    else:
        ev_time, ev_add = np.zeros(0), np.zeros(0, dtype=np.bool_)
        per_fact = [[] for _ in range(F)]
        timed_mask = np.zeros(F + 1, dtype=bool)
    fev_ptr, fev = _csr(per_fact)
    touched = np.concatenate([c.cond_pos.reshape(A, -1), c.cond_neg.reshape(A, -1),
                              c.add.reshape(A, -1), c.delete.reshape(A, -1)], axis=1)
    tf_lists = []
    for a in range(A):
        row = touched[a]
        row = np.unique(row[row >= 0])
        tf_lists.append(row[timed_mask[row]].tolist())
    tf_ptr, tf = _csr(tf_lists)
    tf_need = np.array([_need(c, a, s, f) for a in range(A) for f in tf_lists[a]
                        for s in range(3)], dtype=np.int8)
    longest = max([sum(len(per_fact[f]) for f in x) for x in tf_lists] + [0])
    if has_dr:
        order, r_back = _rule_order(dr)
        r_head = np.asarray(dr.head, dtype=np.int32)[order]
        r_strata = np.asarray(dr.strata, dtype=np.int32)
        pos = [dr.pos[dr.pos_start[r]:dr.pos_start[r + 1]].tolist() for r in order]
        neg = [dr.neg[dr.neg_start[r]:dr.neg_start[r + 1]].tolist() for r in order]
        (r_pos_ptr, r_pos), (r_neg_ptr, r_neg) = _csr(pos, np.int32), _csr(neg, np.int32)
        derived = np.nonzero(np.asarray(dr.derived))[0].astype(np.int32)
    else:
        r_head = np.zeros(0, np.int32)
        r_strata = np.zeros(1, np.int32)
        r_pos_ptr = r_neg_ptr = np.zeros(1, np.int32)
        r_pos = r_neg = derived = np.zeros(0, np.int32)
        r_back = np.zeros(0, dtype=np.bool_)
    return Ext(ev_time, ev_add, fev_ptr, fev, tf_ptr, tf, tf_need,
               np.nonzero(timed_mask[:F])[0].astype(np.int32), np.zeros(F, dtype=np.bool_),
               np.zeros(2 * longest + 1), r_head, r_strata, r_pos_ptr, r_pos, r_neg_ptr, r_neg,
               derived, r_back)


def _need(c: CompiledTask, a: int, s: int, f: int) -> int:
    """1: action ``a`` needs fact ``f`` true in condition slot ``s``, 2:
    false, 0: neither (the padded rows end at the first -1)."""
    for rows, code in ((c.cond_pos, 1), (c.cond_neg, 2)):
        for g in rows[a, s].tolist():
            if g < 0:
                break
            if g == f:
                return code
    return 0


def _rule_order(dr) -> tuple[np.ndarray, np.ndarray]:
    """The rules of each stratum in dependency order (a rule after the rules
    of the derived facts its body reads, where there is no cycle), and per
    rule in that order whether a rule not after it reads its head: only then
    can its firing call for another pass of the fixpoint."""
    order: list[int] = []
    for s in range(len(dr.strata) - 1):
        rules = list(range(int(dr.strata[s]), int(dr.strata[s + 1])))
        heads = {int(dr.head[r]) for r in rules}
        needs = {r: {int(f) for f in dr.pos[dr.pos_start[r]:dr.pos_start[r + 1]]} & heads
                 for r in rules}
        left: dict[int, int] = {}
        for r in rules:
            left[int(dr.head[r])] = left.get(int(dr.head[r]), 0) + 1
        done: set[int] = set()
        todo = rules
        while todo:
            ready = [r for r in todo if needs[r] <= done]
            if not ready:   # a cycle: the rest in their order
                order += todo
                break
            order += ready
            for r in ready:
                h = int(dr.head[r])
                left[h] -= 1
                if left[h] == 0:
                    done.add(h)
            taken = set(ready)
            todo = [r for r in todo if r not in taken]
    back = np.zeros(len(order), dtype=np.bool_)
    start = 0
    for s in range(len(dr.strata) - 1):
        n = int(dr.strata[s + 1] - dr.strata[s])
        read: set[int] = set()
        for i, r in enumerate(order[start:start + n]):
            read |= {int(f) for f in dr.pos[dr.pos_start[r]:dr.pos_start[r + 1]]}
            back[start + i] = int(dr.head[r]) in read
        start += n
    return np.asarray(order, dtype=np.int64), back


def timed_adds(task: GroundTask) -> np.ndarray:
    """bool[F]: facts some timed literal makes true (reached by waiting)."""
    out = np.zeros(task.num_facts, dtype=bool)
    tl = task.timed
    if tl is not None and len(tl):
        out[np.asarray(tl.fact)[np.asarray(tl.add)]] = True
    return out


def derived_sources(task: GroundTask) -> list[list[tuple[int, bool]]] | None:
    """Per fact, the basic (not derived) facts a rule chain to it reads, each
    with True when making it true helps make the fact true (a positive body
    literal, or a negative one under a negation) and False when making it
    false does; empty for a basic fact, None without rules.  Follows
    derived body facts through their own rules."""
    dr = task.derived
    if dr is None or not len(dr):
        return None
    F = task.num_facts
    is_d = np.asarray(dr.derived)
    body: dict[int, list[tuple[int, bool]]] = {}
    for r in range(len(dr.head)):
        h = int(dr.head[r])
        lits = body.setdefault(h, [])
        lits += [(int(f), True) for f in dr.pos[dr.pos_start[r]:dr.pos_start[r + 1]]]
        lits += [(int(f), False) for f in dr.neg[dr.neg_start[r]:dr.neg_start[r + 1]]]
    out: list[list[tuple[int, bool]]] = [[] for _ in range(F)]
    for h in body:
        seen, todo, basic = {(h, True)}, [(h, True)], set()
        while todo:
            g, sign = todo.pop()
            for f, pos in body.get(g, ()):
                lit = (f, pos == sign)
                if is_d[f]:
                    if lit not in seen:
                        seen.add(lit)
                        todo.append(lit)
                else:
                    basic.add(lit)
        out[h] = sorted(basic)
    return out
