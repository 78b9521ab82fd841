"""The validator on hand-built tasks: one test per failure reason, and the
invariants of ValidationResult."""

from __future__ import annotations

import numpy as np
import pytest

from planner.plans import FailureReason, Plan, PlanStep, ValidationResult, parse_plan, validate
from tests.plans.plans_tasks import numeric_task, pq_task, temporal_task


def seq(*labels: str) -> Plan:
    return parse_plan("\n".join(labels))


# ------------------------------------------------------------- sequential
def test_valid_sequential_plan_reports_trace_and_makespan():
    t = pq_task()
    r = validate(t, seq("(a)", "(b)"))
    assert r.valid and r.reason is FailureReason.NONE and r.step is None
    assert r.makespan == 2
    assert [e.label for e in r.trace] == ["(a)", "(b)"]
    assert r.trace[0].added == (0,) and r.trace[1].deleted == (1,)
    assert r.trace[1].state_after == (0, 2)  # p and g
    assert r.final_state is not None and r.final_state.facts.tolist() == [True, False, True, False]


def test_precondition_failure_names_step_action_and_fact():
    r = validate(pq_task(), seq("(b)", "(a)"))
    assert not r.valid and r.reason is FailureReason.PRECONDITION and r.step == 0
    assert "(b)" in r.message and "Step 1" in r.message and "(p)" in r.message
    assert r.trace[-1].missing == (0,) and r.trace[-1].state_after is None


def test_negative_precondition_failure():
    r = validate(pq_task(), seq("(c)"))
    assert r.reason is FailureReason.PRECONDITION
    assert "(q) is true but must be false" in r.message
    assert validate(pq_task(), seq("(a)", "(b)", "(c)")).valid


def test_goal_failure_lists_missing_goal_facts():
    r = validate(pq_task(), seq("(a)"))
    assert r.reason is FailureReason.GOAL and r.step is None
    assert "(g)" in r.message and r.goal_missing == (2,)


def test_empty_plan_is_checked_against_the_goal():
    r = validate(pq_task(), Plan(()))
    assert r.reason is FailureReason.GOAL and r.makespan == 0


def test_unknown_action_uses_diagnose_when_given():
    t = pq_task()
    r = validate(t, seq("(a)", "(zap)"))
    assert r.reason is FailureReason.UNKNOWN_ACTION and r.step == 1
    assert "no action named 'zap'" in r.message
    r = validate(t, seq("(a x)"))
    assert "takes 0 argument" in r.message
    r = validate(t, seq("(a x)"), diagnose=lambda name, args: f"{name} is pruned: static fact false")
    assert "a is pruned: static fact false" in r.message


def test_numeric_precondition_shows_fluent_values_and_metric():
    t = numeric_task()
    r = validate(t, seq("(go)"))
    assert r.valid and r.metric == 5.0
    r = validate(t, seq("(go)", "(go)"))
    assert r.reason is FailureReason.PRECONDITION and r.step == 1
    assert "(>= (fuel) 5)" in r.message and "(fuel) = 2" in r.message
    assert r.trace[0].numeric[0].before == 7 and r.trace[0].numeric[0].after == 2


def test_undefined_fluent_and_division_by_zero_are_numeric_faults():
    t = numeric_task()
    r = validate(t, seq("(bad)"))
    assert r.reason is FailureReason.NUMERIC and "(ghost) is undefined" in r.message
    r = validate(t, seq("(halve)", "(go)"))
    assert r.reason is FailureReason.NUMERIC and "divides by zero" in r.message


# --------------------------------------------------------------- temporal
def tp(text: str) -> Plan:
    return parse_plan(text)


def test_valid_temporal_plan_and_makespan():
    r = validate(temporal_task(), tp("0: (make-p) [1]\n1.01: (use-p) [1]"))
    assert r.valid and r.makespan == pytest.approx(2.01)
    assert [e.part for e in r.trace] == ["start", "end", "start", "end"]


def test_sequential_plan_for_durative_domain_is_refused():
    r = validate(temporal_task(), seq("(make-p)", "(use-p)"))
    assert r.reason is FailureReason.PLAN_FORM and "temporal plan" in r.message


def test_durative_step_without_duration_is_refused():
    r = validate(temporal_task(), tp("0: (make-p)\n0.5: (flex) [1]"))
    assert r.reason is FailureReason.PLAN_FORM and r.step == 0


