"""Plans: reading and writing plan files, validating and explaining plans."""

from planner.plans.explain import explain, to_json
from planner.plans.plan import Plan, PlanStep
from planner.plans.planfile import format_plan, parse_plan, read_plan, write_plan
from planner.plans.validate import (FailureReason, NumericChange, TraceEntry, ValidationResult,
                                    validate)

__all__ = ["FailureReason", "NumericChange", "Plan", "PlanStep", "TraceEntry", "ValidationResult",
           "explain", "format_plan", "parse_plan", "read_plan", "to_json", "validate", "write_plan"]
