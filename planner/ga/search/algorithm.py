"""The genetic planner's main loop (the paper's section III-IV).

::

    population <- random chromosomes                      (init.init_population;
                  [informed: a few constructed ones]       construct.constructed)
    evaluate all                                          (fitness.evaluate)
    repeat until a stopping criterion:
        elite  <- the `elite` best, unchanged             (selection.sel_elite)
        mothers, fathers <- rank selection, two groups    (selection.sel_parent_groups)
        children <- one-point crossover + fixing          (crossover)
        children <- swap / replace / shrink / growth with a rising rate
        [informed: some children are instead repaired copies of their
         parent: achievers inserted at the first failure, `repair_steps`
         times, or the failing gene dropped]
        population <- elite + children, width = longest active part + K
        evaluate the rows that changed
        [every `polish_every` generations: the best feasible individual,
         hill-climbed (local.polish), replaces the worst]
    best <- the best feasible individual seen (else the cheapest), polished
    (with `polish`; not when interrupted: the best with local.STRUCTURAL
    moves and the local.LONG budget, up to `polish_starts` - 1 other
    distinct feasible individuals with local.STANDARD and local.SHORT, the
    cheapest result kept; all of them together simulating at most
    `polish_share` times the individuals the search simulated)

The result is the best chromosome, its applied actions and its fitness;
:func:`planner.api.solve` schedules and validates them (the plans layer
sits above this one).  Polishing only accepts feasible neighbours of lower
cost, so it never turns a valid plan into an invalid one; the scheduled
plan is validated before it is reported anyway.  The best feasible
individual is tracked apart from the cheapest: a run stopped by
``should_stop`` or Ctrl-C returns the best valid plan found so far whenever
one was found.

The final polish is bounded by the search's own work, not by a clock:
``polish_share`` times the individuals evaluated before it (the
generations, their memetic polishes, the epochs).  A bound in seconds
would make a seeded run's plan depend on the machine and its load; a bound
in individuals keeps it reproducible, keeps every run whose polish ends
within it bit-identical, and makes a run of fewer generations a shorter
one (before it, a 20 x 60 mission at 40 generations polished for minutes
after a search of seconds).

Stopping criteria: the number of generations (the paper's), a target cost,
no improvement for ``patience`` generations, a time limit, the first
feasible plan, ``should_stop()`` or Ctrl-C (both "interrupted").  The time
limit is a wall for the whole call: the polish checks it between climb
rounds, kicks and starts, and returns the best it has.

With a time limit the generations are not the bound (``extend``, see
:func:`_extends`): a run without a valid plan goes on until it finds one
(``restart_after`` redraws a stuck population), and one with a plan goes
on in epochs of ``generations``, each starting with the best polished as at
the end and the population restarted from it (:func:`_next_epoch`), until
the time left is what the last such polish took.

Anytime: ``on_improvement`` is told every strictly cheaper feasible
individual as soon as a generation (or a start of the final polish) finds
it, as an :class:`Improvement`; :func:`planner.api.solve` schedules and
validates some of them (this layer cannot) and so reports the first valid
plan at once and the better ones as they come.  Telling draws no random
number: a run with the hook gives the same result as one without.
"""

from __future__ import annotations

import logging
import time
from dataclasses import dataclass, replace
from typing import Callable, Sequence

import numpy as np

from planner.ga.config import GAConfig
from planner.ga.encoding import Encoding
from planner.ga.heuristics.seeds import repairs, seed_chromosome, seed_rows
from planner.ga.search import crossover, local, mutation, selection
from planner.ga.search.init import init_population, init_random
from planner.ga.sim import kernel, warmup
from planner.ga.sim.fitness import (COUNT_NAMES, FIELDS, Fitness, FitnessModel, applied_steps,
                                    evaluate, prepare)
from planner.ga.sim.simulate import simulate
from planner.grounding.task import GroundTask

log = logging.getLogger(__name__)

STOP_GENERATIONS = "generations"
STOP_TARGET = "target cost"
STOP_PATIENCE = "no improvement"
STOP_TIME = "time limit"
STOP_FEASIBLE = "feasible"
STOP_INTERRUPTED = "interrupted"
# the stop reasons in words, for people (the values above stay the JSON's)
STOP_PHRASES = {STOP_GENERATIONS: "generation limit", STOP_TARGET: "target cost reached",
                STOP_PATIENCE: "patience (no improvement)", STOP_TIME: "time limit",
                STOP_FEASIBLE: "first feasible plan", STOP_INTERRUPTED: "interrupted"}
PHASE_SEARCH = "search"
PHASE_POLISH = "polish"


