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

from planner.grounding import GroundingLimits, GroundTask, diagnose_instance, ground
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
    """A parsed and grounded pair of files."""

    domain: Domain
    problem: Problem
    task: GroundTask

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
    return Loaded(domain, problem, ground(domain, problem, limits))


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
    result = evolve(loaded.task, config, rng=np.random.default_rng(seed), callback=callback,
                    should_stop=should_stop)
    plan = schedule(result.task, result.actions, result.step_agents, epsilon=config.epsilon)
    verdict = loaded.validate(plan)  # VAL's default tolerance, as VAL would check it
    return SolveOutcome(result, verdict, seed, plan)
