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

from dataclasses import dataclass
from pathlib import Path
from typing import TYPE_CHECKING

from planner.errors import PlannerWarning
from planner.grounding import GroundingLimits, GroundTask, diagnose_instance, ground
from planner.grounding.conditional import TooManyVariants
from planner.grounding.diagnose import grounding_warnings, unsolvable_reason
from planner.pddl import load as load_model
from planner.pddl.model import Domain, Problem
from planner.plans.plan import Plan
from planner.plans.planfile import read_plan
from planner.plans.schedule import schedule
from planner.plans.validate import ValidationResult, validate

if TYPE_CHECKING:
    from planner.ga import EvolutionResult, GAConfig


@dataclass(frozen=True)
class Loaded:
    """A parsed and grounded pair of files.

    ``warnings`` are what the files do that is accepted but doubtful (from
    the checks of the domain and the problem, then from grounding), each
    with its position; ``unsolvable`` says why no plan can exist when the
    grounding already shows it (a goal atom unreachable even ignoring
    deletes), else None.  The library never prints them.
    """

    domain: Domain
    problem: Problem
    task: GroundTask
    warnings: tuple[PlannerWarning, ...] = ()
    unsolvable: str | None = None

    def diagnose(self, name: str, args: tuple[str, ...]) -> str:
        """Why the step ``(name args)`` can never be applied (for explanations)."""
        return diagnose_instance(self.domain, self.problem, self.task, name, args)

    def validate(self, plan: Plan, *, tolerance: float = 0.01) -> ValidationResult:
        """Check ``plan`` with the project's validator."""
        return validate(self.task, plan, tolerance=tolerance, diagnose=self.diagnose)


def load(domain_path: str | Path, problem_path: str | Path,
         limits: GroundingLimits | None = None) -> Loaded:
    """Parse, check and ground a domain and problem file."""
    domain, problem = load_model(domain_path, problem_path)
    task = ground(domain, problem, limits)
    warnings = domain.warnings + problem.warnings + grounding_warnings(domain, problem, task)
    return Loaded(domain, problem, task, warnings,
                  unsolvable_reason(task, domain, problem))


def validate_files(domain_path: str | Path, problem_path: str | Path, plan_path: str | Path,
                   *, tolerance: float = 0.01) -> ValidationResult:
    """Validate a plan file against a domain and problem file."""
    loaded = load(domain_path, problem_path)
    return loaded.validate(read_plan(plan_path), tolerance=tolerance)


@dataclass(frozen=True)
class SolveOutcome:
    """The genetic planner's answer, after the project's validator checked it.

    ``scheduled`` is the best individual's applied steps as a plan (temporal
    for a durative task, :func:`planner.plans.schedule.schedule`);
    ``validation`` is the verdict on it, so that a failure can be explained.
    ``plan`` is ``scheduled`` only when the validator accepted it: a plan
    that fails validation is never returned as a solution.
    """

    evolution: "EvolutionResult"
    validation: ValidationResult
    seed: int
    scheduled: Plan

    @property
    def solved(self) -> bool:
        return self.validation.valid

    @property
    def plan(self) -> Plan | None:
        return self.scheduled if self.validation.valid else None


def solve(loaded: Loaded, config: "GAConfig | None" = None, *, seed: int = 0,
          callback=None, should_stop=None) -> SolveOutcome:
    """Run the genetic planner on a loaded task, schedule its best individual
    and validate the plan.

    The same ``seed`` (with the same config) gives the same plan.
    """
    import numpy as np

    from planner.ga import GAConfig, evolve

    config = config if config is not None else GAConfig()
    if loaded.task.num_actions == 0:
        return _without_actions(loaded, config, seed)
    try:
        result = evolve(loaded.task, config, rng=np.random.default_rng(seed),
                        callback=callback, should_stop=should_stop)
    except TooManyVariants as exc:  # the task has no positions; the domain has
        schema = loaded.domain.actions[exc.schema]
        raise TooManyVariants(exc.message, exc.schema, span=schema.span,
                              context=(f"action '{schema.name}'",), hint=exc.hint) from None
    plan = schedule(result.task, result.actions, result.step_agents, epsilon=config.epsilon)
    verdict = loaded.validate(plan)  # VAL's default tolerance, as VAL would check it
    return SolveOutcome(result, verdict, seed, plan)


def _without_actions(loaded: Loaded, config: "GAConfig", seed: int) -> SolveOutcome:
    """The answer for a task that grounds to no action, without a search (the
    genetic encoding needs at least one task gene): the empty plan, valid
    when the goal holds in the initial state, else no plan and why."""
    import dataclasses

    import numpy as np

    from planner.ga import EvolutionResult
    from planner.ga.fitness import resolve_objective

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
