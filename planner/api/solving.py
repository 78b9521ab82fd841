"""The Python API: thin functions over the layers, for scripts and notebooks.

>>> from planner import api
>>> loaded = api.load("domains/blocksworld.pddl", "problems/blocksworld/p01.pddl")
>>> loaded.task.num_actions > 0
True

Everything here raises :class:`planner.errors.PlannerError` subclasses for
bad input; the command line turns those into ``file:line:col`` messages and
exit status 2.
"""

from __future__ import annotations

import dataclasses
import time
from dataclasses import dataclass
from pathlib import Path
from typing import TYPE_CHECKING, Callable

import numpy as np

from planner.api.anytime import PlanImprovement, Reporter, by_metric
from planner.errors import PlannerWarning, UnsupportedRequirementError
from planner.grounding import GroundingLimits, GroundTask, diagnose_instance, ground
from planner.grounding.conditional import TooManyVariants
from planner.grounding.diagnose import grounding_warnings, unsolvable_reason
from planner.pddl import load as load_model
from planner.pddl.model import Domain, Problem
from planner.plans.plan import Plan
from planner.plans.planfile import read_plan
from planner.plans.schedule import schedule, timed_plan
from planner.plans.validate import ValidationResult, validate
from planner.tolerance import VAL_TOLERANCE

if TYPE_CHECKING:
    from planner.ga import EvolutionResult, GAConfig


@dataclass(frozen=True)
class Loaded:
    """A parsed and grounded pair of files.

    ``warnings`` are what the files do that is accepted but doubtful (from
    the checks of the domain and the problem, then from grounding), each
    with its position; ``unsolvable`` says why no plan can exist when the
    grounding already shows it (a goal atom unreachable even ignoring
    deletes), else None.  The library never prints them.  ``tolerance``:
    what :meth:`validate` judges at unless told (VAL's; :func:`solve`
    lowers it to a smaller ``GAConfig.epsilon``, whose plans separate their
    happenings by less).
    """

    domain: Domain
    problem: Problem
    task: GroundTask
    warnings: tuple[PlannerWarning, ...] = ()
    unsolvable: str | None = None
    tolerance: float = VAL_TOLERANCE

    def diagnose(self, name: str, args: tuple[str, ...]) -> str:
        """Why the step ``(name args)`` can never be applied (for explanations)."""
        return diagnose_instance(self.domain, self.problem, self.task, name, args)

    def validate(self, plan: Plan, *, tolerance: float | None = None) -> ValidationResult:
        """Check ``plan`` with the project's validator (at ``self.tolerance``
        unless ``tolerance`` is given)."""
        return validate(self.task, plan, diagnose=self.diagnose,
                        tolerance=self.tolerance if tolerance is None else tolerance)


def load(domain_path: str | Path, problem_path: str | Path,
         limits: GroundingLimits | None = None) -> Loaded:
    """Parse, check and ground a domain and problem file."""
    domain, problem = load_model(domain_path, problem_path)
    return load_models(domain, problem, limits)


def load_models(domain: Domain, problem: Problem,
                limits: GroundingLimits | None = None, *,
                task: GroundTask | None = None) -> Loaded:
    """Ground an already parsed (and checked) domain and problem; ``task``:
    the problem grounded already (incrementally, by a re-plan), as
    :func:`~planner.grounding.ground` would have grounded it."""
    if task is None:
        task = ground(domain, problem, limits)
    warnings = domain.warnings + problem.warnings + grounding_warnings(domain, problem, task)
    return Loaded(domain, problem, task, warnings,
                  unsolvable_reason(task, domain, problem))


def search_support(loaded: Loaded) -> UnsupportedRequirementError | None:
    """Why the genetic search cannot run on ``loaded``, or None.

    PDDL 2.2 timed initial literals and derived predicates are searched
    (:mod:`planner.ga.sim.kernel22`), with two exceptions refused with their
    position: timed literals in a domain without durative actions (VAL runs
    step k of such a plan at time k + 1, a clock the search does not model)
    and derived rules with numeric conditions.
    """
    p, d = loaded.problem, loaded.domain
    task = loaded.task
    if p.timed_init and not task.durative:
        return UnsupportedRequirementError(
            "the genetic search supports timed initial literals only with durative actions",
            p.timed_init[0].span,
            hint="'planner validate', 'explain' and 'gantt' handle them")
    dr = task.derived
    if d.derived and dr is not None and len(dr) and bool(dr.numeric.any()):
        k = int(dr.rules[int(np.flatnonzero(dr.numeric)[0])].source)
        return UnsupportedRequirementError(
            "the genetic search does not support numeric conditions in derived rules",
            d.derived[k].span,
            hint="'planner validate', 'explain' and 'gantt' handle them")
    return None


def validate_files(domain_path: str | Path, problem_path: str | Path, plan_path: str | Path,
                   *, tolerance: float = VAL_TOLERANCE) -> ValidationResult:
    """Validate a plan file against a domain and problem file."""
    loaded = load(domain_path, problem_path)
    return loaded.validate(read_plan(plan_path), tolerance=tolerance)


