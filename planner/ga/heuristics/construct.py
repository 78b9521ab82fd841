"""Constructed chromosomes for part of the initial population.

A random start needs many generations before its repairs chain the achievers
of every goal atom together (see docs/tuning.md#the-constructors-costs).  A
constructed chromosome starts with such a chain: for each goal atom in a
random order that respects the goal atoms' reasonable orders (the goal
agenda: a crate's lower goal before the upper, :mod:`planner.ga.sim.orders`),
the agent that would finish it first (its plan's duration so
far + the h_add estimate of the achiever from the current state) gets the
achiever, whose start facts are reached first by recursion, the costliest
first (cheap facts such as a pointing direction are the ones a later step
clobbers, so they are reached last, just before the step that needs them;
when that order fails, the cheapest first: a place cleared before its
hoist fetches the crate for it), each condition reached kept true while the
next are reached where another achiever can (the hoist that cleared a crate
is not freed by putting the crate back), an achiever that needs a fact at
least as costly as the one it reaches tried last (it goes round in a
circle), and a goal atom left while one reasonably ordered before it is
false, but in the last round (FF's goal agenda).
That is means-ends analysis guided by the delete relaxation, simulated on
the real state as the fitness kernel simulates it (deletes, negative and
numeric conditions, numeric effects), linearised into the encoding's agent
and task genes; a goal atom the construction cannot reach is left to the
search.

A durative task's steps are placed in the kernel's snap walk
(:mod:`planner.ga.heuristics.walk`): a step applies its start effects at
the earliest time the walk gives it, its over-all condition must hold then
and must survive the ends pending before its own (protected while it
runs), and its end is pending, happening when a later step needs it or
clashes with it, when its time comes, or after the last step, in time
order.  A step that the walk would fault on is not placed.  The reasoning
about a condition sees what holds now (the running actions' start effects
among it) and what a pending end adds (it will hold once the walk lets it
happen): a fuse is mended while the match lit before it burns.  An
over-all condition that holds now but that a pending end deletes while the
step would run is reached again by another achiever (a kiln fired again
for the next bake); an agent's plan duration so far, which picks the agent
that would finish a goal first, stays its steps' summed durations.  An
instantaneous task, and a PDDL 2.2 durative one (timed literals and derived
facts, which the walk's reference does not model), keep the step
simulated start-to-end.  A goal atom's achiever must leave every goal atom made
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
by the task's size) supplies the first row instead; for a durative task it
first completes the construction's steps with a search over the compressed
states for the goal atoms they miss (kept if the snap walk then reaches the
goal), else it searches the snap walk's states.  Where the search finds
none either, its searches are kept for the first plan's search beside the
GA to go on from (:meth:`planner.ga.search.init.FirstPlan.adopt`).
"""

from __future__ import annotations

import copy
from typing import Callable

import numpy as np

from planner.ga.encoding import Encoding
from planner.ga.heuristics.achieve import Run
from planner.ga.heuristics.best_first import best_first, missed, reaches_goal, states_affordable
from planner.ga.heuristics.relaxation import _h_add, _relaxed_plan, by_fact, close_derived
from planner.ga.sim.compiled import CompiledTask, actions_by_item
from planner.ga.sim.fitness import initial_durations
from planner.ga.sim.orders import goal_orders
from planner.ga.sim.rules import _cmp, _effect_value, _lin
from planner.grounding.derived import close
from planner.grounding.semantics import State
from planner.grounding.task import GroundTask
from planner.tolerance import VAL_TOLERANCE

__all__ = ["LOST", "Constructor", "best_first", "constructed", "missed", "reaches_goal"]

INF = np.inf
#: the share of the goal atoms a constructed row of a plain task may miss and
#: still be kept (:func:`planner.ga.search.init._first_population`): the search
#: completes it; a row that misses more was lost, and the best-first search
#: starts the population instead
LOST = 0.05


