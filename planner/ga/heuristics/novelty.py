"""Best-first width search over the constructor's simulated states.

Lipovetzky & Geffner's BFWS(f5) (AAAI 2017): a greedy best-first search
whose first key is a state's *novelty* and whose second is the goal atoms
left (#g).  The novelty of a state is 1 if it holds a fact that no state
generated before it with the same (#g, #r) held, 2 if it holds such a pair
of facts, else 3; #r counts the facts of a relaxed plan that the path to
the state has made true, the relaxed plan computed at the root and again
at each state that reaches a goal atom more than its parent (its own
relaxed plan then counts for its descendants).  Successors are evaluated
when generated (an eager search), their novelty only; the relaxed plan is
computed once per goal atom gained, so a state costs a fraction of the lazy
search's (:class:`planner.ga.heuristics.best_first.LazySearch`, a relaxed
plan per state).  Complete over the compressed states: novelty 3 states are
kept, last.

Why: where the relaxed plan misleads (storage: every crate dropped on the
depot's entry cell from outside, so the estimate rewards closing the depot;
crates placed so that a free cell is walled in), the heuristic searches sit
on a plateau of states of equal estimate and never leave it; the novelty
prefers the states that do something new within each (#g, #r) class (the
hoist inside the depot with a crate, a cell filled that none was before)
and walks out (storage 2011 1 and 2: no plan in 50,000 states of the lazy
search; here 40,917 and 13,703 states, 2.7 and 1.0 s of CPU;
docs/tuning.md#the-first-plans-search).
"""

from __future__ import annotations

import heapq
from typing import TYPE_CHECKING, Callable

import numpy as np

from planner.ga.heuristics.state_space import path, start, visit

if TYPE_CHECKING:
    from planner.ga.heuristics.construct import Constructor

#: the pair tables (bool[F, F], one per (#g, #r) class) take at most this
#: many bytes in all; a class that would pass it tells novelty 1 only
#: (novelty 2 counts as 3 there)
PAIR_BYTES = 64 << 20


class NoveltySearch:
    """BFWS(f5) of the module docstring; resumable as
    :class:`~planner.ga.heuristics.best_first.LazySearch` (:meth:`run`
    generates up to a number of states and goes on when called again;
    ``done`` once the space is exhausted)."""

    def __init__(self, con: Constructor, goal: np.ndarray | None = None) -> None:
        state, values = start(self, con, goal)
        self.F = con.F
        # (#g, #r) -> facts seen, pairs seen (None: past PAIR_BYTES)
        self.seen: dict[tuple[int, int], tuple[np.ndarray, np.ndarray | None]] = {}
        self.pair_bytes = 0
        # nodes: (state, values, parent, action, goal atoms left, facts of
        # the relaxed plan reached on the path, that relaxed plan's facts)
        self.nodes: list[tuple] = []
        self.closed: set[bytes] = set()
        self.open: list[tuple[int, int, int]] = []
        self.evaluated = 0
        self.done = False
        relaxed = self._relaxed(state)
        if relaxed is None:
            self.done = True
        else:
            self._add(state, values, -1, -1, int((~state[self.goal]).sum()),
                      np.zeros(self.F, dtype=bool), relaxed)

    def _relaxed(self, state: np.ndarray) -> np.ndarray | None:
        """bool[F]: the facts the relaxed plan from ``state`` adds (the
        searches' unit-cost estimate, its dead-end tests included); None if
        there is none (a dead end)."""
        con = self.con
        h, acts = self.h.h_ff(state, self.goal)
        if not np.isfinite(h):
            return None
        out = np.zeros(con.F + 1, dtype=bool)
        ptr, fact = con.add_ptr, con.add_fact
        for a in set(acts):
            out[fact[ptr[a]:ptr[a + 1]]] = True
        return out[:con.F]

    def _novelty(self, state: np.ndarray, cls: tuple[int, int]) -> int:
        """1, 2 or 3 (module docstring); records ``state``'s facts and
        pairs as seen in ``cls``."""
        got = self.seen.get(cls)
        if got is None:
            F = self.F
            pairs = None
            if self.pair_bytes + F * F <= PAIR_BYTES:
                pairs = np.zeros((F, F), dtype=bool)
                self.pair_bytes += F * F
            got = self.seen[cls] = (np.zeros(F, dtype=bool), pairs)
        facts, pairs = got
        idx = np.nonzero(state)[0]
        w = 1 if not facts[idx].all() else 3
        facts[idx] = True
        if pairs is not None:
            block = np.ix_(idx, idx)
            if w == 3 and not pairs[block].all():
                w = 2
            pairs[block] = True
        return w

    def _add(self, state: np.ndarray, values: np.ndarray, parent: int, action: int,
             left: int, reached: np.ndarray, relaxed: np.ndarray) -> None:
        """A generated state (``left``: its goal atoms still false) into the
        open list, by (novelty, #g), first come first within those."""
        i = len(self.nodes)
        self.nodes.append((state, values, parent, action, left, reached, relaxed))
        w = self._novelty(state, (left, int(reached.sum())))
        heapq.heappush(self.open, (w, left, i))

    def run(self, max_states: int, stop: Callable[[], bool] | None = None,
            accept: Callable[[list[int]], bool] | None = None) -> list[int] | None:
        """The steps of a plan once a state where every goal atom holds is
        expanded (and ``accept`` takes its steps; a refused one is searched
        past), None when ``max_states`` more states were generated (the
        last expansion's successors all entered), ``stop()`` said so (polled
        at each expansion) or the space is exhausted (``done``)."""
        con, goal = self.con, self.goal
        limit = self.evaluated + max_states
        while self.evaluated < limit:
            if not self.open:
                self.done = True
                return None
            if stop is not None and stop():
                return None
            _w, left, i = heapq.heappop(self.open)
            st, vs, _parent, _a, _left, reached, relaxed = self.nodes[i]
            if left == 0:
                steps = path(self.nodes, i)
                if accept is None or accept(steps):
                    return steps
                continue
            for b in self.succ(st, vs).tolist():
                got = visit(con, self.closed, st, vs, b)
                if got is None:
                    continue
                s2, v2 = got
                self.evaluated += 1
                left2 = int((~s2[goal]).sum())
                if left2 < left:
                    # a goal atom gained: the relaxed plan from here counts on
                    r2 = self._relaxed(s2)
                    if r2 is None:
                        continue
                    self._add(s2, v2, i, b, left2, np.zeros(self.F, dtype=bool), r2)
                else:
                    self._add(s2, v2, i, b, left2, reached | (s2 & relaxed), relaxed)
        return None
