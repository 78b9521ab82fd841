"""The compressed state space the first plan's searches walk
(:mod:`planner.ga.heuristics.best_first`, :mod:`planner.ga.heuristics.novelty`):
which steps apply in a state, the unit-cost relaxation that estimates the
steps left, a search's start and the path back from one of its nodes.  A
state is the construction's (:class:`Constructor`): facts and values, a
durative step applied start-then-end."""

from __future__ import annotations

import copy
from typing import TYPE_CHECKING

import numpy as np
from numba import njit

from planner.ga.heuristics.dead_ends import dead_ends
from planner.ga.heuristics.numeric import NumericRelaxation

if TYPE_CHECKING:
    from planner.ga.heuristics.construct import Constructor


class Successors:
    """Which steps apply in a compressed state, all actions at once: the
    start conditions on the state, the over-all and end conditions on the
    state the start effects make (each condition column told once whether a
    start effect adds or deletes it); only steps with numeric conditions, or
    every step of a task with derived rules (the start's effects change
    them), are checked one by one (:meth:`Constructor.applicable`).

    Why: a durative step's check one by one copies the state and applies its
    start effects; most candidates that pass the start conditions fail an
    over-all one (a hoist's lift in a cell it is not next to), and the
    checks took most of the search's time (docs/tuning.md#the-first-plans-search)."""

    def __init__(self, con: Constructor) -> None:
        c, F = con.c, con.F
        self.con = con

        def cols(x: np.ndarray) -> np.ndarray:
            out = np.where(x >= 0, x, F).astype(np.int64)
            out[con.timed[out]] = F         # the scheduler's, as in _holds
            return out

        self.pos0 = cols(c.cond_pos[:, 0, :])
        self.neg0 = cols(c.cond_neg[:, 0, :])
        self.later = con.durative
        if self.later:
            lp = cols(np.concatenate([c.cond_pos[:, 1, :], c.cond_pos[:, 2, :]], axis=1))
            ln = cols(np.concatenate([c.cond_neg[:, 1, :], c.cond_neg[:, 2, :]], axis=1))
            add0, del0 = c.add[:, 0, :], c.delete[:, 0, :]

            def told(x: np.ndarray, eff: np.ndarray) -> np.ndarray:
                return (x[:, :, None] == eff[:, None, :]).any(axis=2) & (x < F)

            self.lp, self.lp_add, self.lp_del = lp, told(lp, add0), told(lp, del0)
            self.ln, self.ln_add, self.ln_del = ln, told(ln, add0), told(ln, del0)
        else:       # no later conditions: empty tables for the compiled check
            self.none = np.zeros((con.A, 0), dtype=np.int64)
            self.no = np.zeros((con.A, 0), dtype=bool)
        numeric = np.asarray(c.ncond_n).reshape(con.A, -1).any(axis=1)
        self.one_by_one = np.ones(con.A, bool) if con.rules is not None else numeric

    def __call__(self, state: np.ndarray, values: np.ndarray) -> np.ndarray:
        """int64: the steps that apply in (``state``, ``values``), ascending."""
        out = np.empty(self.con.A, dtype=np.int64)
        if self.later:
            n = _applicable(state, self.pos0, self.neg0, self.lp, self.lp_add, self.lp_del,
                            self.ln, self.ln_add, self.ln_del, out)
        else:
            n = _applicable(state, self.pos0, self.neg0, self.none, self.no, self.no,
                            self.none, self.no, self.no, out)
        cand = out[:n]
        check = self.one_by_one[cand]
        if not check.any():
            return cand
        con = self.con
        keep = [not k or con.applicable(int(a), state, values) for a, k in zip(cand.tolist(),
                                                                                 check.tolist())]
        return cand[np.asarray(keep, dtype=bool)]


@njit(cache=True, no_cfunc_wrapper=True, nogil=True, _nrt=False)
def _applicable(state, pos0, neg0, lp, lp_add, lp_del, ln, ln_add, ln_del, out):
    """:class:`Successors`' check of every action, in one pass with an
    early exit per action (the array form, a fancy index and a reduction
    over every action's columns per test, was most of a search state's
    cost on a thousand actions): ``out`` receives the actions whose start
    conditions hold on ``state`` and whose later ones hold on the state the
    start effects make (a column F is padding: true for a positive
    condition, false for a negative one); returns how many."""
    F = state.shape[0]
    m = 0
    for a in range(pos0.shape[0]):
        ok = True
        for k in range(pos0.shape[1]):
            x = pos0[a, k]
            if x < F and not state[x]:
                ok = False
                break
        if ok:
            for k in range(neg0.shape[1]):
                x = neg0[a, k]
                if x < F and state[x]:
                    ok = False
                    break
        if ok:
            for k in range(lp.shape[1]):
                x = lp[a, k]
                if not (lp_add[a, k] or ((x >= F or state[x]) and not lp_del[a, k])):
                    ok = False
                    break
        if ok:
            for k in range(ln.shape[1]):
                x = ln[a, k]
                if ln_add[a, k] or (x < F and state[x] and not ln_del[a, k]):
                    ok = False
                    break
        if ok:
            out[m] = a
            m += 1
    return m


def unit_costs(con: Constructor) -> Constructor:
    """``con`` with every action costing 1 in the relaxation (derived rules
    0): the relaxed plan's length estimates the steps left, where the
    durations' costs would rank a long drive above three short lifts that
    are all still to do (LAMA's first search ignores costs the same way)."""
    u = copy.copy(con)
    u.dead = dead_ends(con)
    u.cost = np.ones(con.A)
    if con.rules is not None:
        u.h_cost = np.concatenate([u.cost, np.zeros(len(con.rule_body))])
    return u


def path(nodes: list[tuple], i: int) -> list[int]:
    """The actions from the root to node ``i`` of either search's nodes
    (state, values, parent, action)."""
    steps = []
    while nodes[i][2] >= 0:
        steps.append(nodes[i][3])
        i = nodes[i][2]
    return steps[::-1]


def start(search, con: Constructor, goal: np.ndarray | None) -> tuple[np.ndarray, np.ndarray]:
    """Sets what both searches carry (``con``, the goal atoms, the unit-cost
    estimate, the successors) on ``search``; the initial state and values,
    closed under the derived rules."""
    search.con = con
    search.goal = con.goal if goal is None else np.asarray(goal, dtype=np.int64)
    search.h = unit_costs(con)
    search.numeric = NumericRelaxation(search.h)
    search.succ = Successors(con)
    state = con.init.copy()
    values = con.init_values.copy()
    con.close(state, values)
    return state, values


def visit(con: Constructor, closed: set[bytes], state: np.ndarray, values: np.ndarray,
          action: int) -> tuple[np.ndarray, np.ndarray] | None:
    """The state ``action`` leads to from (``state``, ``values``), a copy
    (``action`` < 0: that state itself, a search's root), recorded in
    ``closed``; None if ``closed`` held it already.  Every search's step
    from a node to a new one."""
    if action >= 0:
        state, values = state.copy(), values.copy()
        con.apply(action, state, values)
    k = state_key(state, values)
    if k in closed:
        return None
    closed.add(k)
    return state, values


def state_key(state: np.ndarray, values: np.ndarray) -> bytes:
    """A state's key in a search's closed set.  The last value is the step's
    duration (:meth:`Constructor.apply` sets it): not part of the state,
    else every state reached by steps of different durations would count as
    new."""
    return state.tobytes() + values[:-1].tobytes()