class CheckedPlan:
    """What an answer with a ``scheduled`` plan and the validator's
    ``validation`` of it offers (:class:`SolveOutcome`,
    :class:`planner.api.replanning.ReplanOutcome`): ``plan`` is ``scheduled`` only
    when the validator accepted it."""

    scheduled: Plan
    validation: ValidationResult

    @property
    def solved(self) -> bool:
        return self.validation.valid

    @property
    def plan(self) -> Plan | None:
        return self.scheduled if self.validation.valid else None


@dataclass(frozen=True)
class SolveOutcome(CheckedPlan):
    """The genetic planner's answer, after the project's validator checked it.

    ``scheduled`` is the best individual's applied steps as a plan (temporal
    for a durative task, :func:`planner.plans.schedule.schedule`);
    ``validation`` is the verdict on it, so that a failure can be explained.
    ``plan`` is ``scheduled`` only when the validator accepted it: a plan
    that fails validation is never returned as a solution.
    ``improvements`` are the valid plans the run validated, each better
    than the one before (:meth:`planner.api.anytime.Reporter.better`), the
    answer last (empty unless the run was anytime or compared by metric);
    ``anytime_seconds`` the time their validation took.  ``answer`` is the
    improvement answered with when it is not the search's final plan (an
    earlier one better by the metric, or the final plan failed), else None.
    """

    evolution: "EvolutionResult"
    validation: ValidationResult
    seed: int
    scheduled: Plan
    improvements: tuple[PlanImprovement, ...] = ()
    anytime_seconds: float = 0.0
    answer: PlanImprovement | None = None

    @property
    def cost(self) -> float:
        """The fitness (eq. 5) of the plan answered."""
        return self.answer.cost if self.answer is not None else self.evolution.cost

    @property
    def energy(self) -> float:
        """The energy (eq. 3) of the plan answered."""
        return self.answer.energy if self.answer is not None else self.evolution.energy

    @property
    def first_plan_seconds(self) -> float | None:
        """When the first valid plan was found (anytime runs), else None."""
        return self.improvements[0].seconds if self.improvements else None



#: seconds a ``deadline`` keeps free after the search for the final
#: scheduling and validation (what they cost: docs/tuning.md#the-command-line-and-the-application-issue-22)
FINISH_RESERVE = 0.3


def solve(loaded: Loaded, config: "GAConfig | None" = None, *, seed: int = 0,
          callback=None, should_stop=None,
          on_plan: Callable[[PlanImprovement], None] | None = None,
          anytime: bool | None = None, deadline: float | None = None,
          started: float | None = None,
          seeds: "list[list[tuple[str, tuple[str, ...]]]] | None" = None) -> SolveOutcome:
    """Run the genetic planner on a loaded task, schedule its best individual
    and validate the plan.

    The same ``seed`` (with the same config) gives the same plan, anytime
    or not.  ``anytime`` (default: when ``on_plan`` is given) reports the
    valid plans as the search finds them: the search's improvements are
    scheduled and validated on the throttle of :mod:`planner.api.anytime`, and
    each valid one better than the last is recorded in
    ``outcome.improvements`` and passed to ``on_plan`` (the final plan too,
    when it is better).  When the search follows the problem's ``:metric``
    (:func:`planner.api.anytime.by_metric`) the answer is the best by that
    metric of every improvement and the final plan, validated (those the
    throttle skipped at the end, as far as a ``deadline`` allows), anytime
    or not; otherwise it is the search's final plan.  ``deadline``, a ``time.monotonic()`` instant: the
    search and its polish stop :data:`FINISH_RESERVE` seconds before it
    (``GAConfig.time_limit`` lowered to what is left), for the final
    scheduling and validation.  ``started`` (``time.monotonic()``, default
    now) is what the improvements' seconds count from.  ``seeds``: plans
    (``(name, args)`` steps) put into the first population, a warm start
    (:mod:`planner.ga.heuristics.seeds`; :func:`replan` seeds the old plan's rest).
    """
    from planner.ga import GAConfig, evolve  # loads numba and the kernels: not for load/validate

    started = time.monotonic() if started is None else started
    config = config if config is not None else GAConfig()
    if config.epsilon < loaded.tolerance:
        # happenings eps apart are distinct only to a validator at most that strict
        loaded = dataclasses.replace(loaded, tolerance=config.epsilon)
    refusal = search_support(loaded)
    if refusal is not None:
        raise refusal
    if loaded.task.num_actions == 0:
        outcome = _without_actions(loaded, config, seed)
        if outcome.solved and (anytime if anytime is not None else on_plan is not None):
            reporter = Reporter(loaded, config.epsilon, on_plan, started)
            reporter.record(0, 0.0, 0.0, outcome.scheduled, outcome.validation)
            outcome = dataclasses.replace(outcome, improvements=tuple(reporter.improvements))
        return outcome
    if deadline is not None:
        left = max(1e-3, deadline - time.monotonic() - FINISH_RESERVE)
        if config.time_limit is None or left < config.time_limit:
            config = config.with_(time_limit=left)
    live = anytime if anytime is not None else on_plan is not None
    metric = by_metric(loaded.task, config)
    reporter = Reporter(loaded, config.epsilon, on_plan, started, metric=metric, live=live) \
        if live or metric else None
    tick = callback
    if reporter is not None:
        def tick(generation, stats):
            reporter.tick()
            if callback is not None:
                callback(generation, stats)
    try:
        result = evolve(loaded.task, config, rng=np.random.default_rng(seed),
                        callback=tick, should_stop=should_stop,
                        on_improvement=None if reporter is None else reporter.offer,
                        seeds=seeds)
    except TooManyVariants as exc:  # the task has no positions; the domain has
        schema = loaded.domain.actions[exc.schema]
        raise TooManyVariants(exc.message, exc.schema, span=schema.span,
                              context=(f"action '{schema.name}'",), hint=exc.hint) from None
    plan, verdict = _final_plan(loaded, result, config.epsilon, deadline)
    if reporter is None:
        return SolveOutcome(result, verdict, seed, plan)
    reporter.catch_up(None if deadline is None else deadline - FINISH_RESERVE / 3)
    return _answer(reporter, result, plan, verdict, seed, metric)


