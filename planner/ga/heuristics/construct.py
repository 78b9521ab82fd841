"""Constructed chromosomes for part of the initial population.

A random start needs many generations before its repairs chain the achievers
of every goal atom together (satellite-time-simple 15: over a minute).  A
constructed chromosome starts with such a chain: for each goal atom in a
random order, the agent that would finish it first (its plan's duration so
far + the h_add estimate of the achiever from the current state) gets the
achiever, whose start facts are reached first by recursion, the costliest
first (cheap facts such as a pointing direction are the ones a later step
clobbers, so they are reached last, just before the step that needs them).
That is means-ends analysis guided by the delete relaxation, simulated on
the real state as the fitness kernel simulates it (deletes, negative and
numeric conditions, numeric effects), linearised into the encoding's agent
and task genes; a goal atom the construction cannot reach is left to the
search.  A goal atom's achiever must leave every goal atom made
false so far reachable again (a vehicle that left its base must still have
the battery to return): checked on a copy, else the next agent's achiever is
tried.  Noise on the achiever estimates and the random goal order make the
constructed individuals differ.

A step's negative conditions are made true too: each fact it forbids is
made false by the cheapest step that deletes it, of any agent (a package
that rode along by a conditional effect is unloaded before it is loaded
again).  Failing that, the variant of the same action that applies in the
state reached is taken (a split conditional effect's variant also says
which other effects do not fire).  A precondition's achiever is first the
consumer's agent's, then any agent's (the plane's package comes by truck).
Where the goal has numeric conditions (houses to build), a numeric condition
the achievers cannot meet is made true by repeating the step that moves it
the right way (fell timber until there are two), and so are the goal's own.

When no construction reaches every goal atom (derived goals that hold
only in one joint configuration, such as every line of a power network fed
with no breaker affected, or every process of a protocol blocked, with
derived predicates or without; a long chain such as an airplane's taxi to
its runway, past the recursion's budget; a resource misjudged), a greedy
best-first search over the simulated states (:func:`best_first`, guided by
a relaxed plan in which derived rules are free actions, its work bounded
by the task's size) supplies the first row instead.
"""

from __future__ import annotations

import numpy as np
from numba import njit

from planner.ga.encoding import Encoding
from planner.ga.sim import kernel
from planner.ga.sim.compiled import CompiledTask, actions_by_item
from planner.ga.sim.fitness import initial_durations
from planner.ga.sim.rules import _cmp, _effect_value, _lin
from planner.grounding.derived import close
from planner.grounding.semantics import State

INF = np.inf
#: the share of the goal atoms a constructed row of a plain task may miss and
#: still be kept (:func:`planner.ga.init._first_population`): the search
#: completes it; a row that misses more was lost, and the best-first search
#: starts the population instead
LOST = 0.05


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


def _row_sets(rows: np.ndarray) -> list[np.ndarray]:
    """Each row's non-negative values, sorted, without repeats: the
    ``np.unique`` of each row, in one sort (a list comprehension of
    ``np.unique`` took 1 s of CPU on a 20 x 60 mission, 14,880 actions)."""
    if rows.shape[0] == 0:
        return []
    big = np.iinfo(np.int64).max
    srt = np.sort(np.where(rows >= 0, rows, big).astype(np.int64), axis=1)
    keep = srt != big
    keep[:, 1:] &= srt[:, 1:] != srt[:, :-1]
    return np.split(srt[keep], np.cumsum(keep.sum(axis=1))[:-1])


@njit(cache=True, no_cfunc_wrapper=True, nogil=True, _nrt=False)
def _close(facts, derived, strata, head, pos_ptr, pos, neg_ptr, neg):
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


def _siblings(enc: Encoding) -> dict[int, list[int]]:
    """The other variants of each grounded action that has some (the same
    name, arguments and agent: a disjunctive condition or a split
    conditional effect, :mod:`planner.grounding.conditional`), empty when
    no action has any.  Why: the construction reaches a variant's positive
    conditions only, and a split conditional effect's variant also says
    which other effects do not fire (no other package in the truck); in the
    state reached, the variant that applies is the step to take."""
    labels = enc.task_labels
    if len(set(labels)) == len(labels):
        return {}
    groups: dict[tuple[str, int], list[int]] = {}
    for a, (t, ag) in enumerate(zip(enc.action_task.tolist(), enc.action_agent.tolist())):
        groups.setdefault((labels[t], ag), []).append(a)
    return {a: [b for b in g if b != a] for g in groups.values() if len(g) > 1 for a in g}


def _acting_on(slots: np.ndarray, n: int) -> tuple[np.ndarray, np.ndarray, np.ndarray]:
    """:func:`planner.ga.sim.compiled.actions_by_item` of ``slots`` with the item
    of each pair: the sorted (item, action) pairs without repeats, ``item``
    and ``act`` (int64), and ``ptr`` (int64[n + 1]) where each item's
    actions start."""
    ptr, act = actions_by_item(np.asarray(slots), n)
    return np.repeat(np.arange(n, dtype=np.int64), np.diff(ptr)), act.astype(np.int64), ptr