@dataclass(frozen=True)
class GenerationStats:
    """One line of the convergence history (the paper's Fig. 8)."""

    generation: int
    best_cost: float         # best of this generation
    mean_cost: float
    best_feasible: bool      # is this generation's best feasible
    feasible: int            # feasible individuals
    best_so_far: float
    evaluations: int         # cumulative
    seconds: float           # since the start
    best_makespan: float = float("nan")   # of the best valid plan so far (before polishing)
    phase: str = PHASE_SEARCH   # PHASE_POLISH: the final polish (told as it starts and goes on)
    polish_evaluations: int = 0           # the final polish's individuals simulated so far
    polish_budget: int | None = None      # ... and at most (GAConfig.polish_share), None: unbounded


@dataclass(frozen=True, eq=False)
class Improvement:
    """A strictly cheaper feasible individual, as the search found it (not
    yet scheduled nor validated).

    generation: when (0 = the initial population; the last generation for
    the final polish); seconds: since :func:`evolve` started; cost,
    makespan, energy: its fitness (the makespan of the ordered rule, the
    scheduled plan's may be shorter); chromosome: its genes.
    :meth:`steps` decodes it, on demand, since only the improvements that
    are validated need it.
    """

    generation: int
    seconds: float
    cost: float
    makespan: float
    energy: float
    chromosome: np.ndarray
    model: FitnessModel

    @property
    def task(self) -> GroundTask:
        """The task the action indices of :meth:`steps` refer to."""
        return self.model.task

    def steps(self) -> tuple[tuple[int, ...], tuple[str | None, ...]]:
        """Its applied actions and the name of each one's agent (None when
        the agents are implicit), as :class:`EvolutionResult` gives them."""
        enc = self.model.encoding
        actions, agents = _applied(self.model, self.chromosome)
        return actions, tuple(None if enc.implicit_agent else enc.agents[a] for a in agents)


def _tell(on_improvement: "Callable[[Improvement], None] | None", model: FitnessModel,
          feas: tuple[np.ndarray, Fitness] | None, told: float, gen: int,
          seconds: Callable[[], float]) -> float:
    """Tell ``on_improvement`` the best feasible individual when it is
    cheaper than the last one told (cost ``told``); the cost told last.
    (``seconds`` reads the clock only then: a run without the hook reads
    it as often as before.)"""
    if on_improvement is None or feas is None or not float(feas[1].cost[0]) < told - 1e-12:
        return told
    row, f = feas
    on_improvement(Improvement(gen, seconds(), float(f.cost[0]), float(f.makespan[0]),
                               float(f.energy[0]), row.copy(), model))
    return float(f.cost[0])


@dataclass(frozen=True, eq=False)
class EvolutionResult:
    """What :func:`evolve` found.

    Attributes
    ----------
    chromosome: int32[L], the best individual (trailing inactive genes cut).
    task: the grounded task its action indices refer to (the task given to
        :func:`evolve`, with conditional effects split into variants).
    actions: grounded action indices of its applied steps, in gene order
        (the compressed sequential plan); agents: the agent index of each;
        step_agents: the agent name of each (None when the agents are
        implicit), what a scheduled plan step records.
    cost: its fitness (eq. 5); penalty: its hard penalties; award: awards.
    feasible: all penalties 0, i.e. the decoded plan is valid.
    makespan: the fitness's makespan of the compressed plan (the ordered
        rule; the scheduled plan's may be shorter);
    energy: eq. 3; counts: the fitness counts by name.
    objective: the resolved objective.  agent_names: the encoding's agents.
    history: one :class:`GenerationStats` per generation (0 = initial).
    generations: generations run; evaluations: individuals simulated;
    seconds: wall time; search_seconds, polish_seconds: of it, the
    generations and the final polish; stop_reason: see the module
    docstring (STOP_* values; :attr:`stop_phrase` in words).
    polish_evaluations: the final polish's individuals simulated (part of
    ``evaluations``); polish_budget: its bound (``GAConfig.polish_share``
    times the search's evaluations), None when unbounded or not polished.
    """

    chromosome: np.ndarray
    task: GroundTask
    actions: tuple[int, ...]
    agents: tuple[int, ...]
    step_agents: tuple[str | None, ...]
    cost: float
    penalty: float
    award: float
    feasible: bool
    makespan: float
    energy: float
    counts: dict[str, int]
    objective: str
    agent_names: tuple[str, ...]
    history: tuple[GenerationStats, ...]
    generations: int
    evaluations: int
    seconds: float
    stop_reason: str
    search_seconds: float = 0.0
    polish_seconds: float = 0.0
    polish_evaluations: int = 0
    polish_budget: int | None = None

    @property
    def stop_phrase(self) -> str:
        """Why the run stopped, in words ("generation limit")."""
        return STOP_PHRASES.get(self.stop_reason, self.stop_reason)

    @property
    def polish_limited(self) -> bool:
        """Did the final polish stop at its budget (rather than at a local
        optimum, its counts or the time limit)?"""
        return self.polish_budget is not None and self.polish_evaluations >= self.polish_budget

    def history_array(self) -> dict[str, np.ndarray]:
        """The history as columns (for plotting)."""
        return {f: np.asarray([getattr(h, f) for h in self.history])
                for f in GenerationStats.__dataclass_fields__}


