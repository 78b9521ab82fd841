"""What the validator returns: the verdict on a plan, its failure reason
(an enum) and the trace of the events up to the first fault.

These types are shared by every phase of :mod:`planner.plans.validate` and
by its readers (:mod:`planner.plans.explain`, the API, the reports).
"""

from __future__ import annotations

from dataclasses import dataclass, field
from enum import Enum

from planner.grounding.interference import Part
from planner.grounding.semantics import State


class FailureReason(Enum):
    """Why a plan is invalid (NONE for a valid plan)."""

    NONE = "none"
    UNKNOWN_ACTION = "unknown action"        # no such grounded action
    PLAN_FORM = "plan form"                  # sequential plan for durative actions, missing duration
    PRECONDITION = "precondition"            # at-start / instantaneous condition false
    INVARIANT = "invariant"                  # over-all condition false inside the interval
    END_CONDITION = "end condition"          # at-end condition false
    GOAL = "goal"                            # the goal does not hold at the end
    MUTEX = "mutex"                          # interfering events in one happening
    DURATION = "duration"                    # duration constraint violated
    NUMERIC = "numeric"                      # undefined fluent, division by zero
    BOUND = "bound"                          # a fluent outside its bounds (UP's bounded types)
    CONSTRAINT = "constraint"                # a PDDL 3 state-trajectory constraint broke


@dataclass(frozen=True)
class NumericChange:
    """One fluent changed by one event."""

    fluent: int
    before: float
    after: float


@dataclass(frozen=True)
class TraceEntry:
    """What one event (or one failed over-all check) did.

    Fact lists are fact indices of the task (``task.fact_name(i)`` names
    them); a sequential plan has ``time`` None and one happening per step.

    Attributes
    ----------
    happening: index of the happening (sequential plans: the step index).
    step: index of the plan step (for a timed initial literal, part "timed",
        its index in ``task.timed``).
    time: the happening's time (temporal plans) or None.
    label: ``(name args...)``.
    part: "instant", "start", "end", "overall" (an invariant check) or
        "timed" (a timed initial literal happening).
    required, forbidden: facts the checked condition needs true / false.
    numeric_required: the numeric conditions, as text.
    missing, present: the required facts that were false, the forbidden ones
        that were true (both empty when the condition held).
    numeric_failed: the numeric conditions that failed, with fluent values.
    added, deleted: the facts the event made true / false (adds win).
    numeric: the fluents it changed.
    state_after: the true facts after the happening, or None when the plan
        failed at this entry.
    """

    happening: int
    step: int
    time: float | None
    label: str
    part: Part | str
    required: tuple[int, ...] = ()
    forbidden: tuple[int, ...] = ()
    numeric_required: tuple[str, ...] = ()
    missing: tuple[int, ...] = ()
    present: tuple[int, ...] = ()
    numeric_failed: tuple[str, ...] = ()
    added: tuple[int, ...] = ()
    deleted: tuple[int, ...] = ()
    numeric: tuple[NumericChange, ...] = ()
    state_after: tuple[int, ...] | None = None

    @property
    def satisfied(self) -> bool:
        return not (self.missing or self.present or self.numeric_failed)


@dataclass(frozen=True, eq=False)
class ValidationResult:
    """The verdict on a plan.

    ``final_state`` is the last state reached: after the plan when it ran to
    the end, else the state in which the failing check was made.
    ``metric`` is the value of the task's metric in the final state (with
    total-time = makespan), when the plan ran to its end and the task has a
    metric.  ``makespan`` is the number of steps for a sequential plan and
    the latest end time for a temporal one.
    """

    valid: bool
    reason: FailureReason
    message: str
    step: int | None = None
    time: float | None = None
    metric: float | None = None
    makespan: float = 0.0
    trace: tuple[TraceEntry, ...] = ()
    final_state: State | None = field(default=None, repr=False)
    goal_missing: tuple[int, ...] = ()
    goal_present: tuple[int, ...] = ()
    #: the PDDL 3 trajectory constraints the plan broke (hard ones and
    #: preferences), each described with the state and time it broke at
    constraints_broken: tuple[str, ...] = ()
    #: PDDL 3: the steps whose ``over all`` preferences failed, in words
    #: (``step 3, (load g t m): p-load x2``)
    during_violated: tuple[str, ...] = ()
    #: PDDL 3: (preference name, violated ground instances) of a plan that ran
    #: to its end, the names with no violation left out
    violated: tuple[tuple[str, int], ...] = ()

    def __post_init__(self) -> None:
        if self.valid != (self.reason is FailureReason.NONE):
            raise ValueError(f"valid={self.valid} contradicts reason {self.reason.name}")
        if self.valid and self.step is not None:
            raise ValueError("a valid plan has no failing step")
        if self.reason in (FailureReason.GOAL, FailureReason.CONSTRAINT) and \
                self.step is not None:
            raise ValueError("a goal or constraint failure is not the fault of one step")
        if not self.message:
            raise ValueError("a validation result needs a message")
        if self.makespan < 0 and self.valid:
            raise ValueError("a valid plan has a non-negative makespan")


__all__ = ["FailureReason", "NumericChange", "TraceEntry", "ValidationResult"]