def _by_fact(pre_lists: list[np.ndarray], F: int) -> tuple[np.ndarray, np.ndarray, np.ndarray]:
    """The h_add Dijkstra's table of preconditions by fact: ``pre_act`` and
    ``pre_ptr`` (the CSR of the actions each fact, and the padding slot F,
    is a precondition of) and ``n_pre``, each action's number of them."""
    n_pre = np.array([len(x) for x in pre_lists], dtype=np.int64)
    acts = np.repeat(np.arange(len(pre_lists)), n_pre)
    facts = np.concatenate(pre_lists + [np.zeros(0, np.int64)]).astype(np.int64)
    order = np.argsort(facts, kind="stable")
    return acts[order], np.searchsorted(facts[order], np.arange(F + 2)).astype(np.int64), n_pre


class Constructor:
    """The grounded task's arrays in the form the construction reads, built
    once per population."""

    def __init__(self, compiled: CompiledTask, enc: Encoding, goal_pos: np.ndarray,
                 task=None) -> None:
        c = compiled
        F = c.num_facts
        A = c.cond_pos.shape[0]
        self.F, self.A, self.enc = F, A, enc
        self.init = np.asarray(c.init, dtype=bool)
        self.goal = np.asarray(goal_pos, dtype=np.int64)
        dur = np.nan_to_num(initial_durations(c), nan=1.0)
        dur = np.maximum(dur, 0.0)
        pos_mean = float(dur[dur > 0].mean()) if (dur > 0).any() else 1.0
        # h_add cost of an action: its duration, plus a little so that
        # zero-duration steps still count
        self.cost = dur + 0.1 * pos_mean
        self.dur = dur
        # relaxed preconditions: every positive condition (start, over all, end
        # except what the start itself adds); slot F stands for padding
        pre = c.cond_pos.astype(np.int64).copy()
        # (all rows at once: a loop of np.isin took ~2 s at 94,520 actions; a
        # padding -1 matching a padding -1 changes nothing)
        start_add = c.add[:, 0, :]
        pre[:, 2][(pre[:, 2, :, None] == start_add[:, None, :]).any(axis=2)] = -1
        pre = pre.reshape(A, -1)
        # compact: the valid conditions first, as few columns as the longest needs
        pre = np.take_along_axis(pre, np.argsort(pre < 0, axis=1, kind="stable"), axis=1)
        pre = pre[:, :max(int((pre >= 0).sum(axis=1).max(initial=0)), 1)]
        self.pre = np.ascontiguousarray(np.where(pre < 0, F, pre))
        add = c.add.reshape(A, -1).astype(np.int64)
        self.ach_fact, self.ach_act, starts = _acting_on(add, F)
        self.ach_ptr = starts
        self.adds = np.ascontiguousarray(add)
        self.c = c
        self.durative = bool(c.durative)
        self.init_values = np.append(np.asarray(c.init_values, dtype=np.float64), np.nan)
        self.agent = enc.action_agent
        self.task = enc.action_task
        # each action's relaxed preconditions as a small array (recursion order)
        self.pre_list = _row_sets(pre)
        # the Dijkstra's tables: fact -> actions it is a precondition of, and
        # action -> facts it adds (each without repeats)
        self.pre_act, self.pre_ptr, self.n_pre = _by_fact(self.pre_list, F)
        by_act = np.lexsort((self.ach_fact, self.ach_act))
        self.add_fact = self.ach_fact[by_act].astype(np.int64)
        self.add_ptr = np.searchsorted(self.ach_act[by_act], np.arange(A + 1)).astype(np.int64)
        self.siblings = _siblings(enc)
        self._pddl22(task)
        self._negative_conditions()
        self._producers()

    def _pddl22(self, task) -> None:
        """PDDL 2.2: a fact a timed literal adds costs nothing (it is reached
        by waiting; the kernel's scheduler waits) and conditions on timed
        facts are left to the scheduler; a derived fact is reached through
        its rules, which join the relaxation as actions of cost 0."""
        F = self.F
        self.free = np.zeros(F, dtype=bool)
        self.timed = np.zeros(F + 1, dtype=bool)
        self.rules = None
        self.close_args = None
        if task is None:
            return
        tl, dr = task.timed, task.derived
        if tl is not None and len(tl):
            self.free[np.asarray(tl.fact)[np.asarray(tl.add)]] = True
            self.timed[np.asarray(tl.fact)] = True
        if dr is None or not len(dr):
            return
        self.rules = dr
        self.is_derived = np.asarray(dr.derived)
        bodies = [np.unique(dr.pos[dr.pos_start[r]:dr.pos_start[r + 1]]).astype(np.int64)
                  for r in range(len(dr.head))]
        self.rule_body = bodies
        self.rules_of: dict[int, list[int]] = {}
        for r, h in enumerate(dr.head.tolist()):
            self.rules_of.setdefault(h, []).append(r)
        R = len(bodies)
        # the rules join the Dijkstra's tables as actions A, A + 1, ...
        self.pre_act, self.pre_ptr, self.n_pre = _by_fact(self.pre_list + bodies, F)
        heads = np.asarray(dr.head, dtype=np.int64)
        self.add_fact = np.concatenate([self.add_fact, heads])
        self.add_ptr = np.concatenate([self.add_ptr, self.add_ptr[-1] + np.arange(1, R + 1)])
        self.h_cost = np.concatenate([self.cost, np.zeros(R)])
        self.close_args = None if np.asarray(dr.numeric).any() else (
            np.nonzero(self.is_derived)[0].astype(np.int64),
            np.asarray(dr.strata, dtype=np.int64), heads,
            np.asarray(dr.pos_start, dtype=np.int64), np.asarray(dr.pos, dtype=np.int64),
            np.asarray(dr.neg_start, dtype=np.int64), np.asarray(dr.neg, dtype=np.int64))

    def _negative_conditions(self) -> None:
        """Each action's negative start and over-all conditions (those on
        timed facts are the scheduler's; an over-all one the start itself
        deletes holds anyway) and, per fact, the actions that delete it:
        what the construction needs to make a fact false before a step that
        forbids it (unload before loading again).  Empty when no action has
        a negative condition."""
        c, F, A = self.c, self.F, self.A
        neg = c.cond_neg[:, :2, :].astype(np.int64).copy()
        start_del = c.delete[:, 0, :]
        neg[:, 1][(neg[:, 1, :, None] == start_del[:, None, :]).any(axis=2)] = -1
        neg = neg.reshape(A, -1)
        neg[(neg >= 0) & self.timed[np.maximum(neg, 0)]] = -1
        self.neg_list = _row_sets(neg) if (neg >= 0).any() else None
        if self.neg_list is None:
            return
        _, self.del_act, self.del_ptr = _acting_on(c.delete, F)

    def _producers(self) -> None:
        """Per numeric fluent, the actions with an effect on it (start or
        end): what the construction may repeat to make a numeric condition
        true (fell timber until there are two).  Only for a goal with
        numeric conditions (houses to build), which nothing else reaches;
        where numbers are only spent on the way (batteries), changing the
        agent was measured better than producing: the case study's seeded
        runs got longer with it (8 of 10 changed, s1 2491 -> 3026).  None
        otherwise, or when no action has a numeric effect."""
        c = self.c
        self.producers = None
        if not (np.asarray(c.neff_n).any() and int(c.goal_nn[0]) > 0):
            return
        fluent, act, ptr = _acting_on(np.asarray(c.neff_fluent), c.num_fluents)
        self.producers = {j: act[ptr[j]:ptr[j + 1]] for j in np.unique(fluent).tolist()}

    def change(self, b: int, idx: np.ndarray, coef: np.ndarray, values: np.ndarray) -> float:
        """How much step ``b``'s numeric effects change ``sum coef * value``
        of the fluents ``idx`` (read from ``values``, the step's duration
        among them)."""
        c = self.c
        vs = values.copy()
        self._set_duration(b, vs)
        out = 0.0
        for s in range(2 if self.durative else 1):
            for k in range(int(c.neff_n[b, s])):
                j = int(c.neff_fluent[b, s, k])
                hit = np.nonzero(idx == j)[0]
                if not len(hit):
                    continue
                rhs = _lin(c.neff_idx[b, s, k], c.neff_coef[b, s, k], c.neff_const[b, s, k], vs)
                new = _effect_value(int(c.neff_op[b, s, k]), vs[j], rhs)
                out += float(coef[hit].sum()) * (new - vs[j])
        return out

    def numeric_ok(self, a: int, values: np.ndarray) -> bool:
        """Whether step ``a``'s numeric start conditions hold on ``values``."""
        c = self.c
        if not c.ncond_n[a, 0]:
            return True
        vs = values.copy()
        self._set_duration(a, vs)
        return all(_cmp(_lin(c.ncond_idx[a, 0, k], c.ncond_coef[a, 0, k], c.ncond_const[a, 0, k],
                             vs), int(c.ncond_op[a, 0, k])) for k in range(c.ncond_n[a, 0]))

    def deleters(self, f: int) -> np.ndarray:
        return self.del_act[self.del_ptr[f]:self.del_ptr[f + 1]]

    def close(self, state: np.ndarray, values: np.ndarray) -> None:
        """Recompute the derived facts of ``state`` in place (rules without
        numeric conditions: :func:`_close`; else
        :func:`planner.grounding.derived.close`, the reference)."""
        if self.rules is None:
            return
        dr = self.rules
        if self.close_args is None:
            state[:] = close(dr, State(state, values[:-1])).facts
            return
        _close(state, *self.close_args)

    # ------------------------------------------------------------ relaxation
    def h_add(self, state: np.ndarray) -> tuple[np.ndarray, np.ndarray]:
        """(fact cost float[F + 1], action cost float[A]) of the additive
        heuristic from ``state``: 0 for true facts, else the cheapest
        achiever's cost, an action costing its own plus its preconditions'."""
        h, ha = self._h_add_all(state)
        return h, ha[:self.A]

    def h_ff(self, state: np.ndarray) -> tuple[float, list[int]]:
        """(cost, actions) of a relaxed plan from ``state`` to the goal atoms:
        each false fact's cheapest achiever under h_add (an action or a
        derived rule, which costs nothing), their preconditions in turn.
        The actions are the plan's (a rule is not listed); inf if a goal atom
        is unreachable even so."""
        h, ha = self._h_add_all(state)
        if not np.isfinite(h[self.goal]).all():
            return INF, []
        A = self.A
        done = np.zeros(self.F + 1, dtype=bool)
        done[:self.F] = state | self.free
        done[self.F] = True
        todo = [int(g) for g in self.goal if not done[g]]
        acts: list[int] = []
        total = 0.0
        while todo:
            f = todo.pop()
            if done[f]:
                continue
            done[f] = True
            cand = self.adders(f)
            best, bc = -1, INF
            if len(cand):
                k = int(np.argmin(ha[cand]))
                best, bc = int(cand[k]), float(ha[cand[k]])
            if self.rules is not None:
                for r in self.rules_of.get(f, ()):
                    if ha[A + r] < bc or (ha[A + r] == bc and best < A):
                        best, bc = A + r, float(ha[A + r])
            if best < 0 or not np.isfinite(bc):
                return INF, []
            if best < A:
                acts.append(best)
                total += float(self.cost[best])
                body = self.pre_list[best]
            else:
                body = self.rule_body[best - A]
            todo.extend(int(p) for p in body if not done[p])
        return total, acts

    def _h_add_all(self, state: np.ndarray) -> tuple[np.ndarray, np.ndarray]:
        h = np.full(self.F + 1, INF)
        h[:self.F][state] = 0.0
        h[:self.F][self.free] = 0.0
        h[self.F] = 0.0
        n = self.A if self.rules is None else self.A + len(self.rule_body)
        ha = np.empty(n)
        m = self.F + len(self.add_fact) + 1
        _h_add(self.pre_ptr, self.pre_act, self.add_ptr, self.add_fact,
               self.cost if self.rules is None else self.h_cost, h, ha, self.n_pre.copy(),
               np.zeros(n), np.zeros(self.F + 1, dtype=np.bool_), np.empty(m),
               np.empty(m, dtype=np.int64))
        return h, ha

    def adders(self, f: int) -> np.ndarray:
        return self.ach_act[self.ach_ptr[f]:self.ach_ptr[f + 1]]

    # ------------------------------------------------------------- execution
    # The compressed sequential step, as the fitness kernel simulates it: the
    # duration from the values at the start, the start condition, the start
    # effects, the over-all and end conditions, the end effects.
    def applicable(self, a: int, state: np.ndarray, values: np.ndarray) -> bool:
        """Whether step ``a`` applies in (``state``, ``values``)."""
        if not self._holds(a, 0, state, values):
            return False
        if not self.durative:
            return True
        st, vs = state.copy(), values.copy()
        self._effect(a, 0, st, vs)
        self.close(st, vs)
        return self._holds(a, 1, st, vs) and self._holds(a, 2, st, vs)

    def apply(self, a: int, state: np.ndarray, values: np.ndarray) -> None:
        self._set_duration(a, values)
        self._effect(a, 0, state, values)
        if self.durative:
            self._effect(a, 1, state, values)
        self.close(state, values)

    def _set_duration(self, a: int, values: np.ndarray) -> None:
        c = self.c
        values[-1] = _lin(c.dur_idx[a], c.dur_coef[a], c.dur_const[a], values)

    def _holds(self, a: int, s: int, state: np.ndarray, values: np.ndarray) -> bool:
        c = self.c
        p, n = c.cond_pos[a, s], c.cond_neg[a, s]
        p, n = p[(p >= 0) & ~self.timed[p]], n[(n >= 0) & ~self.timed[n]]
        if not state[p].all() or state[n].any():
            return False
        if c.ncond_n[a, s]:
            if s == 0:
                self._set_duration(a, values)
            for k in range(c.ncond_n[a, s]):
                v = _lin(c.ncond_idx[a, s, k], c.ncond_coef[a, s, k], c.ncond_const[a, s, k],
                         values)
                if not _cmp(v, int(c.ncond_op[a, s, k])):
                    return False
        return True

    def _effect(self, a: int, s: int, state: np.ndarray, values: np.ndarray) -> None:
        c = self.c
        d, ad = c.delete[a, s], c.add[a, s]
        state[d[d >= 0]] = False
        state[ad[ad >= 0]] = True
        m = int(c.neff_n[a, s])
        if m:
            if s == 0:
                self._set_duration(a, values)
            new = []
            for k in range(m):
                rhs = _lin(c.neff_idx[a, s, k], c.neff_coef[a, s, k], c.neff_const[a, s, k],
                           values)
                j = int(c.neff_fluent[a, s, k])
                new.append((j, _effect_value(int(c.neff_op[a, s, k]), values[j], rhs)))
            for j, v in new:
                values[j] = v

    # ---------------------------------------------------------- construction
    def plan(self, rng: np.random.Generator, noise: float = 0.3,
             max_steps: int | None = None, prefix: list[int] | None = None) -> list[int]:
        """A sequence of grounded actions that reaches as many goal atoms as
        the construction can (see the module docstring).  ``prefix``: actions
        to start with (a warm start: an old plan's steps), each kept when it
        applies in the state the ones before reached, else left out."""
        run = _Run(self, rng, noise)
        limit = max_steps if max_steps is not None else 20 * len(self.goal) + 200
        for a in prefix or ():
            if self.applicable(a, run.state, run.values):
                self.apply(a, run.state, run.values)
                run.steps.append(a)
                if self.agent[a] >= 0:
                    run.ready[self.agent[a]] += self.dur[a]
        goals = [int(g) for g in self.goal]
        for _round in range(3):
            todo = [goals[i] for i in rng.permutation(len(goals)) if not run.state[goals[i]]]
            if not todo:
                break
            for g in todo:
                if run.state[g] or len(run.steps) >= limit:
                    continue
                run.refresh()
                if np.isfinite(run.h[g]):
                    run.achieve_protected(g, goals, limit)
        run.numeric_goals(limit)
        return run.steps

    def chromosome(self, steps: list[int]) -> np.ndarray:
        """The genes of a sequence of grounded actions (:meth:`Encoding.chromosome`)."""
        return self.enc.chromosome(steps)


