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

from planner.grounding import GroundingLimits, GroundTask, diagnose_instance, ground
from planner.pddl import load as load_model
from planner.pddl.model import Domain, Problem
from planner.plans.plan import Plan
from planner.plans.planfile import read_plan
from planner.plans.validate import ValidationResult, validate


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
