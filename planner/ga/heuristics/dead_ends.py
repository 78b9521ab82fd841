"""Dead ends that the delete relaxation misses, from h^2 mutexes.

The first plan's searches (:mod:`planner.ga.heuristics.best_first`) drop a
state whose relaxed plan does not exist.  The relaxation keeps every fact
it reaches, so a robot that has been on two tiles stands on both, and a
floor-tile robot between two unpainted tiles of a column, each of which can
only be painted from the other, is not seen as lost: painting either one
makes the other's only painting position unreachable.  Two tests on the
mutexes of :func:`planner.ga.sim.orders.mutexes` (pairs of facts no
reachable state holds together, Haslum & Geffner's h^2 without costs)
catch what the relaxation misses:

1. **Facts that stay true.**  A fact no action deletes (a painted tile),
   once true, stays true; every fact mutex with it is then false for good
   (anyone standing on the tile).  The relaxation from such a state leaves
   those facts out (:meth:`DeadEnds.banned`).
2. **Cyclic goal orders.**  Goal atom ``B`` is ordered before ``A`` in a
   state when every action that can still add ``B`` (its relaxed cost
   finite, not needing ``B``) deletes ``A`` or needs a fact mutex with
   ``A``, and does not add ``A``: the last step that makes ``B`` true
   leaves ``A`` false, so ``A`` is made true for the last time after ``B``
   is.  Koehler & Hoffmann's reasonable orders (their goal agenda,
   :mod:`planner.ga.sim.orders`) tested on the achievers alive in the
   state: a cycle among the goal atoms still false is a dead end, since
   every one of them would have to be reached last after another
   (:meth:`DeadEnds.cyclic`).

Both are sound for the compressed (start-then-end) states the searches
walk: they drop only states from which no plan exists there.  The mutexes
are computed once per task (bounded: :data:`planner.ga.sim.orders.MAX_CELLS`);
a task too large, or with timed literals or derived rules (whose facts
change outside the actions), gets no tests.
"""

from __future__ import annotations

import numpy as np

from planner.ga.sim.orders import _relaxed, mutexes


class DeadEnds:
    """The two tests of the module docstring for one task and goal.

    ``perm`` int64[P]: the facts no action deletes that are mutex with some
    fact, ``perm_mutex`` bool[P, F]: those facts; ``ach`` int64[K]: the
    actions that add a goal atom without needing it, ``adds_goal`` bool[G, K]
    which, ``after`` bool[K, G]: whether action ``k`` leaves goal atom ``j``
    false (deletes it or needs a fact mutex with it, and does not add it)."""

    def __init__(self, c, goal: np.ndarray, mutex: np.ndarray) -> None:
        F = c.num_facts
        pre, add, dele = _relaxed(c)
        deleted = np.zeros(F + 1, dtype=bool)
        deleted[dele.ravel()] = True
        m = mutex[:F, :F]
        perm = np.nonzero(~deleted[:F] & m.any(axis=1))[0]
        self.perm = perm.astype(np.int64)
        self.perm_mutex = np.ascontiguousarray(m[perm])
        self.goal = np.asarray(goal, dtype=np.int64)
        G = len(self.goal)
        adds = np.zeros((G, len(pre)), dtype=bool)
        for j, g in enumerate(self.goal.tolist()):
            adds[j] = (add == g).any(axis=1) & ~(pre == g).any(axis=1)
        self.ach = np.nonzero(adds.any(axis=0))[0].astype(np.int64)
        self.adds_goal = adds[:, self.ach]
        k_pre, k_add, k_del = pre[self.ach], add[self.ach], dele[self.ach]
        gm = mutex[self.goal]                                   # bool[G, F + 1]
        needs = gm[:, k_pre].any(axis=2).T                      # bool[K, G]
        deletes = (k_del[:, :, None] == self.goal[None, None, :]).any(axis=1)
        keeps_out = ~(k_add[:, :, None] == self.goal[None, None, :]).any(axis=1)
        self.after = (needs | deletes) & keeps_out

    def banned(self, state: np.ndarray) -> np.ndarray | None:
        """bool[F]: the facts mutex with a fact of ``state`` that stays
        true (false in every state reachable from it); None if none."""
        held = state[self.perm]
        if not held.any():
            return None
        out = self.perm_mutex[held].any(axis=0)
        return out if out.any() else None

    def cyclic(self, state: np.ndarray, action_cost: np.ndarray) -> bool:
        """Whether the goal atoms false in ``state`` cannot all be reached
        by their orders (test 2 of the module docstring): they form a cycle,
        or one is left without an achiever that can make it true last;
        ``action_cost`` float[A]: the relaxed costs from ``state`` (finite:
        the action can still apply)."""
        open_ = ~state[self.goal]
        if open_.sum() < 2:
            return False
        alive = np.isfinite(action_cost[self.ach])
        after = self.after[alive]
        leaves = after.astype(np.float32)
        keeps = (~after).astype(np.float32)
        # bool[G, K]: B's possible last achievers
        last = self.adds_goal[:, alive] & open_[:, None]
        while True:
            # B before A: every possible last achiever of B leaves A false
            order = ~((last.astype(np.float32) @ keeps) > 0) & open_[:, None] & open_[None, :]
            np.fill_diagonal(order, False)
            if not order.any():
                return False
            # with A before B, A holds when B is made true for the last time:
            # an achiever of B that leaves A false cannot be that step
            spoiled = (order.T.astype(np.float32) @ leaves.T) > 0
            if not (last & spoiled).any():
                break
            last &= ~spoiled
            if not last[open_].any(axis=1).all():
                return True
        # a cycle: some goal atoms remain once those without an order into them are removed
        left = open_.copy()
        while True:
            free = left & ~(order & left[:, None]).any(axis=0)
            if not free.any():
                return bool(left.any())
            left &= ~free


def dead_ends(con) -> DeadEnds | None:
    """The tests for ``con``'s task and goal (a Constructor), computed once
    and kept on it; None where they do not apply (see the module
    docstring)."""
    got = getattr(con, "_dead_ends", False)
    if got is not False:
        return got
    out = None
    if con.rules is None and not con.timed.any():
        m = mutexes(con.c)
        if m is not None:
            out = DeadEnds(con.c, con.goal, m)
    con._dead_ends = out
    return out