def _row_sets(rows: np.ndarray) -> list[np.ndarray]:
    """Each row's non-negative values, sorted, without repeats: the
    ``np.unique`` of each row, in one sort (a ``np.unique`` per row is slow
    on large tasks: docs/tuning.md#the-constructors-costs)."""
    if rows.shape[0] == 0:
        return []
    big = np.iinfo(np.int64).max
    srt = np.sort(np.where(rows >= 0, rows, big).astype(np.int64), axis=1)
    keep = srt != big
    keep[:, 1:] &= srt[:, 1:] != srt[:, :-1]
    return np.split(srt[keep], np.cumsum(keep.sum(axis=1))[:-1])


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


class RelaxedPlan:
    """FF's relaxed plan extraction from h_add's action (and rule) costs
    ``ha``: each false fact's cheapest achiever, its preconditions in turn
    (a derived rule costs nothing and is not listed).  Resumable: a later
    :meth:`run` reaches more facts and keeps those reached before, so the
    numeric relaxation adds the movers' conditions to the same plan."""

    def __init__(self, con: "Constructor", state: np.ndarray, ha: np.ndarray) -> None:
        self.con, self.ha = con, ha
        self.done = np.zeros(con.F + 1, dtype=bool)
        self.done[:con.F] = state | con.free
        self.done[con.F] = True
        self.acts: list[int] = []

    def run(self, facts: list[int]) -> list[int] | None:
        """The plan's actions so far (the same list, grown), None if a fact
        has no achiever of finite cost.  Without derived rules, compiled
        (:func:`~planner.ga.heuristics.relaxation._relaxed_plan`: the same
        actions in the same order; it was about half of a search state's
        cost in Python)."""
        con = self.con
        if con.rules is not None:
            return self.run_stepwise(facts)
        todo = np.asarray(facts, dtype=np.int64)
        stack = np.empty(len(todo) + (con.F + 1) * con.pre_width, dtype=np.int64)
        stack[:len(todo)] = todo
        out = np.empty(con.F + 1, dtype=np.int64)
        m = _relaxed_plan(con.ach_ptr, con.ach_act, self.ha, con.pre_list_ptr,
                          con.pre_list_fact, self.done, stack, len(todo), out)
        if m < 0:
            return None
        self.acts += out[:m].tolist()
        return self.acts

    def run_stepwise(self, facts: list[int]) -> list[int] | None:
        """:meth:`run` in Python, a fact at a time: with derived rules (a
        rule is an achiever that costs nothing and is not listed), and the
        compiled extraction's reference in the tests."""
        con, ha, done = self.con, self.ha, self.done
        A = con.A
        todo = [f for f in facts if not done[f]]
        while todo:
            f = todo.pop()
            if done[f]:
                continue
            done[f] = True
            cand = con.adders(f)
            best, bc = -1, INF
            if len(cand):
                k = int(np.argmin(ha[cand]))
                best, bc = int(cand[k]), float(ha[cand[k]])
            if con.rules is not None:
                for r in con.rules_of.get(f, ()):
                    if ha[A + r] < bc or (ha[A + r] == bc and best < A):
                        best, bc = A + r, float(ha[A + r])
            if best < 0 or not np.isfinite(bc):
                return None
            if best < A:
                self.acts.append(best)
                body = con.pre_list[best]
            else:
                body = con.rule_body[best - A]
            todo.extend(int(p) for p in body if not done[p])
        return self.acts