def test_events_within_a_tenth_of_the_tolerance_are_simultaneous():
    # VAL: with tolerance 0.01, 1.001 joins the happening at 1, 1.0011 does not
    t = temporal_task()
    assert validate(t, tp("0: (make-p) [1]\n1.0011: (use-p) [1]")).valid
    r = validate(t, tp("0: (make-p) [1]\n1.001: (use-p) [1]"))
    assert r.reason is FailureReason.PRECONDITION and r.step == 1
    assert r.time == pytest.approx(1.001)
    assert validate(t, tp("0: (make-p) [1]\n1.05: (use-p) [1]"), tolerance=0.1).valid
    assert not validate(t, tp("0: (make-p) [1]\n1.01: (use-p) [1]"), tolerance=0.1).valid


def test_interfering_events_in_one_happening_are_mutex():
    t = temporal_task()
    text = "0: (make-p) [1]\n2: (use-p) [1]\n{}: (eat-p) [1]"
    r = validate(t, tp(text.format("2.0005")))
    assert r.reason is FailureReason.MUTEX and "deletes (p)" in r.message
    assert validate(t, tp(text.format("2.005"))).valid  # separate happenings: VAL checks no mutex


def test_over_all_condition_must_hold_strictly_inside_the_interval():
    t = temporal_task()
    base = "0: (make-p) [1]\n1.5: (hold-p) [1]\n{}: (eat-p) [1]"
    r = validate(t, tp(base.format("2.495")))
    assert r.reason is FailureReason.INVARIANT and r.step == 1
    assert "over-all" in r.message and "(p)" in r.message
    assert validate(t, tp(base.format("2.5"))).valid     # at the end happening: allowed
    # an action may start in the happening that makes its invariant true
    assert validate(t, tp("0: (make-p) [1]\n1: (hold-p) [1]")).valid


def test_end_condition_failure():
    r = validate(temporal_task(), tp("0: (need-end) [1]"))
    assert r.reason is FailureReason.END_CONDITION and r.time == pytest.approx(1.0)
    assert "at-end" in r.message and "(g)" not in r.message.split("because")[1].replace("(r)", "")


def test_duration_constraint_with_val_tolerance():
    t = temporal_task()
    assert validate(t, tp("0: (use-p) [1]\n0: (make-p) [1.0099]\n2: (use-p) [1]")).reason \
        is not FailureReason.DURATION
    r = validate(t, tp("0: (make-p) [1.5]"))
    assert r.reason is FailureReason.DURATION and "?duration = 1" in r.message
    # '=' is strict, '<=' inclusive (VAL, found with -t 0.5)
    assert validate(t, tp("0: (make-p) [1.5]"), tolerance=0.5).reason is FailureReason.DURATION
    assert validate(t, tp("0: (flex) [2.5]"), tolerance=0.5).valid
    assert validate(t, tp("0: (flex) [2.02]")).reason is FailureReason.DURATION


# ------------------------------------------------------------- invariants
def test_result_invariants_fire():
    with pytest.raises(ValueError):
        ValidationResult(True, FailureReason.GOAL, "x")
    with pytest.raises(ValueError):
        ValidationResult(False, FailureReason.NONE, "x")
    with pytest.raises(ValueError):
        ValidationResult(True, FailureReason.NONE, "x", step=1)
    with pytest.raises(ValueError):
        ValidationResult(False, FailureReason.GOAL, "x", step=1)
    with pytest.raises(ValueError):
        ValidationResult(False, FailureReason.PRECONDITION, "")


def test_validate_does_not_change_the_task():
    # a hand-built task's arrays are writeable, so a validator that wrote into
    # the initial state would show here
    t = pq_task()
    assert t.init.flags.writeable
    before = t.init.copy(), t.init_values.copy()
    validate(t, seq("(a)", "(b)"))
    assert (t.init == before[0]).all() and (t.init_values == before[1]).all()


def test_grounded_task_arrays_are_read_only():
    # what keeps a shared grounded task safe from every consumer
    from planner import api

    from ..conftest import ROOT

    task = api.load(ROOT / "domains/blocksworld.pddl", ROOT / "problems/blocksworld/p01.pddl").task
    arrays = [v for v in vars(task).values() if isinstance(v, np.ndarray)]
    assert arrays and not any(a.flags.writeable for a in arrays)
    with pytest.raises(ValueError):
        task.init[0] = not task.init[0]


def test_temporal_plan_of_instantaneous_actions():
    # VAL treats timed steps of a non-durative domain as happenings at those times
    t = pq_task()
    assert validate(t, PlanTimed("a", 0.0, "b", 1.0)).valid
    r = validate(t, PlanTimed("a", 0.0, "b", 0.0))
    assert r.reason is FailureReason.PRECONDITION  # b's (p) is false before the happening


def PlanTimed(*xs) -> Plan:  # noqa: N802 - reads like a constructor
    steps = tuple(PlanStep(xs[i], (), start=xs[i + 1]) for i in range(0, len(xs), 2))
    return Plan(steps, temporal=True)