class _Run:
    """One construction: the simulated state, the steps so far, each agent's
    plan duration, and the h_add estimates (recomputed lazily when a step
    made a fact false that they counted as free)."""

    def __init__(self, con: Constructor, rng: np.random.Generator, noise: float) -> None:
        self.con = con
        self.state = con.init.copy()
        self.values = con.init_values.copy()
        self.ready = np.zeros(max(con.enc.n_agents, 1))
        self.steps: list[int] = []
        self.stack: set[int] = set()
        self.jitter = 1.0 + noise * rng.random(con.A)
        self.h = self.ha = None
        self.changed = True
        # a bound on the work: failed branches are taken back, so the step
        # limit alone does not bound the recursion
        self.calls = 0
        self.banned: set[int] = set()   # goal achievers that failed achieve_protected
        # goal atoms made false, to be made true again: the agent that did it
        # in the last check (-1: none or unknown)
        self.owed: dict[int, int] = {}
        self.budget = 40 * len(con.goal) + 400
        # numeric conditions made true by repeated producers: only once the
        # achievers that need none have failed (a battery's vehicle is
        # changed before it is recharged)
        self.produce = False

    def refresh(self, force: bool = False) -> None:
        if self.changed or force:
            self.h, ha = self.con.h_add(self.state)
            self.ha = ha * self.jitter
            self.changed = False

    def choose(self, f: int, agent: int, top: bool, skip: set[int],
               cand: np.ndarray | None = None) -> int:
        """The achiever of ``f`` to use: of the least estimate from the state
        now (plus the agent's plan duration so far for a goal atom, i.e. the
        agent that would finish it first; for a precondition, the consumer's
        own agent's achievers when it has any); of ``cand`` when given (the
        deleters of a fact to make false)."""
        con = self.con
        cand = con.adders(f) if cand is None else cand
        skip = skip | self.banned if top and self.banned else skip
        if skip:
            cand = cand[~np.isin(cand, list(skip))]
        if len(cand) == 0:
            return -1
        pre = con.pre[cand]
        false_now = ~np.append(self.state, True)[pre]
        if self.changed and (false_now & (self.h[pre] == 0)).any():
            self.refresh()      # a step made a fact false that the estimates counted free
        est = np.where(false_now, self.h[pre], 0.0).sum(axis=1) + con.cost[cand]
        est = est * self.jitter[cand]
        ok = np.isfinite(est)
        if not ok.any():
            return -1
        cand, est = cand[ok], est[ok]
        ag = con.agent[cand]
        wait = np.where(ag >= 0, self.ready[np.maximum(ag, 0)], 0.0)
        if top:
            est = est + wait
        elif agent >= 0:
            mine = (ag == agent) | (ag < 0)
            if mine.any():
                cand, est = cand[mine], est[mine]
            else:
                est = est + wait
        return int(cand[int(np.argmin(est))])

    def save(self) -> tuple:
        return (self.state.copy(), self.values.copy(), self.ready.copy(), len(self.steps),
                set(self.banned))

    def restore(self, saved: tuple) -> None:
        self.state, self.values, self.ready = saved[0].copy(), saved[1].copy(), saved[2].copy()
        del self.steps[saved[3]:]
        self.banned = set(saved[4])
        self.changed = True

    def achieve_protected(self, g: int, goals: list[int], limit: int) -> bool:
        """Achieve goal atom ``g`` such that the goal atoms made false so far
        (a vehicle that left its base) can still be made true again
        afterwards (every battery still takes its vehicle back): tried on a
        copy and forgotten; an achiever that fails the check is banned and
        the next agent's tried."""
        for _try in range(3):
            self.calls = 0
            held = [x for x in goals if self.state[x] and x != g]
            before = self.save()
            if not self.achieve(g, -1, True, limit):
                self.restore(before)
                return False
            lost = [x for x in held if not self.state[x]]
            # the owed atoms this attempt may have made harder: those whose
            # last check used an agent that acted now (or none)
            acted = {int(self.con.agent[a]) for a in self.steps[before[3]:]}
            check = [x for x in sorted(set(self.owed) | set(lost)) if not self.state[x]
                     and (x in lost or self.owed.get(x, -1) < 0 or self.owed[x] in acted)]
            if not check:
                return True
            after = self.save()
            back = True
            users = {}
            for x in check:
                self.calls = 0
                self.refresh()
                n = len(self.steps)
                if not self.achieve(x, -1, True, limit):
                    back = False
                    break
                users[x] = int(self.con.agent[self.steps[-1]]) if len(self.steps) > n else -1
            self.restore(after)
            if back:
                for x in lost:
                    self.owed.setdefault(x, -1)
                self.owed.update(users)
                return True
            used = self.steps[-1] if len(self.steps) > before[3] else -1
            self.restore(before)
            if used < 0:
                return False
            self.banned.add(used)
        return False

    def achieve(self, f: int, agent: int, top: bool, limit: int) -> bool:
        """Make fact ``f`` true (appending to the steps); False if it could
        not, with everything as it was (a failed achiever's steps are taken
        back: they may have spent an agent's battery)."""
        if self.state[f] or self.con.free[f]:
            return True
        if self.con.rules is not None and self.con.is_derived[f]:
            return self._derive(f, agent, limit)
        self.calls += 1
        if (f in self.stack or len(self.steps) >= limit or len(self.stack) > 50
                or self.calls > self.budget):
            return False
        self.stack.add(f)
        try:
            if self._achieve_by(f, agent, top, limit):
                return True
            if self.con.producers is None or self.produce:
                return False
            self.produce = True
            try:
                return self._achieve_by(f, agent, top, limit)
            finally:
                self.produce = False
        finally:
            self.stack.discard(f)

    def _achieve_by(self, f: int, agent: int, top: bool, limit: int) -> bool:
        tried: set[int] = set()
        # for a precondition, the consumer's agent's two best achievers, then
        # the best of any agent (a package the plane cannot reach comes by
        # truck)
        for choice in range(4 if top else 3):
            if choice == 2 and not top and agent < 0:
                return False
            a = self.choose(f, -1 if choice == 2 else agent, top, tried)
            if a < 0:
                return False
            saved = (self.state.copy(), self.values.copy(), self.ready.copy(),
                     len(self.steps))
            if self._do(a, f, agent, limit):
                return True
            self.state, self.values, self.ready = saved[0], saved[1], saved[2]
            del self.steps[saved[3]:]
            self.changed = True
            tried.add(a)
        return False

    def make_numeric(self, key, idx: np.ndarray, coef: np.ndarray, const: float, op: int,
                     agent: int, limit: int) -> bool:
        """Make ``sum coef * value + const op 0`` true by repeating the step
        that moves it the right way at the least estimate (its own
        conditions reached first), at most 12 steps; False, with everything
        as it was, if it could not.  ``key`` names the condition on the
        recursion's stack."""
        con = self.con
        m = idx >= 0
        idx, coef = idx[m], coef[m]
        if key in self.stack or self.calls > self.budget:
            return False
        self.stack.add(key)
        saved = self.save()
        try:
            for _rep in range(12):
                v = _lin(idx, coef, const, self.values)
                if _cmp(v, op):
                    return True
                if len(self.steps) >= limit or v != v:
                    break
                want = 1.0 if op in (kernel.OP_GE, kernel.OP_GT) else (
                    -1.0 if op in (kernel.OP_LE, kernel.OP_LT) else -np.sign(v))
                cand = np.unique(np.concatenate(
                    [con.producers.get(int(j), np.zeros(0, np.int64)) for j in idx] or
                    [np.zeros(0, np.int64)])).astype(np.int64)
                cand = np.asarray([b for b in cand.tolist()
                                   if want * con.change(b, idx, coef, self.values) > 0],
                                  dtype=np.int64)
                if self.changed:
                    self.refresh()
                # the producers whose own numeric conditions hold now first
                # (fell timber where a cabin can stand, before unloading a
                # cart that carries none)
                ready = np.asarray([con.numeric_ok(b, self.values) for b in cand.tolist()],
                                   dtype=bool)
                done = False
                tried: set[int] = set()
                for choice in range(3):
                    pool = cand[ready] if choice < 2 and ready.any() else cand
                    b = self.choose(-1, agent, False, tried, cand=pool)
                    if b < 0:
                        break
                    before = self.save()
                    self.calls += 1
                    if self._do(b, -1, agent, limit) and \
                            want * (_lin(idx, coef, const, self.values) - v) > 0:
                        done = True
                        break
                    self.restore(before)
                    tried.add(b)
                if not done:
                    break
            if _cmp(_lin(idx, coef, const, self.values), op):
                return True
            self.restore(saved)
            return False
        finally:
            self.stack.discard(key)

    def _numeric_conditions(self, a: int, agent: int, limit: int) -> bool:
        """Make step ``a``'s numeric start conditions true, then its fact
        conditions again."""
        con, c = self.con, self.con.c
        vs = self.values.copy()
        con._set_duration(a, vs)
        for k in range(int(c.ncond_n[a, 0])):
            idx, coef, const = c.ncond_idx[a, 0, k], c.ncond_coef[a, 0, k], c.ncond_const[a, 0, k]
            op = int(c.ncond_op[a, 0, k])
            if (idx >= len(self.values) - 1).any():
                continue     # reads ?duration: the step's own, not a state's
            if not self.make_numeric(("n", a, k), idx, coef, float(const), op, agent, limit):
                return False
        return self._achieve_missing(a, agent, limit)

    def numeric_goals(self, limit: int) -> None:
        """Make the goal's numeric conditions true where the construction
        can (houses built until there are two)."""
        c = self.con.c
        if self.con.producers is None:
            return
        self.produce = True
        for k in range(int(c.goal_nn[0])):
            self.calls = 0
            self.make_numeric(("g", k), c.goal_nidx[0, k], c.goal_ncoef[0, k],
                              float(c.goal_nconst[0, k]), int(c.goal_nop[0, k]), -1, limit)
        self.produce = False

    def falsify(self, f: int, agent: int, limit: int) -> bool:
        """Make fact ``f`` false by one of the steps that delete it (the
        cheapest to reach, as :meth:`choose` estimates it, of any agent;
        ``agent`` does the steps its conditions need); False, with
        everything as it was, if none could."""
        if not self.state[f]:
            return True
        self.calls += 1
        key = -1 - f     # the stack holds facts to make true as f, false as -1 - f
        if (key in self.stack or len(self.steps) >= limit or len(self.stack) > 50
                or self.calls > self.budget):
            return False
        self.stack.add(key)
        try:
            tried: set[int] = set()
            for _choice in range(2):
                # any agent's: the step that frees a thing is seldom the
                # consumer's (the truck unloads what the plane will load)
                a = self.choose(f, -1, False, tried, cand=self.con.deleters(f))
                if a < 0:
                    return False
                saved = self.save()
                if self._do(a, -1, agent, limit) and not self.state[f]:
                    return True
                self.restore(saved)
                tried.add(a)
            return False
        finally:
            self.stack.discard(key)

    def _achieve_missing(self, a: int, agent: int, limit: int) -> bool:
        """Make step ``a``'s false positive conditions true, the costliest
        (by h_add) first, by ``agent`` where it can."""
        con = self.con
        missing = con.pre_list[a][~self.state[con.pre_list[a]]]
        if self.changed and len(missing):
            self.refresh()
        for p in missing[np.argsort(-self.h[missing], kind="stable")].tolist():
            if not self.achieve(p, agent, False, limit):
                return False
        return True

    def _allow(self, a: int, agent: int, limit: int) -> bool:
        """Make the facts step ``a`` forbids false, then its positive
        conditions true again."""
        con = self.con
        forbidden = con.neg_list[a]
        for n in forbidden[self.state[forbidden]].tolist():
            if not self.falsify(n, agent, limit):
                return False
        return self._achieve_missing(a, agent, limit)

    def _derive(self, f: int, agent: int, limit: int) -> bool:
        """Make derived fact ``f`` true through one of its rules: the one whose
        false body facts are cheapest, its body reached the costliest first."""
        con = self.con
        self.calls += 1
        if f in self.stack or self.calls > self.budget:
            return False
        self.stack.add(f)
        try:
            if self.changed:
                self.refresh()
            rules = sorted(con.rules_of.get(f, []), key=lambda r: float(
                self.h[con.rule_body[r][~self.state[con.rule_body[r]]]].sum()))
            for r in rules[:2]:
                body = con.rule_body[r]
                if not np.isfinite(self.h[body]).all():
                    continue
                saved = self.save()
                for p in body[np.argsort(-self.h[body], kind="stable")].tolist():
                    if not self.achieve(p, agent, False, limit):
                        break
                if self.state[f]:
                    return True
                self.restore(saved)
            return False
        finally:
            self.stack.discard(f)

    def _do(self, a: int, f: int, agent: int, limit: int) -> bool:
        con = self.con
        ag = int(con.agent[a])
        me = ag if ag >= 0 else agent
        for _attempt in range(2):
            pre = con.pre_list[a]
            missing = pre[~self.state[pre]]
            if len(missing) == 0:
                break
            if self.changed:
                self.refresh()
            # the costliest first: cheap facts are reached last, just before use
            for p in missing[np.argsort(-self.h[missing], kind="stable")].tolist():
                if not self.achieve(p, me, False, limit):
                    return False
        if not con.applicable(a, self.state, self.values):
            # the facts it forbids made false first (unload before loading
            # again; a delete may undo one of its conditions: reached again);
            # else the variant that applies here, if it too makes ``f`` true
            # (any, for a step taken for its deletes: f < 0)
            b = -1
            if con.neg_list is not None:
                saved = self.save()
                if self._allow(a, me, limit) and con.applicable(a, self.state, self.values):
                    b = a
                else:
                    self.restore(saved)
            if b < 0 and self.produce and con.producers is not None and con.c.ncond_n[a, 0]:
                saved = self.save()
                if (self._numeric_conditions(a, me, limit)
                        and con.applicable(a, self.state, self.values)):
                    b = a
                else:
                    self.restore(saved)
            if b < 0:
                b = next((b for b in con.siblings.get(a, ())
                          if con.applicable(b, self.state, self.values)
                          and (f < 0 or f in con.adds[b])), -1)
            if b < 0:
                return False
            a = b
        con.apply(a, self.state, self.values)
        self.changed = True
        self.steps.append(a)
        if ag >= 0:
            self.ready[ag] += con.dur[a]
        return True


