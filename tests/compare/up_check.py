"""unified-planning's own validators, chosen by the plan's kind."""

from __future__ import annotations

from typing import Any


def up_validates(problem: Any, plan: Any) -> Any:
    """The ValidationResultStatus of UP's own validator for ``plan``.

    By name, not by kind: the factory's first validator by kind is Tamer's,
    which ignores bounded types (it calls a plan that takes a battery to
    -10 of ``RealType(0, 100)`` valid), and none declares
    UNDEFINED_INITIAL_NUMERIC (basic_undef_numeric).  UP's sequential
    validator keeps the bounds as state invariants; its time-triggered one
    checks no bounds (the project's validator, which every plan the engine
    returns has passed, does)."""
    from unified_planning.plans import SequentialPlan
    from unified_planning.shortcuts import PlanValidator

    name = ("sequential_plan_validator" if isinstance(plan, SequentialPlan)
            else "up_time_triggered_validator")
    with PlanValidator(name=name) as validator:
        validator.skip_checks = True
        return validator.validate(problem, plan).status
