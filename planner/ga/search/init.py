"""The initial population: random, as the paper's (feasibility is not
required; the fitness sorts it out); with the informed operators a small
share is constructed instead (:mod:`planner.ga.heuristics.construct`)."""

from __future__ import annotations

from typing import Callable

import numpy as np

from planner.ga.encoding import Encoding
from planner.ga.heuristics.best_first import FirstPlanSearch, states_affordable
from planner.ga.heuristics.construct import LOST, Constructor, constructed
from planner.ga.heuristics.seeds import _child, place_seeds
from planner.ga.sim import kernel
from planner.ga.sim.fitness import Fitness, evaluate


def random_genes(enc: Encoding, shape: tuple[int, ...], *, rng: np.random.Generator,
                 agent_gene_rate: float) -> np.ndarray:
    """Random active genes: an agent gene with probability ``agent_gene_rate``
    (uniform over agents), else a task gene (uniform over tasks)."""
    agent = rng.random(shape) < agent_gene_rate if enc.n_tasks else np.ones(shape, bool)
    a = rng.integers(0, enc.n_agents, size=shape)
    t = rng.integers(0, max(enc.n_tasks, 1), size=shape)
    return np.where(agent, enc.agent_gene(a), enc.task_gene(t)).astype(np.int32)


def init_random(enc: Encoding, n: int, active: int, inactive: int, *,
                rng: np.random.Generator, agent_gene_rate: float = 0.15) -> np.ndarray:
    """A random population int32[n, active + inactive].

    Each gene is inactive with probability ``inactive / (active + inactive)``
    and otherwise a random agent or task gene, so a chromosome has about
    ``active`` active genes spread among dummies (the paper's Fig. 1).
    """
    L = max(active + inactive, 1)
    genes = random_genes(enc, (n, L), rng=rng, agent_gene_rate=agent_gene_rate)
    dummy = rng.random((n, L)) < inactive / L
    return np.where(dummy, 0, genes).astype(np.int32)


def _affordable(model) -> int:
    """How many chromosomes to construct at most: a construction costs about
    goal atoms x grounded actions (one h_add per goal atom, Python steps
    per action), so the count falls with both (figures:
    docs/tuning.md#constructed-start-its-cost)."""
    goal = max(len(model.task.goal[0].pos), 1)
    return max(2, int(3000 / (goal * (1.0 + model.task.num_actions / 1000.0))))


def init_population(model, config, n: int, active: int, inactive: int, *,
                    rng: np.random.Generator, seeds=None, soft: bool = True,
                    keep: Callable | None = None,
                    stop: Callable[[], bool] | None = None) -> np.ndarray:
    """The first population (:func:`_first_population`); with ``seeds``
    (chromosomes: a warm start's seeds and their completions, evaluated
    already, :mod:`planner.ga.heuristics.seeds`), those in the first rows: the
    constructed rows start from nothing (an old plan can be a poor start:
    docs/tuning.md#constructed-start-its-cost).
    Without seeds, exactly the population of a run without them.  ``soft``:
    with rows constructed for the PDDL 3 goal preferences (:func:`_soft_rows`).
    ``keep`` and ``stop``: the construction's, see
    :func:`~planner.ga.heuristics.construct.constructed` (:meth:`FirstPlan.adopt`,
    :func:`rows_stop`)."""
    pop = _first_population(model, config, n, active, inactive, rng=rng, soft=soft, keep=keep,
                            stop=stop)
    if not seeds:
        return pop
    return place_seeds(pop, [np.trim_zeros(np.asarray(s, dtype=np.int32), "b")
                             for s in seeds], 1, inactive)