def best_first(con: Constructor, max_states: int = 5000) -> list[int] | None:
    """A plan that reaches every goal atom, from a greedy best-first search
    over the real states (the construction's sequential simulation), guided
    by the relaxed plan of :meth:`Constructor.h_ff` (derived rules free in
    it), with a second queue of the states its actions reach (preferred
    operators, popped in turn with the first); None if ``max_states``
    states were evaluated without one (a bound on the work that does not
    depend on the machine: about a millisecond a state on IPC 2004's psr
    and promela).

    Why: a goal of derived facts may hold only in a state that no one goal
    atom's achiever chain leads to (every line of a power network fed and
    no breaker affected; every process of a protocol blocked): the
    construction reaches all but one and the search then sits on that
    plateau.  Deterministic (ties: fewer steps, then the first generated)."""
    import heapq

    c = con.c
    goal = con.goal
    pos0 = np.where(c.cond_pos[:, 0, :] >= 0, c.cond_pos[:, 0, :], con.F).astype(np.int64)
    neg0 = np.where(c.cond_neg[:, 0, :] >= 0, c.cond_neg[:, 0, :], con.F).astype(np.int64)
    # conditions on timed facts are the scheduler's, as in _holds
    pos0[con.timed[pos0]] = con.F
    neg0[con.timed[neg0]] = con.F

    state = con.init.copy()
    values = con.init_values.copy()
    con.close(state, values)
    h0, pref0 = con.h_ff(state)
    if not np.isfinite(h0):
        return None
    seen = {state.tobytes() + values.tobytes()}
    # per node: (state, values, parent node, action, preferred actions)
    nodes: list[tuple] = [(state, values, -1, -1, set(pref0))]
    depth = [0]
    queues: list[list] = [[(h0, 0, 0)], [(h0, 0, 0)]]
    turn = 0
    while (queues[0] or queues[1]) and len(nodes) < max_states:
        turn ^= 1
        q = queues[turn] if queues[turn] else queues[turn ^ 1]
        _h, _d, i = heapq.heappop(q)
        if nodes[i][4] is None:        # expanded from the other queue already
            continue
        st, vs, _p, _a, pref = nodes[i]
        if st[goal].all():
            steps = []
            while nodes[i][2] >= 0:
                steps.append(nodes[i][3])
                i = nodes[i][2]
            return steps[::-1]
        nodes[i] = (st, vs, nodes[i][2], nodes[i][3], None)
        ext_t = np.append(st, True)
        ext_f = np.append(st, False)
        cand = np.nonzero(ext_t[pos0].all(axis=1) & ~ext_f[neg0].any(axis=1))[0]
        for a in cand.tolist():
            if not con.applicable(a, st, vs):
                continue
            s2, v2 = st.copy(), vs.copy()
            con.apply(a, s2, v2)
            key = s2.tobytes() + v2.tobytes()
            if key in seen:
                continue
            seen.add(key)
            h2, pref2 = con.h_ff(s2)
            if not np.isfinite(h2):
                continue
            nodes.append((s2, v2, i, a, set(pref2)))
            depth.append(depth[i] + 1)
            entry = (h2, depth[-1], len(nodes) - 1)
            heapq.heappush(queues[0], entry)
            if a in pref:
                heapq.heappush(queues[1], entry)
    return None


