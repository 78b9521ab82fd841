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
        [with a plan and `basin_after` generations without a cheaper best:
         the basin ends as a run ends (its best polished) and a new first
         population starts another, the best kept aside]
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
one (docs/tuning.md#polish_share-default-3-the-final-polishs-bound-in-work).

Stopping criteria: the number of generations (the paper's), a target cost,
no improvement for ``patience`` generations, a time limit, the first
feasible plan, ``should_stop()`` or Ctrl-C (both "interrupted").  The time
limit is a wall for the whole call: the polish checks it between climb
rounds, kicks and starts, and returns the best it has.

With a time limit the generations are not the bound (``extend``, see
:func:`planner.ga.search.state.extends`): a run without a valid plan goes on until it finds one
(``restart_after`` redraws a stuck population), and one with a plan goes
on in epochs of ``generations``, each starting with the best polished as at
the end and the population restarted from it (:func:`_next_epoch`), until
the time left is what the last such polish took.

The loop's variables are a :class:`~planner.ga.search.state.SearchState`,
its stopping criteria :func:`~planner.ga.search.state.stop_reason`, each
generation :func:`~planner.ga.search.step.generation_step` (shared with the
Pareto loop) with the operators of a
:class:`~planner.ga.search.toolbox.Toolbox`; this module adds the memetic
polish, restarts, epochs, the final polish and the result.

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
from planner.ga.heuristics.seeds import repairs, seed_chromosome, seed_rows
from planner.ga.search import achievers, local, mutation, selection
from planner.ga.search.init import FirstPlan, init_population, rows_stop
from planner.ga.search.state import (PHASE_POLISH, PHASE_SEARCH, STOP_FEASIBLE,  # noqa: F401
                                     STOP_GENERATIONS, STOP_INTERRUPTED, STOP_PATIENCE,
                                     STOP_PHRASES, STOP_TARGET, STOP_TIME,
                                     Feasible, GenerationStats, SearchState, StopReason, StopRules,
                                     best_feasible, extends, stop_reason)
from planner.ga.search.step import (Breeding, distinct_feasible,  # noqa: F401
                                    generation_step, initial_length, insert, offspring,
                                    resize, restart, stats)
from planner.ga.search.toolbox import TOOLBOX, Toolbox
from planner.ga.sim import kernel, warmup
from planner.ga.sim.fitness import (COUNT_NAMES, Fitness, FitnessModel, TimedSteps, evaluate,
                                    prepare, steps_of)
from planner.grounding.task import GroundTask

log = logging.getLogger(__name__)

#: the names this module has always offered (the stop reasons, the history
#: line, the population helpers), now defined in state.py and step.py
__all__ = ["EvolutionResult", "GenerationStats", "Improvement", "PHASE_POLISH", "PHASE_SEARCH",
           "STOP_FEASIBLE", "STOP_GENERATIONS", "STOP_INTERRUPTED", "STOP_PATIENCE",
           "STOP_PHRASES", "STOP_TARGET", "STOP_TIME", "StopReason", "evolve", "offspring",
           "resize"]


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

    def steps(self) -> tuple[TimedSteps, tuple[str | None, ...]]:
        """Its applied steps (with their times in a durative task) and the
        name of each one's agent (None when the agents are implicit), as
        :class:`EvolutionResult` gives them."""
        enc = self.model.encoding
        steps = steps_of(self.model, self.chromosome)
        return steps, tuple(None if enc.implicit_agent else enc.agents[a] for a in steps.agents)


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
        (the order the walk started them); agents: the agent index of each;
        step_agents: the agent name of each (None when the agents are
        implicit), what a scheduled plan step records; start, duration:
        each step's times in the snap walk of a durative task (the written
        plan's), None for an instantaneous task.
    cost: its fitness (eq. 5); penalty: its hard penalties; award: awards.
    feasible: all penalties 0, i.e. the decoded plan is valid.
    makespan: the fitness's makespan (the snap walk's; for an
        instantaneous task the ordered rule's);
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
    start: tuple[float, ...] | None = None
    duration: tuple[float, ...] | None = None

    @property
    def stop_phrase(self) -> str:
        """Why the run stopped, in words ("generation limit")."""
        return STOP_PHRASES.get(self.stop_reason, self.stop_reason)

    @property
    def polish_limited(self) -> bool:
        """Did the final polish stop at its budget (rather than at a local
        optimum, its counts or the time limit)?"""
        return self.polish_budget is not None and self.polish_evaluations >= self.polish_budget


@dataclass(frozen=True, eq=False)
class _Run:
    """What one :func:`evolve` call fixes at its start: the model, the
    configuration, the informed operators' tables (None: the paper's
    operators), the clock and its start, the time wall, the caller's hooks
    and the operators by role."""

    model: FitnessModel
    config: GAConfig
    ach: achievers.Achievers | None
    clock: Callable[[], float]
    t0: float
    out_of_time: Callable[[], bool] | None
    callback: Callable[[int, GenerationStats], None] | None
    should_stop: Callable[[], bool] | None
    on_improvement: Callable[[Improvement], None] | None
    toolbox: Toolbox
    first: FirstPlan | None = None

    def elapsed(self) -> float:
        return self.clock() - self.t0

    def record(self, state: SearchState) -> None:
        """The generation's history line; the anytime hook told a cheaper
        feasible individual; the callback told the line."""
        state.history.append(stats(state.gen, state.fit, state.best_cost, state.evals,
                                   self.clock() - self.t0, state.feas))
        state.told = _tell(self.on_improvement, self.model, state.feas, state.told, state.gen,
                           self.elapsed)
        if self.callback is not None:
            self.callback(state.gen, state.history[-1])


def _evaluated_seeds(model: FitnessModel, seeds, width: int, config: GAConfig, informed: bool,
                     *, rng: np.random.Generator) -> tuple[np.ndarray, Fitness]:
    """A warm start's seeds as rows ``width`` inactive genes wide, and their
    fitness, evaluated before the rest of the population is built so that a
    valid one is told at once; their repairs
    (:func:`planner.ga.heuristics.seeds.repairs`) join them only when the seeds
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
           seeds: "Sequence[Sequence[tuple[str, tuple[str, ...]]]] | None" = None,
           toolbox: Toolbox = TOOLBOX) -> EvolutionResult:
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
        and their repairs (:func:`planner.ga.heuristics.seeds.repairs`) are evaluated
        first, the best valid one told to ``on_improvement`` at once; with
        ``stop_when_feasible`` and a valid one, the run ends there, else they
        enter the first population (:mod:`planner.ga.heuristics.seeds`).
    toolbox: the variation operators by role
        (:mod:`planner.ga.search.toolbox`; the paper's by default).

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
    ach = achievers.achievers_of(model) if config.operators == "informed" else None
    warmup.start(model, ach, mutation.warm_insert_achiever)  # a cold numba cache: two cores
    run = _Run(model, config, ach, clock, t0, out_of_time, callback, should_stop,
               on_improvement, toolbox, FirstPlan.of(model, config, clock, t0))
    state = _first_state(run, seeds, rng=rng)
    stop = _generations(run, state, rng=rng)
    return _finish(run, state, stop, rng=rng)


def _first_state(run: _Run, seeds, *, rng: np.random.Generator) -> SearchState:
    """The first population (a warm start's seeds first), evaluated, told
    and recorded as generation 0."""
    model, config = run.model, run.config
    P, K = config.population, config.inactive_genes
    evals, told, seeded = 0, np.inf, None
    if seeds:
        seeded, sfit = _evaluated_seeds(model, seeds, K, config, run.ach is not None, rng=rng)
        evals += len(seeded)
        told = _tell(run.on_improvement, model, best_feasible(seeded, sfit, None), told, 0,
                     run.elapsed)
    if seeded is not None and config.stop_when_feasible and bool(sfit.feasible.any()):
        ok = np.nonzero(sfit.feasible)[0]   # enough: the rest of the population is never built
        pop, fit = seeded[ok], sfit.take(ok)
    else:
        pop, fit = _fresh(model, config, rng=rng, seeds=None if seeded is None else list(seeded),
                          keep=run.first.adopt if run.first is not None else None,
                          stop=None if config.time_limit is None else rows_stop(run.elapsed))
        evals += P
    state = SearchState.start(pop, fit, evals, told)
    run.record(state)
    return state


def _generations(run: _Run, state: SearchState, *, rng: np.random.Generator) -> StopReason:
    """Generations until a stopping criterion (:func:`stop_reason`), an
    epoch starting every ``generations`` past the planned ones with a plan
    (:func:`_next_epoch`); Ctrl-C ends them with the state so far."""
    config = run.config
    rules = StopRules.of(config, out_of_time=run.out_of_time, should_stop=run.should_stop,
                         extends=lambda s: extends(config, s.feas is not None, run.elapsed(),
                                                   s.reserve))
    breeding = Breeding(elite=lambda s: selection.sel_elite(s.fit.cost, config.elite),
                        rank=lambda s: s.fit.cost, ach=run.ach, toolbox=run.toolbox)
    try:
        while (stop := stop_reason(state, rules)) is None:
            if (state.gen >= config.generations and state.gen % config.generations == 0
                    and state.feas is not None):
                _next_epoch(run, state, rng=rng)
            _generation(run, state, breeding, rng=rng)
        return stop
    except KeyboardInterrupt:
        log.info("interrupted at generation %d", state.gen)
        return STOP_INTERRUPTED


def _generation(run: _Run, state: SearchState, breeding: Breeding, *,
                rng: np.random.Generator) -> None:
    """One generation of :func:`evolve`: the shared step, every
    ``polish_every`` generations the memetic polish of a cheaper best
    feasible, the best kept, a restart of a population stuck without a
    plan, the history."""
    config = run.config
    generation_step(state, run.model, config, breeding, rng=rng)
    state.track_feasible()
    if state.feas is None and run.first is not None:
        # no plan yet: a slice of the first plan's search (deterministic;
        # the time limit stops it within the slice)
        found = run.first.step(state.pop, state.fit, config.inactive_genes, run.out_of_time)
        if found is not None:
            state.pop, state.fit = found
            state.evals += 1
            state.track_feasible()
    elif run.first is not None and not run.first.released:
        run.first.release()
    if (config.polish_every and state.feas is not None and state.gen % config.polish_every == 0
            and state.feas[1].cost[0] < state.polished_cost - 1e-12):
        state.pop, state.fit, n_eval = _polish_into(run.model, state.pop, state.fit,
                                                    state.feas[0], rng=rng,
                                                    out_of_time=run.out_of_time,
                                                    memo=state.memo)
        state.evals += n_eval
        state.track_feasible()
        state.polished_cost = float(state.feas[1].cost[0])
    state.track_best()
    if _basin_ends(run, state):
        _new_basin(run, state, rng=rng)
    if (config.restart_after is not None and state.since
            and state.since % config.restart_after == 0 and not bool(state.best_fit.feasible[0])):
        state.pop, state.fit = restart(run.model, state.pop, state.fit, config, rng=rng)
        state.evals += config.population - config.elite
    run.record(state)


def _fresh(model: FitnessModel, config: GAConfig, *, rng: np.random.Generator,
           seeds: list | None = None, soft: bool = True,
           keep: Callable | None = None,
           stop: Callable[[], bool] | None = None) -> tuple[np.ndarray, Fitness]:
    """A first population (:func:`init_population`, ``seeds`` in its first
    rows, ``soft``: with rows constructed for the goal preferences, ``keep``
    and ``stop``: the construction's), ``inactive_genes`` wide past its
    longest row, and its fitness."""
    K = config.inactive_genes
    pop = init_population(model, config, config.population,
                          initial_length(model.task, model.encoding, config), K, rng=rng,
                          seeds=seeds, soft=soft, keep=keep, stop=stop)
    pop, _ = resize(pop, K)
    return pop, evaluate(model, pop)


def _allowance(run: _Run, state: SearchState) -> int | None:
    """The individuals a polish that ends a basin (or the run) may simulate:
    ``polish_share`` times those the basin simulated (the run's, when it
    had one basin); None: no bound."""
    share = run.config.polish_share
    return None if share is None else max(1, int(share * (state.evals - state.basin_evals)))


def _teller(run: _Run, state: SearchState) -> Callable[[np.ndarray, Fitness], float] | None:
    """The polish's anytime hook: each cheaper feasible result told to
    ``on_improvement`` (None without one)."""
    if run.on_improvement is None:
        return None
    return lambda row, f: _tell(run.on_improvement, run.model, (row, f), state.told, state.gen,
                                run.elapsed)


def _basin_ends(run: _Run, state: SearchState) -> bool:
    """Has the search, with a plan, gone ``basin_after`` generations
    without a cheaper best, with room left for another basin (the planned
    generations, or a time limit that extends them)?"""
    after = run.config.basin_after
    if after is None or state.feas is None or state.since < after:
        return False
    if run.out_of_time is not None and run.out_of_time():
        return False
    left = run.config.generations - state.gen
    return left >= after or extends(run.config, True, run.elapsed(), state.reserve)


def _population_best(state: SearchState) -> Feasible | None:
    """The cheapest feasible individual of the population (the basin's,
    not the run's), None if it has none."""
    ok = np.nonzero(state.fit.feasible)[0]
    if len(ok) == 0:
        return None
    b = int(ok[np.argmin(state.fit.cost[ok])])
    return state.pop[b].copy(), state.fit.take(np.array([b]))


def _new_basin(run: _Run, state: SearchState, *, rng: np.random.Generator) -> None:
    """End the basin the population has settled in as a run ends (its best
    feasible individual and other distinct ones polished, :func:`_final_polish`,
    within ``polish_share`` times the basin's work; a cheaper result becomes
    the best) and start another from a new first population, without the
    best: the elite would pull the population back into the basin it left,
    and the polish, which finds most of a plan's improvements once the
    population has settled, finds different ones from another assignment
    of the tasks (docs/tuning.md#basin_after-default-150-restarts-that-leave-the-basin).
    The state is changed only once the new basin has started (Ctrl-C keeps
    the old one)."""
    config, model = run.config, run.model
    evals = 0
    best = state.feas
    start = _population_best(state)
    if start is not None and config.polish:
        x, fx, evals = _final_polish(run, state.pop, state.fit, start, rng=rng, memo=state.memo,
                                     tell=_teller(run, state), allowance=_allowance(run, state))
        if bool(fx.feasible[0]) and float(fx.cost[0]) < float(best[1].cost[0]) - 1e-12:
            best = (x, fx)
    # the goal preferences' constructions only in the first basin: they cost
    # seconds on a small task (tpp: 0.6 s each) and a new basin comes every
    # few hundred generations
    pop, fit = _fresh(model, config, rng=rng, soft=False)
    state.pop, state.fit, state.feas = pop, fit, best
    state.evals += evals + config.population
    state.basin_evals = state.evals
    state.since = 0
    if float(best[1].cost[0]) < state.best_cost - 1e-12:
        state.best_row, state.best_fit = best[0].copy(), best[1]
        state.best_cost = float(best[1].cost[0])
    state.epoch_cost = min(state.epoch_cost, float(best[1].cost[0]))
    state.told = _tell(run.on_improvement, model, best, state.told, state.gen, run.elapsed)
    state.track_feasible()


def _finish(run: _Run, state: SearchState, stop: StopReason, *,
            rng: np.random.Generator) -> EvolutionResult:
    """The best valid plan over a cheaper invalid one, the final polish
    (not when interrupted, nor when the last epoch polished it already;
    after a new basin, of the last basin's best, which ends as the others
    did; Ctrl-C during it keeps the best so far), the result."""
    if state.feas is not None and not bool(state.best_fit.feasible[0]):
        # never trade a valid plan for a cheaper invalid one
        state.best_row, state.best_fit = state.feas
    search_end = run.clock()
    polished = False
    allowance, polish_evals = None, 0
    feas = state.feas
    basin = _population_best(state) if state.basin_evals else None
    if (feas is not None and run.config.polish and stop != STOP_INTERRUPTED
            and (basin is not None
                 or float(feas[1].cost[0]) < state.epoch_cost - 1e-12)):   # else polished already
        if float(feas[1].cost[0]) <= float(state.best_fit.cost[0]):
            state.best_row, state.best_fit = feas
        # a bound in individuals, as the generations' work is counted: the
        # same seed still gives the same plan on any machine, and a run of
        # few generations gets a short polish rather than an unbounded one;
        # the last basin's work, as every basin's polish is bounded
        allowance = _allowance(run, state)
        try:
            on_spend = None
            if run.callback is not None:
                start = replace(state.history[-1], phase=PHASE_POLISH, polish_budget=allowance)
                run.callback(state.gen, start)
                on_spend = _polish_ticker(run.callback, state.gen, start)
            x, fx, polish_evals = _final_polish(
                run, state.pop, state.fit, basin or (state.best_row, state.best_fit), rng=rng,
                memo=state.memo, tell=_teller(run, state), allowance=allowance,
                on_spend=on_spend)
            if basin is None or float(fx.cost[0]) < float(state.best_fit.cost[0]) - 1e-12:
                state.best_row, state.best_fit = x, fx
            state.evals += polish_evals
            polished = True
        except KeyboardInterrupt:
            stop = STOP_INTERRUPTED
            log.info("interrupted before the final polish")
    if polished and run.out_of_time is not None and run.out_of_time():
        stop = STOP_TIME        # the polish was cut at the wall
    polish_end = run.clock()
    result = _result(run.model, state, run.t0, stop)
    return replace(result, seconds=run.clock() - run.t0, search_seconds=search_end - run.t0,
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


def _polish_into(model: FitnessModel, pop: np.ndarray, fit: Fitness, row: np.ndarray, *,
                 rng: np.random.Generator, out_of_time: Callable[[], bool] | None,
                 memo: dict | None = None) -> tuple[np.ndarray, Fitness, int]:
    """Polish ``row`` (:func:`planner.ga.search.local.polish`) and put the
    result in the place of the worst individual (a memetic step: the
    population goes on from the local optimum)."""
    x, fx, n_eval = local.polish(model, row, rng=rng, out_of_time=out_of_time, memo=memo)
    return (*insert(pop, fit, x, fx), n_eval)


def _next_epoch(run: _Run, state: SearchState, *, rng: np.random.Generator) -> None:
    """The start of another ``generations`` past the planned ones with a
    valid plan and time left (:func:`planner.ga.search.state.extends`): the
    best is polished as at the end (:func:`_final_polish`) and the
    population restarts from the elite, which holds it, and fresh
    chromosomes (restarts seeded with the best, as LPG-td's).  (Without a
    plan the search just goes on: ``restart_after`` already redraws a stuck
    population, and a restart every epoch measured worse, docs/tuning.md.)
    The state is changed only once the epoch has started (Ctrl-C keeps the
    old one)."""
    config, model = run.config, run.model
    t_epoch = run.clock()
    pop, fit, feas = state.pop, state.fit, state.feas
    evals, cost = 0, np.inf
    if config.polish:
        x, fx, evals = _final_polish(run, pop, fit, feas, rng=rng, memo=state.memo)
        pop, fit = insert(pop, fit, x, fx)
        cost = float(fx.cost[0])
    pop, fit = restart(model, pop, fit, config, rng=rng)
    state.pop, state.fit, state.epoch_cost = pop, fit, cost
    state.evals += evals + config.population - config.elite
    state.reserve = run.clock() - t_epoch
    state.polished_cost = min(state.polished_cost, cost)
    state.track_feasible()
    state.since = 0


def _final_polish(run: _Run, pop: np.ndarray, fit: Fitness, best: tuple[np.ndarray, Fitness], *,
                  rng: np.random.Generator, memo: dict | None = None,
                  tell: Callable[[np.ndarray, Fitness], float] | None = None,
                  allowance: int | None = None, on_spend: Callable[[int], None] | None = None
                  ) -> tuple[np.ndarray, Fitness, int]:
    """Polish the best individual (``best``: row, one-row fitness)
    thoroughly (local.STRUCTURAL, local.LONG) and up to ``polish_starts -
    1`` other distinct feasible ones of the last population ``pop``
    (fitness ``fit``) briefly (their local optima may assign the tasks
    differently); the cheapest result, and the individuals simulated.  The
    best's polish result is kept even when it is not cheaper (it is the
    same plan, compacted).  ``tell`` is called with each cheaper feasible
    result but the last start's (the anytime hook).  ``allowance``: the
    individuals all the starts may simulate together (None: unbounded);
    ``on_spend`` is told the running count.  The time wall is the run's."""
    best_row, best_fit = best
    out_of_time = run.out_of_time
    evals = 0
    rows = [best_row] + distinct_feasible(pop, fit, run.config.polish_starts - 1)
    for k, row in enumerate(rows):
        if out_of_time is not None and out_of_time():
            break
        if allowance is not None and evals >= allowance:
            break
        first = row is best[0]
        spend = None if on_spend is None else (lambda n, base=evals: on_spend(base + n))
        x, fx, n_eval = local.polish(run.model, row, rng=rng,
                                     moves=local.STRUCTURAL if first else local.STANDARD,
                                     budget=local.LONG if first else local.SHORT,
                                     out_of_time=out_of_time, memo=memo,
                                     allowance=None if allowance is None else allowance - evals,
                                     on_spend=spend)
        evals += n_eval
        if first or (bool(fx.feasible[0])
                     and float(fx.cost[0]) < float(best_fit.cost[0]) - 1e-12):
            best_row, best_fit = x, fx
            if tell is not None and bool(fx.feasible[0]) and k < len(rows) - 1:
                tell(x, fx)     # (the last start's result is the run's answer anyway)
    return best_row, best_fit, evals


def _result(model: FitnessModel, state: SearchState, t0: float, stop: StopReason
            ) -> EvolutionResult:
    """The result of a run that stopped (``stop``) in ``state``: its best
    individual, cut after the last active gene, decoded."""
    enc = model.encoding
    row, fit, gen = state.best_row, state.best_fit, state.gen
    active = np.nonzero(row != 0)[0]
    chrom = row[:int(active[-1]) + 1].copy() if len(active) else row[:0].copy()
    steps = steps_of(model, chrom)
    actions, agents = steps.actions, steps.agents
    names = tuple(None if enc.implicit_agent else enc.agents[a] for a in agents)
    cfg = model.config
    feasible = bool(fit.feasible[0])
    award = cfg.award_feasible * feasible + cfg.award_agent * float(fit.counts[0, kernel.C_USEFUL])
    counts = {n: int(v) for n, v in zip(COUNT_NAMES, fit.counts[0].tolist())}
    log.info("GA stopped (%s) after %d generations: cost %.3f, feasible %s", stop, gen,
             float(fit.cost[0]), feasible)
    return EvolutionResult(
        chromosome=chrom, task=model.task, actions=actions, agents=agents, step_agents=names,
        cost=float(fit.cost[0]), penalty=float(fit.penalty[0]), award=award, feasible=feasible,
        makespan=float(fit.makespan[0]), energy=float(fit.energy[0]), counts=counts,
        objective=model.objective, agent_names=enc.agents, history=tuple(state.history),
        generations=gen, evaluations=state.evals, seconds=time.perf_counter() - t0,
        stop_reason=stop, start=steps.start, duration=steps.duration)