def _first_population(model, config, n: int, active: int, inactive: int, *,
                      rng: np.random.Generator, soft: bool = True,
                      keep: Callable | None = None,
                      stop: Callable[[], bool] | None = None) -> np.ndarray:
    """The first population of ``model``'s task (a FitnessModel) under
    ``config`` (a GAConfig): :func:`init_random` for the
    paper's operators (exactly its random start, the same draws); with the
    informed ones, ``seed_fraction`` of the rows (at least 1 when it is
    positive) are constructed chromosomes
    (:func:`planner.ga.heuristics.construct.constructed`; those that miss more than 5 %
    of the goal atoms are not kept) in place of the last random rows.  The
    rows are as wide as the longest plus ``inactive`` genes."""
    enc = model.encoding
    pop = init_random(enc, n, active, inactive, rng=rng, agent_gene_rate=config.agent_gene_rate)
    k = 0
    goal = model.task.goal[0] if model.task.goal else None
    # a goal of numeric conditions only (a counter to 50) is constructed too
    n_goal = len(goal.pos) + len(goal.numeric) if goal is not None else 0
    if config.operators == "informed" and config.seed_fraction > 0 and n_goal:
        k = min(n, max(1, int(round(config.seed_fraction * n))), _affordable(model))
    soft_rows = _soft_rows(model, config, n, rng=rng) if soft else []
    if k == 0:
        return _in_tail(pop, soft_rows, inactive)
    # the construction draws from a child of ``rng`` (spawning leaves the
    # parent's stream as it is): without a kept construction the run is the
    # random start's, draw for draw
    rows = constructed(model.compiled, enc, model.task.goal[0].pos, k, rng=_child(rng),
                       task=model.task if model.ext is not None else None,
                       snap=model.task, eps=model.eps, keep=keep, stop=stop)
    built = np.zeros((len(rows), max(len(r) for r in rows)), dtype=np.int32)
    for i, r in enumerate(rows):
        built[i, :len(r)] = r
    # keep the valid ones and those that miss at most 5 % of the goal atoms;
    # a construction that missed more was misled (resources: fuel, batteries)
    # and would only draw the search to its neighbourhood
    fit = evaluate(model, built)
    ok = fit.feasible | (fit.counts[:, kernel.C_GOAL] <= LOST * n_goal)
    return _in_tail(pop, soft_rows + [r for r, keep in zip(built, ok) if keep], inactive)


def _in_tail(pop: np.ndarray, rows: list[np.ndarray], inactive: int) -> np.ndarray:
    """``pop`` with its last rows replaced by ``rows`` (active genes, at most
    the population), widened to the longest plus ``inactive`` genes."""
    rows = rows[-pop.shape[0]:]
    if not rows:
        return pop
    width = max(pop.shape[1], max(len(r) for r in rows) + inactive)
    out = _widen(pop, width).copy()
    start = pop.shape[0] - len(rows)
    out[start:] = 0
    for i, r in enumerate(rows):
        out[start + i, :len(r)] = r
    return out


#: constructions per goal set drawn for the goal preferences (_soft_rows)
SOFT_SETS = 4


