"""Bounded numeric fluents (unified-planning's ``RealType(0, 100)``): an
invariant of every state, kept by the validator and by the search."""

from __future__ import annotations

import pytest

up = pytest.importorskip("unified_planning")

from unified_planning.engines import PlanGenerationResultStatus as Status  # noqa: E402
from unified_planning.engines import ValidationResultStatus  # noqa: E402
from unified_planning.plans import ActionInstance, SequentialPlan  # noqa: E402
from unified_planning.shortcuts import (BoolType, Fluent, InstantaneousAction,  # noqa: E402
                                        OneshotPlanner, Problem, RealType)
from unified_planning.test.examples import get_example_problems  # noqa: E402

from planner.compare.convert import plan_from_up  # noqa: E402
from planner.compare.engine import GeneticPlanner, _load_up, register  # noqa: E402
from planner.plans.validate import FailureReason  # noqa: E402
from tests.compare.up_check import up_validates  # noqa: E402

BOUNDED = ["counter", "logistic", "robot", "robot_decrease", "robot_int_battery",
           "robot_locations_connected", "robot_locations_visited", "robot_real_constants",
           "temporal_counter", "travel", "travel_with_consumptions"]


@pytest.fixture(scope="module", autouse=True)
def _registered():
    up.environment.get_environment().credits_stream = None
    register()


def _battery_problem() -> Problem:
    """A trip that costs 30 of a battery at 20, bounded to [0, 100]: the
    obvious plan (go) leaves the bound; charging first (to 70) keeps it.
    Nothing but the bound asks for the charge."""
    battery = Fluent("battery", RealType(0, 100))
    there = Fluent("there", BoolType())
    go = InstantaneousAction("go")
    go.add_effect(there, True)
    go.add_decrease_effect(battery, 30)
    charge = InstantaneousAction("charge")
    charge.add_increase_effect(battery, 50)
    pb = Problem("trip")
    pb.add_fluent(battery, default_initial_value=20)
    pb.add_fluent(there, default_initial_value=False)
    pb.add_actions([go, charge])
    pb.add_goal(there)
    return pb


def _ours(pb: Problem, names: list[str]):
    plan = SequentialPlan([ActionInstance(pb.action(n)) for n in names])
    _, loaded = _load_up(pb)
    return plan, loaded.validate(plan_from_up(plan))


def test_a_plan_that_leaves_the_bound_is_invalid_naming_fluent_and_bound():
    pb = _battery_problem()
    assert GeneticPlanner.supports(pb.kind)
    plan, verdict = _ours(pb, ["go"])
    assert not verdict.valid and verdict.reason is FailureReason.BOUND
    assert verdict.step == 0
    assert "(battery) = -10, outside its bound 0 <= (battery) <= 100" in verdict.message
    assert up_validates(pb, plan) is ValidationResultStatus.INVALID   # UP's own agrees
    # the upper side too: three charges reach 170
    _, verdict = _ours(pb, ["charge", "charge", "charge", "go"])
    assert verdict.reason is FailureReason.BOUND and verdict.step == 1
    assert "(battery) = 120" in verdict.message
    _, verdict = _ours(pb, ["charge", "go"])
    assert verdict.valid, verdict.message


def test_the_search_keeps_the_bound():
    pb = _battery_problem()
    with OneshotPlanner(name="genetic", params={"seed": 1, "population": 40,
                                                "generations": 60}) as planner:
        result = planner.solve(pb, timeout=30)
    assert result.status is Status.SOLVED_SATISFICING
    assert [ai.action.name for ai in result.plan.actions][-1] == "go"
    assert "charge" in [ai.action.name for ai in result.plan.actions]
    assert up_validates(pb, result.plan) is ValidationResultStatus.VALID


def test_a_task_from_pddl_files_has_no_bounds():
    pb = get_example_problems()["basic_numeric"].problem
    _, loaded = _load_up(pb)
    assert loaded.task.bounds is None


@pytest.mark.parametrize("name", BOUNDED)
def test_ups_bounded_examples_are_accepted_and_solved_validly(name):
    pb = get_example_problems()[name].problem
    assert "BOUNDED_TYPES" in pb.kind.features and GeneticPlanner.supports(pb.kind)
    with OneshotPlanner(name="genetic", params={"seed": 1, "population": 60,
                                                "generations": 150}) as planner:
        result = planner.solve(pb, timeout=20)
    assert result.status is Status.SOLVED_SATISFICING, result.log_messages
    assert up_validates(pb, result.plan) is ValidationResultStatus.VALID


def test_concurrent_ends_that_leave_the_bound_are_invalid_at_their_happening():
    # UP's temporal_counter (counter in [0, 100]): three decreases started
    # while the counter is 2 each pass their start condition; the third end
    # takes it to -1.  No single step's effect shows it: the state does.
    from planner.plans.plan import Plan, PlanStep

    pb = get_example_problems()["temporal_counter"].problem
    writer, loaded = _load_up(pb)
    inc, dec = (writer.get_pddl_name(pb.action(n)).lower() for n in ("increase", "decrease"))
    steps = [PlanStep(inc, (), start=0.0, duration=1.0)] + [
        PlanStep(dec, (), start=1.01 + 0.01 * k, duration=1.0) for k in range(3)]
    verdict = loaded.validate(Plan(tuple(steps), temporal=True))
    assert verdict.reason is FailureReason.BOUND and verdict.step == 3
    assert verdict.time == pytest.approx(2.03)
    assert "(counter) = -1, outside its bound 0 <= (counter) <= 100" in verdict.message
    # two of them end at 0: valid up to the goal (counter = 1 is not reached)
    verdict = loaded.validate(Plan(tuple(steps[:3]), temporal=True))
    assert verdict.reason is FailureReason.GOAL


def test_a_task_grounded_again_keeps_the_old_tasks_bounds(tmp_path):
    # a re-plan's state, grounded anew (numbered anew), is bounded like the
    # task it comes from: the state file cannot carry bounds either
    from unified_planning.io import PDDLWriter

    from planner import api
    from planner.grounding.bounds import bounded_like

    pb = get_example_problems()["robot_decrease"].problem
    _, loaded = _load_up(pb)
    assert loaded.task.bounds is not None
    writer = PDDLWriter(pb)
    (tmp_path / "d.pddl").write_text(writer.get_domain())
    (tmp_path / "p.pddl").write_text(writer.get_problem())
    again = api.load(tmp_path / "d.pddl", tmp_path / "p.pddl").task
    assert again.bounds is None
    kept = bounded_like(again, loaded.task).bounds
    assert kept is not None
    assert [again.fluent_name(int(i)) for i in kept.fluent] == \
        [loaded.task.fluent_name(int(i)) for i in loaded.task.bounds.fluent]
    assert kept.lower.tolist() == [0.0] and kept.upper.tolist() == [100.0]
