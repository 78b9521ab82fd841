"""A greedy best-first search over the constructor's simulated states.

The fallback of :func:`planner.ga.heuristics.construct.constructed` when the
means-ends construction misses goal atoms that hold only in one joint
configuration (see :func:`best_first`), and the checks of a step list in
the construction's simulation (:func:`missed`, :func:`reaches_goal`).
"""

from __future__ import annotations

import heapq
from collections import deque
from typing import TYPE_CHECKING, Callable

import numpy as np

from planner.ga.heuristics import walk as snap
from planner.ga.heuristics.novelty import NoveltySearch
from planner.ga.heuristics.state_space import path, start, state_key, visit

if TYPE_CHECKING:
    from planner.ga.heuristics.construct import Constructor


#: :func:`_completed`'s compressed search gets this share of the states
#: (1 / COMPLETION_SHARE): where it cannot reach the goal (a fuse mended only
#: in a match's light, which the compressed states never hold) it would
#: otherwise spend all of them before the snap search starts (12 s of CPU on
#: IPC 2014's match-cellar 1); where it can, it needs few (airport's taxis)
COMPLETION_SHARE = 10
#: the snap walk's search in the fallback gets this share of the states
#: (1 / SNAP_SHARE): a walk's state costs about ten compressed ones (3 ms
#: against 0.25-0.4), so each of the fallback's searches takes about the
#: same processor time; at the whole count it took 5.4 of the fallback's
#: 7.1 s of CPU on storage 2011 1, where it finds nothing, before the
#: slices beside the GA could start
SNAP_SHARE = 10