class Constructor:
    """The grounded task's arrays in the form the construction reads, built
    once per population."""

    def __init__(self, compiled: CompiledTask, enc: Encoding, goal_pos: np.ndarray,
                 task=None, snap: GroundTask | None = None, eps: float = VAL_TOLERANCE) -> None:
        c = compiled
        #: relaxed passes over the actions so far (h_add, h_ff): the
        #: construction's work, in the best-first search's unit
        self.passes = 0
        # the grounded task whose durative steps are placed in the kernel's
        # snap walk (heuristics/walk.py); None: each step start-to-end (an
        # instantaneous task, or a PDDL 2.2 one, whose timed literals and
        # derived facts the walk's reference does not model)
        self.snap = snap if c.durative and task is None else None
        self.eps = eps
        self.parts: dict = {}    # the snap walks' cache of event items, shared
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
        # (all rows at once, as an np.isin per action is slow on large tasks:
        # docs/tuning.md#the-constructors-costs; a padding -1 matching a
        # padding -1 changes nothing)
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
        # the same as one CSR, for the compiled relaxed plan
        sizes = np.array([len(x) for x in self.pre_list], dtype=np.int64)
        self.pre_width = int(sizes.max(initial=0))
        self.pre_list_ptr = np.concatenate([[0], np.cumsum(sizes)]).astype(np.int64)
        self.pre_list_fact = (np.concatenate(self.pre_list) if self.pre_list
                              else np.zeros(0)).astype(np.int64)
        # the Dijkstra's tables: fact -> actions it is a precondition of, and
        # action -> facts it adds (each without repeats)
        self.pre_act, self.pre_ptr, self.n_pre = by_fact(self.pre_list, F)
        by_act = np.lexsort((self.ach_fact, self.ach_act))
        self.add_fact = self.ach_fact[by_act].astype(np.int64)
        self.add_ptr = np.searchsorted(self.ach_act[by_act], np.arange(A + 1)).astype(np.int64)
        self.siblings = _siblings(enc)
        # the first plan's searches' dead-end tests (heuristics/dead_ends.py),
        # set on their unit-cost copy only: the construction does without
        self.dead = None
        #: the fallback's searches to go on from where it failed (best_first)
        self.searched = None
        self._pddl22(task)
        self._negative_conditions()
        self._producers()
        self._net_deletes()

    def _net_deletes(self) -> None:
        """Each action's deletes that it does not add again (in the
        compressed start-then-end semantics), int64[A, k] padded with -1:
        what :meth:`Run.choose` reads to keep a step's conditions reached
        so far (a hoist freed by putting its crate back on the one it was
        taken from undoes the clearing it was lifted for)."""
        c = self.c
        if self.durative:
            add1 = c.add[:, 1, :].astype(np.int64)
            del0 = c.delete[:, 0, :].astype(np.int64)
            del0 = np.where((del0[:, :, None] == add1[:, None, :]).any(axis=2), -1, del0)
            dele = np.concatenate([c.delete[:, 1, :].astype(np.int64), del0], axis=1)
        else:
            add1 = c.add[:, 0, :].astype(np.int64)
            dele = c.delete[:, 0, :].astype(np.int64)
        dele = np.where((dele[:, :, None] == add1[:, None, :]).any(axis=2), -1, dele)
        self.net_del = np.ascontiguousarray(dele) if dele.shape[1] else np.full((self.A, 1), -1)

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
        self.pre_act, self.pre_ptr, self.n_pre = by_fact(self.pre_list + bodies, F)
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
        agent does better than producing (docs/tuning.md#the-constructors-costs),
        and where a step could refill them (unload a truck, recharge),
        producing as a fallback made the construction slower and worse
        (docs/design.md, "Numbers"): the repetition operator inserts the
        refill there.
        None otherwise, or when no action has a numeric effect.  ``movers``:
        every fluent's, for the numeric estimates."""
        c = self.c
        self.producers = None
        # every numeric fluent's movers, for the numeric estimates
        # (heuristics/numeric.py) wherever numbers change
        self.movers: dict[int, np.ndarray] = {}
        if not np.asarray(c.neff_n).any():
            return
        fluent, act, ptr = _acting_on(np.asarray(c.neff_fluent), c.num_fluents)
        self.movers = {j: act[ptr[j]:ptr[j + 1]] for j in np.unique(fluent).tolist()}
        if int(c.goal_nn[0]) > 0:
            self.producers = self.movers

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
        numeric conditions: :func:`~planner.ga.heuristics.relaxation.close_derived`; else
        :func:`planner.grounding.derived.close`, the reference)."""
        if self.rules is None:
            return
        dr = self.rules
        if self.close_args is None:
            state[:] = close(dr, State(state, values[:-1])).facts
            return
        close_derived(state, *self.close_args)

    # ------------------------------------------------------------ relaxation
    def h_add(self, state: np.ndarray) -> tuple[np.ndarray, np.ndarray]:
        """(fact cost float[F + 1], action cost float[A]) of the additive
        heuristic from ``state``: 0 for true facts, else the cheapest
        achiever's cost, an action costing its own plus its preconditions'."""
        h, ha = self._h_add_all(state)
        return h, ha[:self.A]

    def h_ff(self, state: np.ndarray,
             goal: np.ndarray | None = None) -> tuple[float, list[int]]:
        """(cost, actions) of a relaxed plan from ``state`` to the goal atoms
        (``goal``: these instead of the task's):
        each false fact's cheapest achiever under h_add (an action or a
        derived rule, which costs nothing), their preconditions in turn.
        The actions are the plan's (a rule is not listed); inf if a goal atom
        is unreachable even so, or (with ``dead``, the searches' copy) if
        the state is a dead end the relaxation misses
        (:mod:`planner.ga.heuristics.dead_ends`)."""
        goal = self.goal if goal is None else goal
        dead = self.dead
        h, ha = self._h_add_all(state, banned=None if dead is None else dead.banned(state))
        if not np.isfinite(h[goal]).all():
            return INF, []
        if (dead is not None and (goal is dead.goal or np.array_equal(goal, dead.goal))
                and dead.cyclic(state, ha[:self.A])):
            return INF, []
        acts = RelaxedPlan(self, state, ha).run([int(g) for g in goal])
        if acts is None:
            return INF, []
        total = 0.0
        for a in acts:
            total += float(self.cost[a])
        return total, acts

    def relaxed_plan(self, state: np.ndarray, ha: np.ndarray) -> RelaxedPlan:
        """A :class:`RelaxedPlan` from ``state`` under the action costs ``ha``."""
        return RelaxedPlan(self, state, ha)

    def _h_add_all(self, state: np.ndarray, cost: np.ndarray | None = None,
                   banned: np.ndarray | None = None) -> tuple[np.ndarray, np.ndarray]:
        """h_add's fact and action (and rule) costs from ``state``; ``cost``:
        the actions' costs instead of :attr:`cost` (inf leaves one out);
        ``banned`` bool[F]: facts left out (never reached, no action needing
        one applies)."""
        if cost is None:
            cost = self.cost if self.rules is None else self.h_cost
        elif self.rules is not None:
            cost = np.concatenate([cost, np.zeros(len(self.rule_body))])
        self.passes += 1
        h = np.full(self.F + 1, INF)
        h[:self.F][state] = 0.0
        h[:self.F][self.free] = 0.0
        h[self.F] = 0.0
        n = self.A if self.rules is None else self.A + len(self.rule_body)
        ha = np.empty(n)
        # a banned fact counts as expanded already: its consumers never fire
        done = np.zeros(self.F + 1, dtype=np.bool_)
        if banned is not None:
            done[:self.F] = banned
        m = self.F + len(self.add_fact) + 1
        _h_add(self.pre_ptr, self.pre_act, self.add_ptr, self.add_fact,
               cost, h, ha, self.n_pre.copy(),
               np.zeros(n), done, np.empty(m), np.empty(m, dtype=np.int64))
        if banned is not None:
            h[:self.F][banned] = INF
        return h, ha

    def adders(self, f: int) -> np.ndarray:
        return self.ach_act[self.ach_ptr[f]:self.ach_ptr[f + 1]]

    # ------------------------------------------------------------- execution
    # The compressed sequential step: the duration from the values at the
    # start, the start condition, the start effects, the over-all and end
    # conditions, the end effects.  The fitness kernel's step for an
    # instantaneous task; a durative one (``self.snap``) is placed in the snap
    # walk instead (Run.applies, heuristics/walk.py), except with PDDL 2.2.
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
        run = Run(self, rng, noise)
        limit = max_steps if max_steps is not None else 20 * len(self.goal) + 200
        for a in prefix or ():
            if run.applies(a):
                run.take(a)
                run.steps.append(a)
                if self.agent[a] >= 0:
                    run.busy(int(self.agent[a]), a)
        goals = [int(g) for g in self.goal]
        before = self.goal_orders()
        rank = {g: i for i, g in enumerate(goals)}
        for _round in range(3):
            todo = self._agenda(rng.permutation(len(goals)), run.state)
            if not todo:
                break
            for g in todo:
                if run.state[g] or len(run.steps) >= limit:
                    continue
                # FF's goal agenda, strictly in the first rounds: a goal
                # atom waits while one ordered before it is false (a crate
                # put on its goal crate before that one is in place must be
                # taken off again); the last round tries what is left anyway
                if _round < 2 and any(before[k, rank[g]] and not run.state[goals[k]]
                                      for k in range(len(goals))):
                    continue
                run.refresh()
                if np.isfinite(run.h[g]):
                    run.achieve_protected(g, goals, limit)
        run.numeric_goals(limit)
        return run.steps

    def _agenda(self, order: np.ndarray, state: np.ndarray) -> list[int]:
        """The goal atoms not yet true, in the random ``order`` but each
        after the false ones reasonably ordered before it (the goal agenda:
        a crate's lower goals before the upper, :mod:`planner.ga.sim.orders`)."""
        goal = self.goal
        todo = [int(i) for i in order if not state[goal[i]]]
        before = self.goal_orders()
        if not before.any():
            return [int(goal[i]) for i in todo]
        out: list[int] = []
        left = todo
        while left:
            open_ = set(left)
            # the first in the random order with no open predecessor; on a
            # cycle (orders found per pair) the first of all
            pick = next((i for i in left if not any(before[k, i] for k in open_)), left[0])
            out.append(int(goal[pick]))
            left = [i for i in left if i != pick]
        return out

    def goal_orders(self) -> np.ndarray:
        """bool[G, G]: the reasonable orders of the goal atoms
        (:func:`planner.ga.sim.orders.goal_orders`, computed once per task)."""
        return goal_orders(self.c, self.goal)

    def chromosome(self, steps: list[int]) -> np.ndarray:
        """The genes of a sequence of grounded actions (:meth:`Encoding.chromosome`)."""
        return self.enc.chromosome(steps)


#: constructions tried again, for a plain durative task, before the
#: best-first search replaces a first construction that missed
RETRIES = 8


def _retry(con: "Constructor", rng: np.random.Generator,
           prefix: list[int] | None) -> list[int] | None:
    """A construction within :data:`LOST`'s share of missed goal atoms, of
    up to :data:`RETRIES` more, or None.  Called after the first
    construction (``con.passes`` is its cost): the retries stop before they
    would spend more relaxed passes than the best-first search after them
    may (its states, :func:`states_affordable`), one retry costing about as
    much as the first.  The case study's cost some 50 passes of 5,000; IPC
    2014 driver-log 2's 1,700 of 391 (8 retries were 36 s before the
    search's plan)."""
    each, budget, start = max(con.passes, 1), states_affordable(con), con.passes
    for _ in range(RETRIES):
        if con.passes - start + each > budget:
            break
        steps = con.plan(rng, prefix=prefix)
        if missed(con, steps) <= LOST * len(con.goal):
            return steps
    return None


def _durations_ignored(con: Constructor) -> Constructor:
    """``con`` with every step costing the same (its durations still
    schedule the steps): the rows after a durative task's fruitless fallback.

    Why: the durations' costs pick the short steps, and on the crates and
    pallets they lead the construction into orders it cannot finish
    (depots-like time 9 of set 1: 12 of 12 rows missed 1-8 goal atoms; at
    unit costs 6 reached every one; driver-log 2014 2: 0 and 6 of 12); the
    searches ignore costs the same way (:func:`.state_space.unit_costs`).
    Only after the fallback failed: elsewhere the durations' costs give the
    shorter schedules."""
    u = copy.copy(con)
    u.cost = np.ones(con.A)
    if con.rules is not None:
        u.h_cost = np.concatenate([u.cost, np.zeros(len(con.rule_body))])
    return u


def constructed(compiled: CompiledTask, enc: Encoding, goal_pos: np.ndarray, n: int, *,
                rng: np.random.Generator, prefixes: list[list[int] | None] | None = None,
                task=None, snap: GroundTask | None = None,
                eps: float = VAL_TOLERANCE, fallback: bool = True,
                keep: Callable[["Constructor"], None] | None = None,
                stop: Callable[[], bool] | None = None) -> list[np.ndarray]:
    """``n`` constructed chromosomes (active genes only), see the module
    docstring; with ``prefixes`` (warm starts), chromosome ``i`` completes
    ``prefixes[i % len(prefixes)]`` (None: starts from nothing); ``task`` for
    PDDL 2.2 (timed literals, derived rules); ``snap``: the grounded task, so
    that a durative task's steps are placed in the kernel's snap walk
    (separation ``eps``, the fitness model's), as the kernel will walk them
    (without it, or with ``task``, each durative step runs start-to-end).
    ``fallback``: a first row that misses too much is searched again best
    first (off for goal sets that may exclude themselves: PDDL 3 preferences);
    ``keep`` receives the constructor where that search found no plan, its
    searches kept on it (:attr:`Constructor.searched`) to go on from;
    ``stop``, polled before each row after such a search, ends the rows
    there (fewer than ``n``: a time limit's share)."""
    if n <= 0:
        return []
    con = Constructor(compiled, enc, goal_pos, task, snap, eps)
    plans = []
    fruitless = False
    builder = con           # the other rows' constructor (see below)
    for i in range(n):
        if fruitless and stop is not None and stop():
            break
        prefix = prefixes[i % len(prefixes)] if prefixes else None
        plans.append(builder.plan(rng, prefix=prefix))
        if fallback and i == 0 and \
                missed(con, plans[0]) > (0 if task is not None else LOST * len(con.goal)):
            # the construction missed a goal atom of a PDDL 2.2 task (derived
            # goals, time windows; it does so for every row of such a task:
            # its misses come from the task, not the noise), or more than
            # the share of a plain task's that the search is left to
            # complete (:data:`LOST`: a goal that holds only in one joint
            # configuration, such as every process of a protocol blocked);
            # a best-first search over the states takes its place, and the
            # other rows start from its plan where they would start from
            # nothing (they would miss too).  A plain durative task's misses
            # often come from the noise (a relay sent where its partner is
            # not yet, a vehicle's battery spent on another task first), and
            # its search walks the snap states, a few ms each (9 s of CPU on
            # a third of the case study's seeds): a few more constructions,
            # each a small part of that search's cost, come first
            again = _retry(con, rng, prefix) if snap is not None and task is None else None
            if again is not None:
                plans[0] = again
                continue
            found = best_first(con, max_states=states_affordable(con), prefix=plans[0])
            if found is not None:
                plans[0] = found
                prefixes = [q if q is not None else found for q in prefixes or [None]]
            else:
                fruitless = True
                if con.durative:
                    builder = _durations_ignored(con)
                if keep is not None:
                    keep(con)
    return [con.chromosome(p) for p in plans]