def _soft_rows(model, config, n: int, *, rng: np.random.Generator) -> list[np.ndarray]:
    """Constructed rows that also reach PDDL 3 goal preferences: the
    constructor plans for the hard goal atoms plus the atoms of the goal
    preference instances (those of one conjunction without numbers): all
    of them for one set, a random half for each other, since preferences
    may exclude each other (tpp: a good stored at level 1 or at level 2).
    Only the rows that keep the hard goal are kept.  None for a task
    without priced goal preferences (and then no random number is drawn)."""
    soft = model.soft
    if soft is None or config.operators != "informed" or config.seed_fraction <= 0:
        return []
    prefs = model.task.preferences
    atoms = [c.pos for g in prefs.goal if g.counter >= 0 and len(g.condition) == 1
             for c in g.condition if len(c.pos) and not c.numeric]
    if not atoms:
        return []
    hard = model.task.goal[0].pos if model.task.goal else np.zeros(0, dtype=np.int32)
    k = min(n, max(SOFT_SETS, int(round(config.seed_fraction * n))), _affordable(model))
    child = _child(rng)
    sets = [np.arange(len(atoms))] + [np.flatnonzero(child.random(len(atoms)) < 0.5)
                                       for _ in range(SOFT_SETS - 1)]
    rows: list[np.ndarray] = []
    for chosen in sets:
        goal = np.unique(np.concatenate([hard] + [atoms[i] for i in chosen])).astype(np.int32)
        rows += constructed(model.compiled, model.encoding, goal, max(1, k // SOFT_SETS),
                            rng=child, task=model.task if model.ext is not None else None,
                            snap=model.task, eps=model.eps, fallback=False)
    built = np.zeros((len(rows), max(len(r) for r in rows)), dtype=np.int32)
    for i, r in enumerate(rows):
        built[i, :len(r)] = r
    fit = evaluate(model, built)
    return [r for r, ok in zip(rows, fit.feasible) if ok]


def _widen(pop: np.ndarray, width: int) -> np.ndarray:
    return np.pad(pop, ((0, 0), (0, width - pop.shape[1]))) if pop.shape[1] < width else pop


#: without a time limit, a slice of the first plan's search between two
#: generations evaluates this share (1 / SLICE_SHARE) of the fallback's
#: states (states_affordable): a fixed count, so the run is reproducible
SLICE_SHARE = 5
#: with a time limit, the search's slices take at most this share of the
#: run's time so far (the GA, the first population and its fallback the rest)
TIME_SHARE = 0.5


def rows_stop(elapsed: Callable[[], float]) -> Callable[[], bool]:
    """The construction's ``stop`` with a time limit (``elapsed``: the
    run's seconds so far): the rows after a fallback that found no plan
    stop once they took as long as the construction before them (the
    first row, its retries and the fallback; polled first right after it).

    Why: each costs about the first's, and they seldom reach the goal
    where the first and the search did not (storage 2011 1: nine rows took
    12.6 s of a 20-s limit, all missing 2-6 goal atoms, and the slices then
    found the plan in 2.4 s), but where they are cheap they may
    (satellite-numeric 9: rows 5, 8 and 9 of ten, 2 s after a 4.8-s
    fallback; a stop at a quarter of a 10-s limit lost them)."""
    start: list[float] = []

    def stop() -> bool:
        now = elapsed()
        if not start:
            start.append(now)
        return now >= 2 * start[0]
    return stop


class FirstPlan:
    """The search for a first plan (:class:`FirstPlanSearch`) run a slice
    between two generations while the population holds no plan; a plan it
    finds takes the place of the population's worst row.

    Why: the construction's fallback searches a fixed number of states once;
    where it falls short (storage's hoist, a crate that must come off its
    pallet again, a truck's last drive) the GA alone rarely finds the plan,
    while the search finds it given more states.  Its slices take a share
    of the run's time (:data:`TIME_SHARE`) where the run has a time limit,
    so the share grows with the limit, and stop at the limit, a wall;
    without one, a fixed number of states each (:data:`SLICE_SHARE`), so that
    a seeded run gives the same plan on any machine
    (docs/tuning.md#the-first-plans-search)."""

    def __init__(self, model, clock: Callable[[], float] | None = None,
                 t0: float = 0.0) -> None:
        self.model = model
        self.clock, self.t0, self.spent = clock, t0, 0.0
        self.search: FirstPlanSearch | None = None   # built at the first slice
        self.released = False

    @classmethod
    def of(cls, model, config, clock: Callable[[], float] | None = None,
           t0: float = 0.0) -> "FirstPlan | None":
        """The search for ``model``'s task under ``config`` (``clock`` and the
        run's start ``t0`` for its time share, with a time limit), None where
        it does not apply: the paper's operators, or no goal atoms to reach
        (a goal with numeric conditions, or one of several alternatives: the
        constructed start handles those)."""
        goal = model.task.goal
        if config.operators != "informed" or len(goal) != 1 or not len(goal[0].pos):
            return None
        if len(goal[0].numeric):
            return None
        return cls(model, clock if config.time_limit is not None else None, t0)

    def adopt(self, con: Constructor) -> None:
        """Go on from the first population's construction's fallback
        searches (``con``: its constructor, its searches kept on it),
        unless a slice ran already.

        Why: the fallback's climb, lazy search and novelty search are the
        ones the slices run; started again, each would walk the same states
        first (storage 2011 1, the search alone after the fallback: a plan
        after 34,580 more states and 5.2 s of CPU, against 62,931 states
        and 9.4 s started again)."""
        if self.search is None and con.searched is not None:
            self._start(con, con.searched)

    def release(self) -> None:
        """Drop the search and its states: the population holds a plan, and
        the slices run only while it holds none (an adopted fallback's
        searches hold thousands of states, each a copy of the facts)."""
        self.search = self.con = None
        self.released = True

    def _start(self, con: Constructor | None = None,
               search: FirstPlanSearch | None = None) -> None:
        if con is None:
            model = self.model
            task = model.task
            con = Constructor(model.compiled, model.encoding, task.goal[0].pos,
                              task if model.ext is not None else None, task, model.eps)
        self.con = con
        self.search = search or FirstPlanSearch(con)
        self.slice = max(20, states_affordable(con) // SLICE_SHARE)

    def step(self, pop: np.ndarray, fit: Fitness, inactive: int,
             stop: Callable[[], bool] | None = None) -> tuple[np.ndarray, Fitness] | None:
        """One slice (``stop``: the time wall, polled within it); with a plan
        found, the population with it in place of the worst row (the others
        as they were), and its fitness; else None."""
        if self.released:
            return None
        if self.search is None:
            self._start()
        if self.search.done:
            return None
        states = self.slice
        clock = self.clock
        if clock is not None:
            start = clock()
            left = TIME_SHARE * (start - self.t0) - self.spent
            if left <= 0:
                return None
            wall = stop
            states = 1 << 62

            def stop() -> bool:
                return clock() - start >= left or (wall is not None and wall())
        steps = self.search.step(states, stop)
        if clock is not None:
            self.spent += clock() - start
        if steps is None:
            return None
        row = self.con.chromosome(steps)
        out = _widen(pop, max(pop.shape[1], len(row) + inactive)).copy()
        worst = int(np.argmax(fit.cost))
        out[worst] = 0
        out[worst, :len(row)] = row
        return out, evaluate(self.model, out, np.array([worst]), fit)
