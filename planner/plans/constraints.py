"""The validator's verdict on a plan's PDDL 3 state-trajectory constraints
and ``over all`` preferences: the oracle of
:mod:`planner.grounding.trajectory` and
:func:`planner.grounding.preferences.during_violations` run on the
trajectory the validator recorded, its findings put in words."""

from __future__ import annotations

from dataclasses import replace

from planner.grounding import semantics
from planner.grounding.preferences import during_violations, has_during, violation_counts
from planner.grounding.task import GroundTask
from planner.grounding.trajectory import Broken, Trajectory, check
from planner.plans.events import final_values
from planner.plans.verdict import FailureReason, ValidationResult
from planner.tolerance import VAL_TOLERANCE


def describe(b: Broken, where: list[str]) -> str:
    """``(always (...)) broke at the end of step 4, (a), t=12: it became
    false``: the constraint, the state it broke in as the plan names it
    (``where[b.index]``), its time, and why."""
    return f"{b.constraint.text} broke {where[b.index]}, t={b.time:g}: {b.why}"


def with_constraints(task: GroundTask, result: ValidationResult, states: Trajectory | None,
                     where: list[str], steps=(), window: float = VAL_TOLERANCE / 10
                     ) -> ValidationResult:
    """``result`` (the goal's verdict on a plan that ran to its end) with the
    constraints checked on its trajectory: a hard one broken makes the plan
    invalid (CONSTRAINT, the first one named in the message); every broken
    one is listed in ``constraints_broken``, and each broken preference
    counts one in its ``(is-violated name)`` counter: the metric and
    ``violated`` count them with the goal and precondition preferences, and
    with the ``over all`` preferences of ``steps`` (``(label, start, end)``
    per step of a temporal plan; happenings ``window`` apart are one).
    ``where`` names each state of ``states`` (``in the initial state``,
    ``at the end of step 2, (drive t l1 l3)``)."""
    if states is None or not (task.constraints or has_during(task)):
        return result
    bad = check(task, states)
    words = tuple(describe(b, where) for b in bad)
    result = replace(result, constraints_broken=words)
    hard = [w for b, w in zip(bad, words) if b.constraint.preference is None]
    soft = [b for b in bad if b.constraint.preference]
    during = during_violations(task, states, steps, window) if result.valid else []
    if (soft or during) and result.valid and task.preferences is not None:
        values = final_values(task, result.final_state).copy()
        for b in soft:
            values[task.preferences.counter_of(b.constraint.preference)] += 1.0
        for _, g, n in during:
            values[g.counter] += n
        result = replace(result, during_violated=tuple(
            f"step {k + 1}, {steps[k][0]}: {g.name}"
            + (f" ({', '.join(g.binding)})" if g.binding else "") + f" x{n}"
            for k, g, n in during))
        counts = violation_counts(task, values)
        metric = None
        if task.metric is not None:
            v = semantics.evaluate(task.metric.expr, values, total_time=result.makespan)
            metric = None if v != v else v
        result = replace(result, metric=metric,
                         violated=tuple((n, c) for n, c in counts.items() if c))
    if result.valid and not hard:
        n = sum(c.preference is None for c in task.constraints)
        if n:
            result = replace(result, message=result.message.rstrip(".") + (
                f", and its {n} hard state-trajectory constraint{'s' if n > 1 else ''} "
                f"{'hold' if n > 1 else 'holds'}."))
        return result
    if not result.valid:
        return result
    more = f" (and {len(hard) - 1} more)" if len(hard) > 1 else ""
    return replace(result, valid=False, reason=FailureReason.CONSTRAINT, metric=None,
                   message=f"The plan breaks a state-trajectory constraint: {hard[0]}{more}.")