def _states_affordable(con: Constructor) -> int:
    """How many states :func:`best_first` may evaluate: each costs about a
    pass over the actions (their conditions, then the relaxed plan), so the
    work is bounded as states x actions (5,000 states up to 400 actions,
    about 0.3 ms each on promela's 446; 234 at 15,000 actions)."""
    return min(5000, 100 + 2_000_000 // max(con.A, 1))


def reaches_goal(con: Constructor, steps: list[int]) -> bool:
    """Whether ``steps`` apply one after the other and end with every goal
    atom true (the construction's simulation)."""
    return missed(con, steps) == 0


def missed(con: Constructor, steps: list[int]) -> int:
    """How many goal atoms are false after ``steps`` (all of them if a
    step does not apply), in the construction's simulation."""
    state, values = con.init.copy(), con.init_values.copy()
    con.close(state, values)
    for a in steps:
        if not con.applicable(a, state, values):
            return len(con.goal)
        con.apply(a, state, values)
    return int((~state[con.goal]).sum())


def constructed(compiled: CompiledTask, enc: Encoding, goal_pos: np.ndarray, n: int, *,
                rng: np.random.Generator, prefixes: list[list[int] | None] | None = None,
                task=None) -> list[np.ndarray]:
    """``n`` constructed chromosomes (active genes only), see the module
    docstring; with ``prefixes`` (warm starts), chromosome ``i`` completes
    ``prefixes[i % len(prefixes)]`` (None: starts from nothing); ``task`` for
    PDDL 2.2 (timed literals, derived rules)."""
    if n <= 0:
        return []
    con = Constructor(compiled, enc, goal_pos, task)
    plans = []
    for i in range(n):
        prefix = prefixes[i % len(prefixes)] if prefixes else None
        plans.append(con.plan(rng, prefix=prefix))
        if i == 0 and missed(con, plans[0]) > (0 if task is not None else LOST * len(con.goal)):
            # the construction missed a goal atom of a PDDL 2.2 task (derived
            # goals, time windows; it does so for every row of such a task:
            # its misses come from the task, not the noise), or more than
            # the share of a plain task's that the search is left to
            # complete (:data:`LOST`: a goal that holds only in one joint
            # configuration, such as every process of a protocol blocked);
            # a best-first search over the states takes its place, and the
            # other rows start from its plan where they would start from
            # nothing (they would miss too)
            found = best_first(con, max_states=_states_affordable(con))
            if found is not None:
                plans[0] = found
                prefixes = [q if q is not None else found for q in prefixes or [None]]
    return [con.chromosome(p) for p in plans]