def _active_len(pop: np.ndarray) -> np.ndarray:
    return (pop > 0).sum(axis=1)


def _compact(pop: np.ndarray) -> np.ndarray:
    """Active genes first (order kept), inactive after."""
    order = np.argsort(pop == 0, axis=1, kind="stable")
    return np.take_along_axis(pop, order, axis=1)


def resize(pop: np.ndarray, inactive: int) -> tuple[np.ndarray, bool]:
    """Keep the width at the longest active part + ``inactive`` genes.

    Widening appends inactive columns (genes do not move).  Narrowing, done
    only once the width exceeds the need by ``inactive`` more (to avoid
    churn), compacts every row and cuts; it returns True then, since gene
    positions moved.
    """
    need = int(_active_len(pop).max(initial=0)) + inactive
    need = max(need, 1)
    L = pop.shape[1]
    if L < need:
        return np.pad(pop, ((0, 0), (0, need - L))), False
    if L > need + inactive:
        return np.ascontiguousarray(_compact(pop)[:, :need]), True
    return pop, False


def _initial_length(task: GroundTask, enc: Encoding, config: GAConfig) -> int:
    if config.initial_length is not None:
        return max(1, config.initial_length)
    goal = max((len(g.pos) + len(g.neg) + len(g.numeric) for g in task.goal), default=1)
    return max(4, 2 * goal + enc.n_agents)


def _room(pop: np.ndarray, k: int) -> np.ndarray:
    """``pop`` with inactive columns appended so every row has ``k`` inactive genes."""
    short = k - int((pop == 0).sum(axis=1).min(initial=k))
    return np.pad(pop, ((0, 0), (0, short))) if short > 0 else pop


def _pad_to(pop: np.ndarray, width: int) -> np.ndarray:
    return np.pad(pop, ((0, 0), (0, width - pop.shape[1]))) if pop.shape[1] < width else pop


def _informed(model: FitnessModel, pop: np.ndarray, fit: Fitness, ach, steps: int, *,
              rng: np.random.Generator, balance: float = 0.0) -> tuple[np.ndarray, int]:
    """Informed variation of every row of ``pop`` (whose fitness is ``fit``):
    with probability 0.2 drop the first failing gene, else ``steps`` rounds
    of achiever insertion (re-evaluating in between, so a chain of missing
    preconditions is repaired backwards).  The result may be wider; the
    second value counts the individuals simulated on the way."""
    enc = model.encoding
    drop = (rng.random(len(pop)) < 0.2) & (fit.fail[:, 0] >= 0)
    out = mutation.mut_drop_failing(pop, rng=rng, enc=enc, rate=1.0, fail=fit.fail)
    out = np.where(drop[:, None], out, pop)
    rows = np.nonzero(~drop)[0]
    if len(rows) == 0:
        return out, 0
    sub = pop[rows]
    sf = fit.take(rows)
    evals = 0
    prev = None
    for step in range(steps):
        if step:
            # only rows the last insertion changed need simulating again
            again = np.nonzero(np.any(sub != _pad_to(prev, sub.shape[1]), axis=1))[0]
            sf = evaluate(model, sub, again, sf)
            evals += len(again)
        prev = sub
        sub = mutation.mut_insert_achiever(_room(sub, 3), rng=rng, enc=enc, rate=1.0,
                                           fail=sf.fail, final_facts=sf.final_facts,
                                           achievers=ach, fail_facts=sf.fail_facts,
                                           compiled=model.compiled, balance=balance)
    out = _pad_to(out, sub.shape[1])
    out[rows] = _pad_to(sub, out.shape[1])
    return out, evals


def _mutate(children: np.ndarray, enc: Encoding, rate: float, config: GAConfig, *,
            rng: np.random.Generator) -> np.ndarray:
    c = mutation.mut_swap(children, rng=rng, enc=enc, rate=rate)
    c = mutation.mut_replace(c, rng=rng, enc=enc, rate=rate)
    c = mutation.mut_shrink(c, rng=rng, enc=enc, rate=rate)
    c = mutation.mut_growth(c, rng=rng, enc=enc, rate=rate,
                            agent_gene_rate=config.agent_gene_rate)
    return c