def best_first(con: Constructor, max_states: int = 5000,
               prefix: list[int] | None = None) -> list[int] | None:
    """A plan that reaches every goal atom, from a best-first search over
    the real states (the construction's simulation): :class:`LazySearch`,
    guided by the relaxed plan of :meth:`Constructor.h_ff` (unit costs,
    derived rules free in it) and by the goal atoms left, each with a
    second list of the preferred operators; None if ``max_states`` states
    were evaluated without one (a bound on the work that does not depend on
    the machine; its cost a state: docs/tuning.md#the-first-plans-search).

    Why: a goal of derived facts may hold only in a state that no one goal
    atom's achiever chain leads to (every line of a power network fed and
    no breaker affected; every process of a protocol blocked), and goals
    that interact (a crate on a pallet that must be taken off again) make
    the construction miss some: it reaches the others and the search then
    sits on that plateau.  Deterministic (ties: the first generated, the
    preferred first).  A durative task: :func:`_completed` (the
    construction's steps ``prefix`` completed by a search over the
    compressed states), then the whole plan from the compressed search
    placed in the snap walk (:class:`FirstPlanSearch`, half the states: a
    compressed state costs a fraction of a walk's), then the same from FF's
    climb (:class:`HillClimb`, half the states: parc-printer 2011 2's
    sheets, where the lazy search finds none, in 540), then the same from
    the novelty search (:class:`planner.ga.heuristics.novelty.NoveltySearch`,
    :data:`NOVELTY_SHARE` times the states, about the processor time of the
    two before: storage 2011 2's depot, where both sit on the plateau of
    the entry cell, in 13,703), then the search over the snap walk's
    states (:func:`_best_first_snap`, 1 / :data:`SNAP_SHARE` of the
    states), which alone expresses required concurrency (and costs most a
    state: 11 s of CPU for 3,512 states on parc-printer 2, 6 s on
    depots-like time 3, where they find none: the time form's fallback
    spent a 10-s budget there, while the STRIPS form's has only the lazy
    search).  The climb after
    the lazy search, not before as beside the GA: where the lazy search
    finds a plan, the construction's rows are those it gave before."""
    if con.snap is not None:
        found = _completed(con, prefix or [], max_states)
        if found is not None:
            return found
        lazy = FirstPlanSearch(con, climb=False, novelty=False)
        climb = FirstPlanSearch(con, lazy=False, novelty=False)
        novelty = FirstPlanSearch(con, climb=False, lazy=False)
        found = (lazy.step(max_states // 2) or climb.step(max_states // 2)
                 or novelty.step(NOVELTY_SHARE * max_states)
                 or _best_first_snap(con, max(1, max_states // SNAP_SHARE)))
        con.searched = FirstPlanSearch(con, climb=climb.climb, lazy=lazy.search,
                                       novelty=novelty.novelty)
        return found
    search = LazySearch(con)
    found = search.run(max_states)
    con.searched = FirstPlanSearch(con, lazy=search)
    return found


def _completed(con: Constructor, prefix: list[int], max_states: int) -> list[int] | None:
    """The construction's steps ``prefix``, then the steps of a best-first
    plan over the compressed states for the goal atoms they miss, each
    placed in the snap walk after them (one that the walk refuses, such as
    a second start of an envelope already running, left out); the steps
    if the walk then reaches every goal atom without a fault, else None.

    Why: the snap walk's states tell apart the orders and the running
    actions of steps that the compressed states merge, so its search can
    run out of states on a plan the compressed search finds at once (two
    airplanes taxiing on IPC 2004's compiled airport: 5,000 states without
    one, against 17 steps found in a few hundred).  The compressed search
    cannot express required concurrency (a window chain inside its
    envelope), but the construction, on the snap walk, has placed that
    already when it reached the goal atoms that need it; what it missed
    (the long taxi chains) is what the compressed search is good at."""
    steps: list[int] = []
    w = _placed(con, snap.new_walk(con.snap, con.eps, con.parts), prefix, steps)
    end = snap.finish(w)
    if snap.faulted(w, end):
        return None
    missing = con.goal[~end.state.facts[con.goal]]
    rest = (LazySearch(con, missing).run(max_states // COMPLETION_SHARE)
            if len(missing) else [])
    if rest is None:
        return None
    w = _placed(con, w, rest, steps)
    end = snap.finish(w)
    if snap.faulted(w, end) or not end.state.facts[con.goal].all():
        return None
    return steps


def _placed(con: Constructor, w, actions: list[int], steps: list[int]):
    """The walk ``w`` with ``actions`` placed in turn (one that cannot be
    placed is left out), each placed one appended to ``steps``."""
    for a in actions:
        w2 = snap.place(w, a, int(con.agent[a]), len(steps))
        if w2 is not None:
            w = w2
            steps.append(a)
    return w


def _best_first_snap(con: Constructor, max_states: int) -> list[int] | None:
    """:func:`best_first` over the snap walk's states
    (:mod:`planner.ga.heuristics.walk`): a node is a walk, its successors the
    starts the walk places without a fault, its estimate the relaxed plan
    from what it sees (the pending ends' adds hold), and a goal node one
    whose goal atoms hold once its pending ends happened, without a fault."""
    c = con.c
    goal = con.goal
    pos0 = np.where(c.cond_pos[:, 0, :] >= 0, c.cond_pos[:, 0, :], con.F).astype(np.int64)
    w0 = snap.new_walk(con.snap, con.eps, con.parts)
    view = snap.seen(w0)
    h0, pref0 = con.h_ff(view)
    if not np.isfinite(h0):
        return None
    seen = {snap.key(w0)}
    # per node: (walk, what it sees, parent node, action, preferred actions, depth)
    nodes: list[list] = [[w0, view, -1, -1, set(pref0), 0]]
    queues: list[list] = [[(h0, 0, 0)], [(h0, 0, 0)]]
    turn = 0
    while (queues[0] or queues[1]) and len(nodes) < max_states:
        turn ^= 1
        q = queues[turn] if queues[turn] else queues[turn ^ 1]
        _h, _d, i = heapq.heappop(q)
        w, view, _p, _a, pref, depth = nodes[i]
        if pref is None:           # expanded from the other queue already
            continue
        if view[goal].all():
            end = snap.finish(w)
            if not snap.faulted(w, end) and end.state.facts[goal].all():
                steps = []
                while nodes[i][2] >= 0:
                    steps.append(nodes[i][3])
                    i = nodes[i][2]
                return steps[::-1]
        nodes[i][4] = None
        # the starts whose conditions hold or a pending end makes true (the
        # walk lets it happen); the placement judges the rest
        cand = np.nonzero(np.append(view, True)[pos0].all(axis=1))[0]
        for a in cand.tolist():
            w2 = snap.place(w, a, int(con.agent[a]), depth)
            if w2 is None:
                continue
            k = snap.key(w2)
            if k in seen:
                continue
            seen.add(k)
            v2 = snap.seen(w2)
            h2, pref2 = con.h_ff(v2)
            if not np.isfinite(h2):
                continue
            nodes.append([w2, v2, i, a, set(pref2), depth + 1])
            entry = (h2, depth + 1, len(nodes) - 1)
            heapq.heappush(queues[0], entry)
            if a in pref:
                heapq.heappush(queues[1], entry)
    return None


def states_affordable(con: Constructor) -> int:
    """How many states :func:`best_first` may evaluate: each costs about a
    pass over the actions (their conditions, then the relaxed plan), so the
    work is bounded as states x actions: 5,000 states up to 400 actions,
    234 at 15,000 (docs/tuning.md#the-constructors-costs)."""
    return min(5000, 100 + 2_000_000 // max(con.A, 1))


def reaches_goal(con: Constructor, steps: list[int]) -> bool:
    """Whether ``steps`` apply one after the other and end with every goal
    atom true (the construction's simulation)."""
    return missed(con, steps) == 0


def missed(con: Constructor, steps: list[int]) -> int:
    """How many goal atoms are false after ``steps`` (all of them if a
    step does not apply), in the construction's simulation (a durative
    task's snap walk: after the pending ends happened, all of them if one
    faulted)."""
    if con.snap is not None:
        w = snap.new_walk(con.snap, con.eps, con.parts)
        for k, a in enumerate(steps):
            w = snap.place(w, a, int(con.agent[a]), k)
            if w is None:
                return len(con.goal)
        end = snap.finish(w)
        if snap.faulted(w, end):
            return len(con.goal)
        return int((~end.state.facts[con.goal]).sum())
    state, values = con.init.copy(), con.init_values.copy()
    con.close(state, values)
    for a in steps:
        if not con.applicable(a, state, values):
            return len(con.goal)
        con.apply(a, state, values)
    return int((~state[con.goal]).sum())


#: the preferred operators' queue gets this many pops ahead of the other
#: after each new best estimate (Fast Downward's boost for LAMA)
BOOST = 1000


class LazySearch:
    """Greedy best-first search with deferred evaluation, preferred
    operators and boosting, as in the first iteration of LAMA (Richter &
    Westphal 2010, after Fast Downward's lazy search): a successor enters
    the open lists with its parent's estimate and is evaluated only when
    popped; two lists, every successor and the preferred ones (the actions
    of the parent's relaxed plan), taken in turn, the preferred one
    ``BOOST`` pops ahead after each new best estimate; the estimate is the
    length of the relaxed plan (:func:`.state_space.unit_costs`), with the
    movers and refills its numeric conditions need
    (:class:`.numeric.NumericRelaxation`); a state whose relaxed plan does
    not exist is a dead end and is dropped.

    Resumable: :meth:`run` searches up to a number of evaluated states and
    can be called again to go on; ``done`` once the space is exhausted.

    Why: the eager search evaluated every successor of a state it expanded
    (thirty and more on a hoist's plateau) and ranked them by durations;
    the lazy one evaluates one state an expansion, so it crosses the
    plateaus of storage and the crates-and-pallets domain, where the
    estimate stays flat for thousands of states
    (docs/tuning.md#the-first-plans-search)."""

    def __init__(self, con: Constructor, goal: np.ndarray | None = None) -> None:
        state, values = start(self, con, goal)
        # expanded nodes: (state, values, parent, action)
        self.nodes: list[tuple] = []
        self.closed: set[bytes] = set()
        # entries: (estimate, counter, parent node, action); the root: parent -1
        # the open lists: every successor and the preferred ones, by the
        # relaxed plan's length and by the goal atoms left
        self.queues: list[list] = [[(0.0, 0, -1, -1)], [], [(0.0, 0, -1, -1)], []]
        self.prio = [0, 0, 0, 0]
        self.counter = 1
        self.best = np.inf
        self.best_left = np.inf
        self.root = (state, values)
        self.evaluated = 0
        self.done = False

    def run(self, max_states: int, stop: Callable[[], bool] | None = None,
            accept: Callable[[list[int]], bool] | None = None) -> list[int] | None:
        """The steps of a plan once the search reaches a state where every
        goal atom holds (and ``accept`` takes its steps: a durative plan
        placed in the snap walk; a refused one is searched past), None when
        ``max_states`` more states were evaluated, ``stop()`` said so
        (polled every 8 states) or the space is exhausted (``done``)."""
        con, goal = self.con, self.goal
        limit = self.evaluated + max_states
        queues, prio = self.queues, self.prio
        while self.evaluated < limit:
            open_ = [q for q in range(4) if queues[q]]
            if not open_:
                self.done = True
                return None
            if stop is not None and self.evaluated % 8 == 0 and stop():
                return None
            q = min(open_, key=lambda q: prio[q])
            prio[q] += 1
            _h, _c, parent, a = heapq.heappop(queues[q])
            got = visit(con, self.closed, *(self.root if parent < 0 else self.nodes[parent][:2]),
                        a)
            if got is None:
                continue
            st, vs = got
            self.evaluated += 1
            h, pref = self.numeric.estimate(st, vs, goal)
            if not np.isfinite(h):
                continue
            i = len(self.nodes)
            self.nodes.append((st, vs, parent, a))
            left = float((~st[goal]).sum())
            if left == 0:
                steps = self._steps(i)
                if accept is None or accept(steps):
                    return steps
                continue
            pref_set = set(pref)
            if h < self.best or left < self.best_left:
                self.best = min(self.best, h)
                self.best_left = min(self.best_left, left)
                prio[1] -= BOOST
                prio[3] -= BOOST
            cand = self.succ(st, vs).tolist()
            # the preferred first, so that among equal estimates they are popped first
            for b in sorted(cand, key=lambda b: b not in pref_set):
                c = self.counter
                self.counter += 1
                heapq.heappush(queues[0], (h, c, i, b))
                heapq.heappush(queues[2], (left, c, i, b))
                if b in pref_set:
                    heapq.heappush(queues[1], (h, c, i, b))
                    heapq.heappush(queues[3], (left, c, i, b))
        return None

    def _steps(self, i: int) -> list[int]:
        return path(self.nodes, i)


#: an enforced hill-climbing step gives up (and the best-first search takes
#: over) after this many states evaluated without a better estimate: FF's
#: breadth-first search crosses a plateau exhaustively, and where the
#: estimate is misled (storage's depot entry) it would spend the whole
#: slice there (docs/tuning.md#the-first-plans-search)
PLATEAU = 2000


class HillClimb:
    """FF's enforced hill-climbing with helpful actions (Hoffmann & Nebel
    2001): from the current state a breadth-first search over the helpful
    successors until a state with a strictly shorter relaxed plan
    (:func:`.state_space.unit_costs`' lengths), which becomes the current state; the climb
    ``failed`` at a dead end (the breadth-first search exhausted) or after
    :data:`PLATEAU` states without improving (FF then runs its complete
    best-first search: :class:`FirstPlanSearch`).  A helpful action applies
    in the state and adds a fact that the relaxed plan needs and the state
    lacks (a goal atom or a precondition of one of its actions): FF's
    helpful actions with the relaxed plan's first layer taken as every fact
    it needs (the relaxation here has no layers).

    Resumable as :class:`LazySearch`: :meth:`run` evaluates up to a number of
    states and goes on from there when called again.

    Why: where the estimate falls steadily (parc-printer's sheets each taken
    through the printer's modules in turn), the climb commits to the first
    better state and its search stays near the path; the best-first search
    keeps every open state of equal estimate and, with several sheets
    interleaved, spreads over them (parc-printer 2011 2: no plan in 20,000
    states, where the climb needs about 2,000)."""

    def __init__(self, con: Constructor, goal: np.ndarray | None = None) -> None:
        state, values = start(self, con, goal)
        # nodes: (state, values, parent, action)
        self.nodes: list[tuple] = [(state, values, -1, -1)]
        self.evaluated = 1
        self.failed = False
        h, helpful = self._estimate(state, values)
        self.queue: deque = deque()
        self.seen: set[bytes] = set()
        self.best = h
        self.spent = 0
        if not np.isfinite(h):
            self.failed = True
        else:
            self._climb_to(0, helpful)

    def _estimate(self, state: np.ndarray, values: np.ndarray) -> tuple[float, list[int]]:
        """(the estimate, :class:`NumericRelaxation`'s: the relaxed plan's
        length with its numeric movers and refills; the helpful actions in
        order)."""
        con = self.con
        h, acts = self.numeric.estimate(state, values, self.goal)
        if not np.isfinite(h):
            return np.inf, []
        acts = list(dict.fromkeys(acts))
        need = np.zeros(con.F + 1, dtype=bool)
        need[self.goal] = True
        for a in acts:
            need[con.pre_list[a]] = True
        need[:con.F] &= ~state
        need[con.F] = False
        in_plan = set(acts)
        cand = self.succ(state, values).tolist()
        ptr, fact = con.add_ptr, con.add_fact
        # a refill the numbers need (a recharge) adds no fact: helpful too
        refill = self.numeric.active
        helpful = [b for b in cand if need[fact[ptr[b]:ptr[b + 1]]].any()
                   or (refill and b in in_plan)]
        # the relaxed plan's own actions first (FF's order is the generation's)
        helpful.sort(key=lambda b: b not in in_plan)
        return h, helpful

    def _climb_to(self, i: int, helpful: list[int]) -> None:
        """Node ``i`` becomes the current state: a new breadth-first search
        from it."""
        st, vs = self.nodes[i][0], self.nodes[i][1]
        self.queue = deque((i, b) for b in helpful)
        self.seen = {state_key(st, vs)}
        self.spent = 0

    def run(self, max_states: int, stop: Callable[[], bool] | None = None,
            accept: Callable[[list[int]], bool] | None = None) -> list[int] | None:
        """The steps of a plan once the climb reaches a state where every
        goal atom holds (and ``accept`` takes them; a refused one is passed
        over), None when ``max_states`` more states were evaluated,
        ``stop()`` said so (polled every 8 states) or the climb ``failed``."""
        con, goal = self.con, self.goal
        limit = self.evaluated + max_states
        while self.evaluated < limit and not self.failed:
            if not self.queue or self.spent >= PLATEAU:
                self.failed = True
                return None
            if stop is not None and self.evaluated % 8 == 0 and stop():
                return None
            parent, a = self.queue.popleft()
            got = visit(con, self.seen, *self.nodes[parent][:2], a)
            if got is None:
                continue
            st, vs = got
            self.evaluated += 1
            self.spent += 1
            h, helpful = self._estimate(st, vs)
            if not np.isfinite(h):
                continue
            i = len(self.nodes)
            self.nodes.append((st, vs, parent, a))
            if not (~st[goal]).any():
                steps = self._steps(i)
                if accept is None or accept(steps):
                    return steps
                continue
            if h < self.best:
                self.best = h
                self._climb_to(i, helpful)
            else:
                self.queue.extend((i, b) for b in helpful)
        return None

    def _steps(self, i: int) -> list[int]:
        return path(self.nodes, i)


#: after the climb failed, the lazy search and the novelty search take
#: turns of this many states (the lazy search's; the novelty search's turn is
#: NOVELTY_SHARE times as many: a state of it costs about a quarter, no
#: relaxed plan of its own; storage 2011 1, 0.25 against 0.07 ms)
TURN = 10000
NOVELTY_SHARE = 4


class FirstPlanSearch:
    """A search for a first plan that goes on where it stopped, in FF's two
    phases: :class:`HillClimb`, then, once the climb failed, a
    :class:`LazySearch` from the initial state (the climb's states are not
    reused, as in FF), taking turns with the novelty search
    (:class:`planner.ga.heuristics.novelty.NoveltySearch`, BFWS) from the
    initial state too; to every goal atom, a durative task's plan taken once
    the snap walk places it and reaches the goal (:func:`_completed`'s
    placement, the whole plan from an empty walk).

    Why: the GA runs while no plan is found; the search runs beside it, a
    slice of states between two generations (:meth:`step`), so that its
    share of the run grows with the time limit instead of stopping at a
    fixed count, and the time limit stays a wall (``stop``).  The climb
    first because where it succeeds it needs far fewer states than the
    best-first search (parc-printer), and where it fails it fails early
    (:data:`PLATEAU`), which the best-first search's completeness then
    covers (docs/design.md, the first plan's search).  The novelty search
    beside it: where the relaxed plan misleads both (storage's depot, closed
    by the estimate's favourite drop), exploring what is new walks out of
    the plateau; the lazy search's turn comes first, so a plan it finds in
    its first :data:`TURN` states is the one it found alone."""

    def __init__(self, con: Constructor, climb: bool | HillClimb = True,
                 lazy: bool | LazySearch = True,
                 novelty: bool | NoveltySearch = True) -> None:
        """``climb``, ``lazy``, ``novelty``: which searches run (at least
        one; the novelty search beside or in place of the lazy one), each
        new, or one that ran before to go on from (the construction's
        fallback's, :func:`best_first`; a climb that failed is passed)."""
        self.con = con
        self.climb = (climb if isinstance(climb, HillClimb)
                      else HillClimb(con) if climb else None)
        self.lazy, self.use_novelty = bool(lazy), bool(novelty)
        self.search = lazy if isinstance(lazy, LazySearch) else None
        self.novelty = novelty if isinstance(novelty, NoveltySearch) else None
        self.phases: list | None = None         # after the climb: (search, turn)
        if self.climb is None or self.climb.failed:
            self._second_phase()
        self._fit: list[int] = []

    def _second_phase(self) -> None:
        """The lazy search and the novelty search (those asked for; from the
        initial state unless given), the lazy search's turn first."""
        self.phases = []
        if self.lazy:
            self.search = self.search or LazySearch(self.con)
            self.phases.append((self.search, TURN))
        if self.use_novelty:
            self.novelty = self.novelty or NoveltySearch(self.con)
            self.phases.append((self.novelty, TURN * NOVELTY_SHARE))
        self.turn = 0
        self.turn_left = self.phases[0][1] if self.phases else 0

    @property
    def done(self) -> bool:
        """No plan will come: the compressed space is exhausted, or the
        climb failed where it is the only phase."""
        if self.phases is None:
            return self.climb.failed and not (self.lazy or self.use_novelty)
        return all(search.done for search, _turn in self.phases)

    @property
    def evaluated(self) -> int:
        """States evaluated so far, by every phase (the novelty search's
        states generated)."""
        return ((self.climb.evaluated if self.climb is not None else 0)
                + sum(search.evaluated for search, _turn in self.phases or []))

    def step(self, max_states: int, stop: Callable[[], bool] | None = None) -> list[int] | None:
        """The plan's steps once found (within about ``max_states`` more
        states), else None (call again to go on)."""
        accept = None if self.con.snap is None else self._placed
        if self.phases is None:
            climb = self.climb
            before = climb.evaluated
            found = climb.run(max_states, stop, accept)
            if found is not None:
                return found if accept is None else self._fit
            if not climb.failed or not (self.lazy or self.use_novelty):
                return None
            max_states -= climb.evaluated - before
            self._second_phase()
        phases = self.phases
        while max_states > 0 and not self.done:
            search = phases[self.turn][0]
            before = search.evaluated
            budget = max_states if len(phases) == 1 else min(max_states, self.turn_left)
            found = search.run(budget, stop, accept)
            if found is not None:
                return found if accept is None else self._fit
            used = search.evaluated - before
            max_states -= used
            self.turn_left -= used
            if stop is not None and stop():
                return None
            if self.turn_left <= 0 or search.done:
                self.turn = (self.turn + 1) % len(phases)
                self.turn_left = phases[self.turn][1]
        return None

    def _placed(self, steps: list[int]) -> bool:
        con = self.con
        placed: list[int] = []
        w = _placed(con, snap.new_walk(con.snap, con.eps, con.parts), steps, placed)
        end = snap.finish(w)
        if snap.faulted(w, end) or not end.state.facts[con.goal].all():
            return False
        self._fit = placed
        return True