def _answer(reporter: Reporter, result: "EvolutionResult", plan: Plan,
            verdict: ValidationResult, seed: int, metric: bool) -> SolveOutcome:
    """The outcome of a run that validated improvements: the final plan,
    unless an earlier improvement is the better answer."""
    final = reporter.record(result.generations, result.cost, result.energy, plan, verdict)
    answer = None
    if reporter.improvements and final is None:
        best = reporter.improvements[-1]
        # the final plan failed where an earlier one passed, or an earlier one
        # is better by the metric: answer with that one (a tie keeps the final
        # plan, whose full schedule the earlier quick one may only equal)
        if not verdict.valid or (metric and reporter.better(
                best.cost, best.validation,
                PlanImprovement(0.0, result.generations, result.cost, result.energy,
                                plan, verdict))):
            answer = best
            plan, verdict = best.plan, best.validation
    return SolveOutcome(result, verdict, seed, plan, tuple(reporter.improvements),
                        reporter.seconds, answer)


def _final_plan(loaded: Loaded, result: "EvolutionResult", epsilon: float,
                deadline: float | None) -> tuple[Plan, ValidationResult]:
    """Schedule and validate the search's answer (VAL's default tolerance,
    as VAL would check it).  Under a deadline the full schedule, which
    validates once per step that shares a commuting fluent (seconds on a
    long plan), is made only when the time left allows it by the cost of
    the ordered rule's schedule and validation, made first; else that one
    is the answer."""
    if result.start is not None:
        plan = timed_plan(result.task, result.actions, result.step_agents, result.start,
                          result.duration)
        return plan, loaded.validate(plan)
    args = (result.task, result.actions, result.step_agents)
    if deadline is None:
        plan = schedule(*args, epsilon=epsilon)
        return plan, loaded.validate(plan)
    t = time.monotonic()
    quick = schedule(*args, epsilon=epsilon, verify=False)
    verdict = loaded.validate(quick)
    if deadline - time.monotonic() > (time.monotonic() - t) * (len(result.actions) + 2):
        plan = schedule(*args, epsilon=epsilon)
        if plan != quick:
            full = loaded.validate(plan)
            if full.valid or not verdict.valid:
                return plan, full
    return quick, verdict


def _without_actions(loaded: Loaded, config: "GAConfig", seed: int) -> SolveOutcome:
    """The answer for a task that grounds to no action, without a search (the
    genetic encoding needs at least one task gene): the empty plan, valid
    when the goal holds in the initial state, else no plan and why."""
    from planner.ga import EvolutionResult  # numba and the kernels, as in solve
    from planner.ga.sim.fitness import resolve_objective

    plan = Plan((), temporal=loaded.task.durative)
    verdict = loaded.validate(plan)
    if not verdict.valid:
        verdict = dataclasses.replace(
            verdict, message="the task grounds to no action, so nothing can change the "
                             f"initial state, where the goal does not hold: {verdict.message}")
    evolution = EvolutionResult(
        chromosome=np.zeros(0, dtype=np.int32), task=loaded.task, actions=(), agents=(),
        step_agents=(), cost=0.0, penalty=0.0, award=0.0, feasible=verdict.valid,
        makespan=0.0, energy=0.0, counts={}, objective=resolve_objective(loaded.task, config),
        agent_names=(), history=(), generations=0, evaluations=0, seconds=0.0,
        stop_reason="no actions to search")
    return SolveOutcome(evolution, verdict, seed, plan)