def _stats(gen: int, fit: Fitness, best_cost: float, evals: int, seconds: float,
           feas: tuple[np.ndarray, Fitness] | None) -> GenerationStats:
    b = int(np.argmin(fit.cost))
    return GenerationStats(gen, float(fit.cost[b]), float(fit.cost.mean()),
                           bool(fit.feasible[b]), int(fit.feasible.sum()), best_cost, evals,
                           seconds,
                           float(feas[1].makespan[0]) if feas is not None else float("nan"))



def offspring(model: FitnessModel, pop: np.ndarray, fit: Fitness, cost: np.ndarray, n_off: int,
              ach, rate: float, config: GAConfig, *, rng: np.random.Generator
              ) -> tuple[np.ndarray, np.ndarray, np.ndarray, int]:
    """One generation's ``n_off`` children of parents drawn by rank on
    ``cost`` (single-point crossover, the first-agent fix, mutation, and with
    ``ach`` the informed repairs), shared by :func:`evolve` and the Pareto
    loop so that both vary a population alike.  Returns the children, their
    parent rows, which children differ from their parent, and the kernel
    evaluations spent."""
    enc = model.encoding
    ma, pa = selection.sel_parent_groups(cost, (n_off + 1) // 2, rng=rng)
    c1, c2 = crossover.cx_one_point(pop[ma], pop[pa], rng=rng, rate=config.crossover_rate)
    parent = np.concatenate([ma, pa])[:n_off]
    children = crossover.fix_first_agent(np.concatenate([c1, c2])[:n_off], enc.n_agents)
    children = _mutate(children, enc, rate, config, rng=rng)
    evals = 0
    if ach is not None:
        rep = np.nonzero(rng.random(n_off) < config.informed_rate)[0]
        if len(rep):
            src = parent[rep]
            sub, evals = _informed(model, pop[src], fit.take(src), ach, config.repair_steps,
                                   rng=rng, balance=config.balance_rate)
            children = _pad_to(children, sub.shape[1])
            children[rep] = _pad_to(sub, children.shape[1])
    changed = np.any(children != _pad_to(pop[parent], children.shape[1]), axis=1)
    return children, parent, changed, evals

def _evaluated_seeds(model: FitnessModel, seeds, width: int, config: GAConfig, informed: bool,
                     *, rng: np.random.Generator) -> tuple[np.ndarray, Fitness]:
    """A warm start's seeds as rows ``width`` inactive genes wide, and their
    fitness, evaluated before the rest of the population is built so that a
    valid one is told at once; their repairs
    (:func:`planner.ga.seeds.repairs`) join them only when the seeds
    themselves are not enough."""

    task = model.task
    rows = [seed_chromosome(task, model.encoding, s) for s in seeds]
    chroms = [r[1] for r in rows]
    seeded = seed_rows(chroms, width)
    sfit = evaluate(model, seeded)
    if informed and not (config.stop_when_feasible and bool(sfit.feasible.any())):
        chroms += repairs(model, rows, rng=rng)
        seeded = seed_rows(chroms, width)
        sfit = evaluate(model, seeded)
    return seeded, sfit


def evolve(task: GroundTask, config: GAConfig = GAConfig(), *, rng: np.random.Generator,
           callback: Callable[[int, GenerationStats], None] | None = None,
           should_stop: Callable[[], bool] | None = None,
           model: FitnessModel | None = None,
           clock: Callable[[], float] = time.perf_counter,
           on_improvement: Callable[[Improvement], None] | None = None,
           seeds: "Sequence[Sequence[tuple[str, tuple[str, ...]]]] | None" = None
           ) -> EvolutionResult:
    """Search a plan for ``task`` with the genetic algorithm of the paper.

    Parameters
    ----------
    task: the grounded task (:func:`planner.grounding.ground`).
    config: every parameter, see :class:`GAConfig`.
    rng: the only source of randomness; the same seed gives the same result.
    callback: called as ``callback(generation, stats)`` after every
        generation (0 = the initial population), e.g. for a progress bar;
        once more with ``stats.phase == PHASE_POLISH`` when the final
        polish starts.
    should_stop: polled once a generation; True ends the run
        ("interrupted").  Ctrl-C (KeyboardInterrupt) does the same and
        returns the best found so far.
    model: a prepared :class:`FitnessModel` to reuse across runs.
    clock: seconds, for ``time_limit`` and the reported times (a test
        passes a fake one).  The time limit is a wall for the whole call:
        the polish, memetic and final, stops at it with the best so far.
    on_improvement: called with an :class:`Improvement` whenever the best
        feasible individual gets strictly cheaper (after the generation
        that found it, before ``callback``; and after each start of the
        final polish that finds a cheaper plan).
    seeds: plans to start from (a warm start: a re-plan seeds the old plan's
        remaining steps), each a sequence of ``(name, args)`` steps.  They
        and their repairs (:func:`planner.ga.seeds.repairs`) are evaluated
        first, the best valid one told to ``on_improvement`` at once; with
        ``stop_when_feasible`` and a valid one, the run ends there, else they
        enter the first population (:mod:`planner.ga.seeds`).

    Returns
    -------
    EvolutionResult: the best individual, its applied steps and fitness.
    :func:`planner.api.solve` schedules and validates them; check
    ``feasible`` before using the steps on their own.

    Raises
    ------
    GroundingError: for tasks the fitness cannot represent (an action whose
        conditional effects need too many variants) or an agent type
        without objects.
    """
    t0 = clock()
    out_of_time = None if config.time_limit is None else (
        lambda: clock() - t0 >= config.time_limit)
    model = model if model is not None else prepare(task, config)
    task = model.task  # conditional effects split into variants: the indices refer to it
    enc = model.encoding
    P, E, K = config.population, config.elite, config.inactive_genes
    informed = config.operators == "informed"
    ach = mutation.build_achievers(model.compiled, task.goal,
                                   task if model.ext is not None else None) if informed else None
    warmup.start(model, ach, mutation.mut_insert_achiever)  # a cold numba cache: two cores
    elapsed = lambda: clock() - t0  # noqa: E731
    evals = 0
    told = np.inf
    seeded = None
    if seeds:
        seeded, sfit = _evaluated_seeds(model, seeds, K, config, informed, rng=rng)
        evals += len(seeded)
        told = _tell(on_improvement, model, _best_feasible(seeded, sfit, None), told, 0, elapsed)
    if seeded is not None and config.stop_when_feasible and bool(sfit.feasible.any()):
        ok = np.nonzero(sfit.feasible)[0]   # enough: the rest of the population is never built
        pop, fit = seeded[ok], sfit.take(ok)
    else:
        pop = init_population(model, config, P, _initial_length(task, enc, config), K, rng=rng,
                              seeds=None if seeded is None else list(seeded))
        pop, _ = resize(pop, K)
        fit = evaluate(model, pop)
        evals += P
    memo: dict = {}            # where the polishes' climbs end (local.polish), for the run
    b = int(np.argmin(fit.cost))
    best_row, best_fit = pop[b].copy(), fit.take(np.array([b]))
    best_cost = float(fit.cost[b])
    feas = _best_feasible(pop, fit, None)
    polished_cost = np.inf
    history = [_stats(0, fit, best_cost, evals, clock() - t0, feas)]
    told = _tell(on_improvement, model, feas, told, 0, elapsed)
    if callback is not None:
        callback(0, history[-1])
    since = 0
    gen = 0
    stop = STOP_GENERATIONS
    reserve = 0.0              # seconds the last epoch's polish took (kept for the final one)
    epoch_cost = np.inf        # the cost the last epoch's polish reached
    n_off = P - E
    pairs = (n_off + 1) // 2
    try:
        while True:
            if config.target_cost is not None and best_cost <= config.target_cost:
                stop = STOP_TARGET
                break
            if config.stop_when_feasible and bool(best_fit.feasible[0]):
                stop = STOP_FEASIBLE
                break
            if config.patience is not None and since >= config.patience:
                stop = STOP_PATIENCE
                break
            if out_of_time is not None and out_of_time():
                stop = STOP_TIME
                break
            if should_stop is not None and should_stop():
                stop = STOP_INTERRUPTED
                break
            if gen >= config.generations:
                if not _extends(config, feas is not None, clock() - t0, reserve):
                    stop = (STOP_GENERATIONS if gen == config.generations else
                            STOP_FEASIBLE if config.extend == "plan" else STOP_TIME)
                    break
                if gen % config.generations == 0 and feas is not None:
                    t_epoch = clock()
                    pop, fit, epoch_cost, n_eval = _next_epoch(model, pop, fit, feas, task, config,
                                                               rng=rng, out_of_time=out_of_time,
                                                               memo=memo)
                    evals += n_eval
                    reserve = clock() - t_epoch
                    polished_cost = min(polished_cost, epoch_cost)
                    feas = _best_feasible(pop, fit, feas)
                    since = 0
            gen += 1
            rate = config.mutation_rate((gen - 1) % max(config.generations, 1))
            elite = selection.sel_elite(fit.cost, E)
            children, parent, changed, n_eval = offspring(model, pop, fit, fit.cost, n_off, ach,
                                                          rate, config, rng=rng)
            evals += n_eval
            new = np.concatenate([_pad_to(pop[elite], children.shape[1]), children])
            base = fit.take(np.concatenate([elite, parent]))
            dirty = np.concatenate([np.zeros(E, dtype=bool), changed])
            new, moved = resize(new, K)
            if moved:
                dirty[:] = True
            rows = np.nonzero(dirty)[0]
            pop = np.ascontiguousarray(new, dtype=np.int32)
            fit = evaluate(model, pop, rows, base)
            evals += len(rows)
            feas = _best_feasible(pop, fit, feas)
            if (config.polish_every and feas is not None and gen % config.polish_every == 0
                    and feas[1].cost[0] < polished_cost - 1e-12):
                pop, fit, n_eval = _polish_into(model, pop, fit, feas[0], rng=rng,
                                                out_of_time=out_of_time, memo=memo)
                evals += n_eval
                feas = _best_feasible(pop, fit, feas)
                polished_cost = float(feas[1].cost[0])
            b = int(np.argmin(fit.cost))
            if fit.cost[b] < best_cost - 1e-12:
                best_cost = float(fit.cost[b])
                best_row, best_fit = pop[b].copy(), fit.take(np.array([b]))
                since = 0
            else:
                since += 1
            if (config.restart_after is not None and since and since % config.restart_after == 0
                    and not bool(best_fit.feasible[0])):
                pop, fit = _restart(model, pop, fit, task, config, rng=rng)
                evals += P - E
            history.append(_stats(gen, fit, best_cost, evals, clock() - t0, feas))
            told = _tell(on_improvement, model, feas, told, gen, elapsed)
            if callback is not None:
                callback(gen, history[-1])
    except KeyboardInterrupt:
        stop = STOP_INTERRUPTED
        log.info("interrupted at generation %d", gen)
    if feas is not None and not bool(best_fit.feasible[0]):
        best_row, best_fit = feas      # never trade a valid plan for a cheaper invalid one
    search_end = clock()
    polished = False
    allowance, polish_evals = None, 0
    if (feas is not None and config.polish and stop != STOP_INTERRUPTED
            and float(feas[1].cost[0]) < epoch_cost - 1e-12):   # else polished already
        if float(feas[1].cost[0]) <= float(best_fit.cost[0]):
            best_row, best_fit = feas
        # a bound in individuals, as the generations' work is counted: the
        # same seed still gives the same plan on any machine, and a run of
        # few generations gets a short polish rather than an unbounded one
        allowance = None if config.polish_share is None else max(1, int(config.polish_share
                                                                         * evals))
        try:
            on_spend = None
            if callback is not None:
                start = replace(history[-1], phase=PHASE_POLISH, polish_budget=allowance)
                callback(gen, start)
                on_spend = _polish_ticker(callback, gen, start)
            tell = None if on_improvement is None else (
                lambda row, f: _tell(on_improvement, model, (row, f), told, gen, elapsed))
            best_row, best_fit, polish_evals = _final_polish(
                model, pop, fit, best_row, best_fit, config, rng=rng, out_of_time=out_of_time,
                tell=tell, memo=memo, allowance=allowance, on_spend=on_spend)
            evals += polish_evals
            polished = True
        except KeyboardInterrupt:
            stop = STOP_INTERRUPTED
            log.info("interrupted before the final polish")
    if polished and out_of_time is not None and out_of_time():
        stop = STOP_TIME        # the polish was cut at the wall
    polish_end = clock()
    result = _result(task, model, best_row, best_fit, history, gen, evals, t0, stop)
    return replace(result, seconds=clock() - t0, search_seconds=search_end - t0,
                   polish_seconds=polish_end - search_end, polish_evaluations=polish_evals,
                   polish_budget=allowance if polished else None)


def _polish_ticker(callback: Callable[[int, GenerationStats], None], gen: int,
                   start: GenerationStats) -> Callable[[int], None]:
    """The final polish's progress: ``callback`` told its individuals
    simulated at every hundredth of its budget (of every 10 000 when it
    has none), not at every neighbourhood chunk."""
    step = max(1, (start.polish_budget or 1_000_000) // 100)
    last = [0]

    def tick(spent: int) -> None:
        if spent - last[0] >= step:
            last[0] = spent
            callback(gen, replace(start, polish_evaluations=spent))
    return tick


def _final_polish(model: FitnessModel, pop: np.ndarray, fit: Fitness, best_row: np.ndarray,
                  best_fit: Fitness, config: GAConfig, *, rng: np.random.Generator,
                  out_of_time: Callable[[], bool] | None,
                  tell: Callable[[np.ndarray, Fitness], float] | None = None,
                  memo: dict | None = None, allowance: int | None = None,
                  on_spend: Callable[[int], None] | None = None
                  ) -> tuple[np.ndarray, Fitness, int]:
    """Polish the best individual thoroughly (local.STRUCTURAL, local.LONG)
    and up to ``polish_starts - 1`` other distinct feasible ones of the last
    population briefly (their local optima may assign the tasks
    differently); the cheapest result, and the individuals simulated.  The
    best's polish result is kept even when it is not cheaper (it is the
    same plan, compacted).  ``tell`` is called with each cheaper feasible
    result but the last start's (the anytime hook).  ``allowance``: the
    individuals all the starts may simulate together (None: unbounded);
    ``on_spend`` is told the running count."""
    evals = 0
    rows = [best_row] + _distinct_feasible(pop, fit, config.polish_starts - 1)
    for k, row in enumerate(rows):
        if out_of_time is not None and out_of_time():
            break
        if allowance is not None and evals >= allowance:
            break
        best = row is best_row
        spend = None if on_spend is None else (lambda n, base=evals: on_spend(base + n))
        x, fx, n_eval = local.polish(model, row, rng=rng,
                                     moves=local.STRUCTURAL if best else local.STANDARD,
                                     budget=local.LONG if best else local.SHORT,
                                     out_of_time=out_of_time, memo=memo,
                                     allowance=None if allowance is None else allowance - evals,
                                     on_spend=spend)
        evals += n_eval
        if best or (bool(fx.feasible[0])
                    and float(fx.cost[0]) < float(best_fit.cost[0]) - 1e-12):
            best_row, best_fit = x, fx
            if tell is not None and bool(fx.feasible[0]) and k < len(rows) - 1:
                tell(x, fx)     # (the last start's result is the run's answer anyway)
    return best_row, best_fit, evals


def _best_feasible(pop: np.ndarray, fit: Fitness,
                   known: tuple[np.ndarray, Fitness] | None
                   ) -> tuple[np.ndarray, Fitness] | None:
    """The cheapest feasible individual seen so far (row, one-row fitness),
    kept apart from the cheapest overall: an interrupted run, or one whose
    penalties were outweighed, still returns the best valid plan."""
    ok = np.nonzero(fit.feasible)[0]
    if len(ok) == 0:
        return known
    b = int(ok[np.argmin(fit.cost[ok])])
    if known is not None and float(known[1].cost[0]) <= float(fit.cost[b]):
        return known
    return pop[b].copy(), fit.take(np.array([b]))


def _distinct_feasible(pop: np.ndarray, fit: Fitness, k: int) -> list[np.ndarray]:
    """Up to ``k`` feasible rows of distinct plans (by their active genes),
    cheapest first: other starting points for the final polish, which may
    reach other local optima (another assignment of tasks to agents)."""
    out: list[np.ndarray] = []
    seen: set[bytes] = set()
    for i in np.argsort(fit.cost, kind="stable").tolist():
        if len(out) >= k or not fit.feasible[i]:
            break
        key = pop[i][pop[i] > 0].tobytes()
        if key not in seen:
            seen.add(key)
            out.append(pop[i].copy())
    return out


def _polish_into(model: FitnessModel, pop: np.ndarray, fit: Fitness, row: np.ndarray, *,
                 rng: np.random.Generator, out_of_time: Callable[[], bool] | None,
                 memo: dict | None = None) -> tuple[np.ndarray, Fitness, int]:
    """Polish ``row`` (:func:`planner.ga.local.polish`) and put the result
    in the place of the worst individual (a memetic step: the population
    goes on from the local optimum)."""
    x, fx, n_eval = local.polish(model, row, rng=rng, out_of_time=out_of_time, memo=memo)
    return (*_insert(pop, fit, x, fx), n_eval)


def _insert(pop: np.ndarray, fit: Fitness, x: np.ndarray, fx: Fitness
            ) -> tuple[np.ndarray, Fitness]:
    """``x`` (fitness ``fx``) in the place of the worst individual (the
    population widened if ``x`` is longer)."""
    w = int(np.argmax(fit.cost))
    new = _pad_to(pop, len(x)).copy()
    new[w] = 0
    new[w, :len(x)] = x[:new.shape[1]]
    idx = np.arange(len(pop))
    out = fit.take(idx)
    for f in FIELDS:
        getattr(out, f)[w] = getattr(fx, f)[0]
    return new, out


def _extends(config: GAConfig, planned: bool, elapsed: float, reserve: float) -> bool:
    """Does the search go on past ``config.generations``?  Only with a time
    limit (``config.extend``): while no valid plan is found, or ("limit")
    also with one, as long as the time left exceeds ``reserve`` (what the
    last epoch's polish took: the final polish needs as much)."""
    if config.time_limit is None or config.extend == "none" or config.generations == 0:
        return False
    if planned and config.extend == "plan":
        return False
    return elapsed + (reserve if planned else 0.0) < config.time_limit


def _next_epoch(model: FitnessModel, pop: np.ndarray, fit: Fitness,
                feas: tuple[np.ndarray, Fitness], task: GroundTask, config: GAConfig, *,
                rng: np.random.Generator, out_of_time: Callable[[], bool] | None,
                memo: dict | None = None) -> tuple[np.ndarray, Fitness, float, int]:
    """The start of another ``generations`` past the planned ones with a
    valid plan and time left (:func:`_extends`): the best is polished as at
    the end (:func:`_final_polish`) and the population restarts from the
    elite, which holds it, and fresh chromosomes (restarts seeded with the
    best, as LPG-td's).  The new population, its fitness, the polished cost
    (inf: not polished) and the individuals simulated.  (Without a plan the
    search just goes on: ``restart_after`` already redraws a stuck
    population, and a restart every epoch measured worse, docs/tuning.md.)"""
    evals, cost = 0, np.inf
    if config.polish:
        x, fx, evals = _final_polish(model, pop, fit, feas[0], feas[1], config, rng=rng,
                                     out_of_time=out_of_time, memo=memo)
        pop, fit = _insert(pop, fit, x, fx)
        cost = float(fx.cost[0])
    pop, fit = _restart(model, pop, fit, task, config, rng=rng)
    return pop, fit, cost, evals + config.population - config.elite


def _restart(model: FitnessModel, pop: np.ndarray, fit: Fitness, task: GroundTask,
             config: GAConfig, *, rng: np.random.Generator) -> tuple[np.ndarray, Fitness]:
    """Keep the elite, draw the rest anew (a population stuck without a
    feasible plan has lost the diversity to find one)."""
    enc = model.encoding
    E = config.elite
    elite = selection.sel_elite(fit.cost, E)
    fresh = init_random(enc, config.population - E, _initial_length(task, enc, config),
                        config.inactive_genes, rng=rng, agent_gene_rate=config.agent_gene_rate)
    width = max(fresh.shape[1], pop.shape[1])
    new = np.ascontiguousarray(np.concatenate([_pad_to(pop[elite], width), _pad_to(fresh, width)]),
                               dtype=np.int32)
    base = fit.take(np.concatenate([elite, np.zeros(len(fresh), dtype=np.int64)]))
    rows = np.arange(E, len(new))
    return new, evaluate(model, new, rows, base)


def _applied(model: FitnessModel, chrom: np.ndarray) -> tuple[tuple[int, ...], tuple[int, ...]]:
    """The applied steps of ``chrom``: the readable oracle's, or the kernel's
    for a PDDL 2.2 task (:func:`planner.ga.fitness.applied_steps`)."""
    if model.ext is not None:
        return applied_steps(model, chrom)
    sim = simulate(model.task, model.encoding, chrom)
    return sim.actions, sim.agents


def _result(task: GroundTask, model: FitnessModel, row: np.ndarray, fit: Fitness,
            history: list[GenerationStats], gen: int, evals: int, t0: float,
            stop: str) -> EvolutionResult:
    enc = model.encoding
    active = np.nonzero(row > 0)[0]
    chrom = row[:int(active[-1]) + 1].copy() if len(active) else row[:0].copy()
    actions, agents = _applied(model, chrom)
    names = tuple(None if enc.implicit_agent else enc.agents[a] for a in agents)
    cfg = model.config
    feasible = bool(fit.feasible[0])
    award = cfg.award_feasible * feasible + cfg.award_agent * float(fit.counts[0, kernel.C_USEFUL])
    counts = {n: int(v) for n, v in zip(COUNT_NAMES, fit.counts[0].tolist())}
    log.info("GA stopped (%s) after %d generations: cost %.3f, feasible %s", stop, gen,
             float(fit.cost[0]), feasible)
    return EvolutionResult(
        chromosome=chrom, task=task, actions=actions, agents=agents, step_agents=names,
        cost=float(fit.cost[0]), penalty=float(fit.penalty[0]), award=award, feasible=feasible,
        makespan=float(fit.makespan[0]), energy=float(fit.energy[0]), counts=counts,
        objective=model.objective, agent_names=enc.agents, history=tuple(history), generations=gen, evaluations=evals,
        seconds=time.perf_counter() - t0, stop_reason=stop)
