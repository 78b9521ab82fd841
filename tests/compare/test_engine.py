"""The genetic planner through unified-planning's OneshotPlanner and AnytimePlanner."""

from __future__ import annotations

import pytest

up = pytest.importorskip("unified_planning")

from unified_planning.engines import PlanGenerationResultStatus as Status  # noqa: E402
from unified_planning.engines import ValidationResultStatus  # noqa: E402
from unified_planning.io import PDDLReader  # noqa: E402
from unified_planning.plans import SequentialPlan, TimeTriggeredPlan  # noqa: E402
from unified_planning.engines.mixins.anytime_planner import AnytimeGuarantee  # noqa: E402
from unified_planning.shortcuts import (AnytimePlanner, BoolType, Fluent,  # noqa: E402
                                        InstantaneousAction, Object, OneshotPlanner,
                                        PlanValidator, Problem, RealType, UserType)

from planner.compare.engine import GeneticPlanner, register  # noqa: E402
from tests.conftest import instance  # noqa: E402

FAST = {"population": 60, "generations": 150}


@pytest.fixture(scope="module", autouse=True)
def _registered():
    up.environment.get_environment().credits_stream = None
    register()
    register()  # twice is harmless


def _robot_problem() -> Problem:
    """A corridor of rooms; the mixed-case and dashed names test the writer's renaming."""
    Location = UserType("Location")
    robot_at = Fluent("robot_at", BoolType(), l=Location)
    connected = Fluent("connected", BoolType(), l_from=Location, l_to=Location)
    move = InstantaneousAction("Move", l_from=Location, l_to=Location)
    f, t = move.parameters
    move.add_precondition(connected(f, t))
    move.add_precondition(robot_at(f))
    move.add_effect(robot_at(f), False)
    move.add_effect(robot_at(t), True)
    pb = Problem("robot")
    pb.add_fluent(robot_at, default_initial_value=False)
    pb.add_fluent(connected, default_initial_value=False)
    pb.add_action(move)
    rooms = [Object(f"Room-{i}" if i % 2 else f"Hall{i}", Location) for i in range(5)]
    pb.add_objects(rooms)
    pb.set_initial_value(robot_at(rooms[0]), True)
    for a, b in zip(rooms, rooms[1:]):
        pb.set_initial_value(connected(a, b), True)
    pb.add_goal(robot_at(rooms[-1]))
    return pb


def test_problem_built_in_python_solved_and_accepted_by_up_validator():
    pb = _robot_problem()
    with OneshotPlanner(name="genetic", params={"seed": 1, **FAST}) as planner:
        assert planner.supports(pb.kind)
        result = planner.solve(pb, timeout=30)
    assert result.status is Status.SOLVED_SATISFICING
    assert isinstance(result.plan, SequentialPlan)
    # mapped back to the problem's own objects, not re-created names
    assert result.plan.actions[0].action is pb.action("Move")
    assert [p.object().name for p in result.plan.actions[-1].actual_parameters][-1] == "Hall4"
    with PlanValidator(problem_kind=pb.kind, plan_kind=result.plan.kind) as validator:
        assert validator.validate(pb, result.plan).status is ValidationResultStatus.VALID


def test_problem_read_from_files_gives_a_time_triggered_plan():
    d, p = instance("satellite-time-simple", 1)
    pb = PDDLReader().parse_problem(str(d), str(p))
    with OneshotPlanner(name="genetic", params=FAST) as planner:
        result = planner.solve(pb, timeout=30)
    assert result.status is Status.SOLVED_SATISFICING
    assert isinstance(result.plan, TimeTriggeredPlan)
    assert all(dur is not None for _, _, dur in result.plan.timed_actions)
    with PlanValidator(problem_kind=pb.kind, plan_kind=result.plan.kind) as validator:
        assert validator.validate(pb, result.plan).status is ValidationResultStatus.VALID


def test_timeout_is_honoured():
    d, p = instance("logistics", 1)
    pb = PDDLReader().parse_problem(str(d), str(p))
    # far more generations than one second allows: the time limit must stop it
    with OneshotPlanner(name="genetic", params={"generations": 10**7}) as planner:
        result = planner.solve(pb, timeout=1.0)
    assert result.metrics["stop_reason"] == "time limit"
    assert result.status in (Status.SOLVED_SATISFICING, Status.TIMEOUT)


def test_declared_kind_covers_the_benchmarks_and_refuses_object_fluents():
    for domain in ("blocks", "logistics", "satellite-time", "satellite-numeric"):
        d, p = instance(domain, 1)
        assert GeneticPlanner.supports(PDDLReader().parse_problem(str(d), str(p)).kind), domain
    pb = _robot_problem()
    where = Fluent("where", UserType("Location"))
    pb.add_fluent(where, default_initial_value=pb.object("Hall0"))
    assert not GeneticPlanner.supports(pb.kind)


def test_nonlinear_problem_is_unsupported_not_a_crash():
    x, y = Fluent("x", RealType()), Fluent("y", RealType())
    a = InstantaneousAction("grow")
    a.add_effect(x, x * y)
    b = InstantaneousAction("shift")  # y changes too, so x * y is not linear
    b.add_increase_effect(y, 1)
    pb = Problem("nonlinear")
    pb.add_fluent(x, default_initial_value=1)
    pb.add_fluent(y, default_initial_value=2)
    pb.add_actions([a, b])
    pb.add_goal(x >= 8)
    with OneshotPlanner(name="genetic", params=FAST) as planner:
        planner.skip_checks = True
        result = planner.solve(pb, timeout=10)
    assert result.status is Status.UNSUPPORTED_PROBLEM
    assert "non-linear" in result.log_messages[0].message


def test_unknown_parameter_is_refused():
    with pytest.raises(up.exceptions.UPUsageError, match="unknown parameter"):
        GeneticPlanner(populaton=10)


def test_anytime_planner_yields_each_better_valid_plan_then_the_answer():
    d, p = instance("satellite-time-simple", 3)
    pb = PDDLReader().parse_problem(str(d), str(p))
    # extend "plan": stop at the generations once a plan is found; by default
    # (extend "limit") an anytime run with a timeout spends all of it improving,
    # and this test waited the whole 120 s for the answer
    with AnytimePlanner(name="genetic", params={"seed": 1, **FAST, "extend": "plan"},
                        anytime_guarantee=AnytimeGuarantee.INCREASING_QUALITY) as planner:
        results = list(planner.get_solutions(pb, timeout=120))
    *intermediate, final = results
    assert intermediate and all(r.status is Status.INTERMEDIATE for r in intermediate)
    assert final.status is Status.SOLVED_SATISFICING
    costs = [float(r.metrics["cost"]) for r in results]
    assert costs[:-1] == sorted(costs[:-1], reverse=True) and costs[-1] <= costs[-2]
    with PlanValidator(problem_kind=pb.kind, plan_kind=final.plan.kind) as validator:
        for r in results:
            assert validator.validate(pb, r.plan).status is ValidationResultStatus.VALID


def test_anytime_planner_stops_when_the_caller_stops_reading():
    d, p = instance("satellite-time-simple", 3)
    pb = PDDLReader().parse_problem(str(d), str(p))
    with AnytimePlanner(name="genetic", params={"seed": 1, "generations": 10**7}) as planner:
        solutions = planner.get_solutions(pb, timeout=600)
        first = next(solutions)
        assert first.status is Status.INTERMEDIATE and first.plan is not None
        solutions.close()        # the search ends at its generation, not after 600 s


def test_replan_method_returns_the_unchanged_rest():
    """GeneticPlanner.replan: a UP problem and plan (the Sussman anomaly's
    6 steps), re-planned after 2 steps without an event: the 4 steps left,
    returned unchanged, and the state as PDDL."""
    from tests.conftest import ROOT

    reader = PDDLReader()
    problem = reader.parse_problem(str(ROOT / "domains" / "blocksworld.pddl"),
                                   str(ROOT / "problems" / "blocksworld" / "p01.pddl"))
    plan = reader.parse_plan(problem, str(ROOT / "problems" / "blocksworld" / "p01.plan"))
    result = GeneticPlanner(seed=1).replan(problem, plan, 2)
    assert result.status is Status.SOLVED_SATISFICING
    assert result.metrics["unchanged"] == "True"
    assert isinstance(result.plan, SequentialPlan)
    assert [str(a) for a in result.plan.actions] == [str(a) for a in plan.actions[2:]]
    assert "(define (problem" in result.metrics["state_pddl"]


def test_a_second_replan_of_the_same_problem_is_warm(monkeypatch, tmp_path):
    """The engine keeps the last problem's loaded task: a second re-plan of
    the same problem (or of an equal one) loads nothing and searches the
    kept task restated (its kernel arrays kept); a problem changed in place
    is loaded again, so no answer comes from a stale task."""
    from planner import api
    from planner.grounding.restate import shared
    from tests.conftest import ROOT

    reader = PDDLReader()
    paths = (str(ROOT / "domains" / "blocksworld.pddl"),
             str(ROOT / "problems" / "blocksworld" / "p01.pddl"))
    plan_file = str(ROOT / "problems" / "blocksworld" / "p01.plan")
    problem = reader.parse_problem(*paths)
    plan = reader.parse_plan(problem, plan_file)
    event = tmp_path / "event.pddl"      # b lands on a: (pick-up b) no longer applies
    event.write_text("(:event (on b a) (not (ontable b)) (not (clear a)))")
    loads, outcomes = [], []
    real_load, real_replan = api.load, api.replan
    monkeypatch.setattr(api, "load", lambda *a, **k: loads.append(a) or real_load(*a, **k))
    monkeypatch.setattr(api, "replan",
                        lambda *a, **k: outcomes.append(real_replan(*a, **k)) or outcomes[-1])
    engine = GeneticPlanner(seed=1, population=30, generations=20)
    first = engine.replan(problem, plan, 2, event=event)
    second = engine.replan(problem, plan, 2, event=event)
    assert first.status is second.status is Status.SOLVED_SATISFICING
    assert first.metrics["unchanged"] == "False" and len(loads) == 1
    kept = engine._kept[1].task
    assert outcomes[0].state.task.actions is outcomes[1].state.task.actions is kept.actions
    assert any(k[0] == "compiled" for k in shared(kept))       # the arrays, kept
    assert first.metrics["state_pddl"] == second.metrics["state_pddl"]
    assert str(first.plan) == str(second.plan)

    twin = reader.parse_problem(*paths)              # equal text: kept, mapped to its objects
    third = engine.replan(twin, reader.parse_plan(twin, plan_file), 2, event=event)
    assert len(loads) == 1 and third.status is Status.SOLVED_SATISFICING
    ours = {id(a) for a in twin.actions}
    assert third.plan.actions and all(id(a.action) in ours for a in third.plan.actions)

    problem.set_initial_value(problem.fluent("clear")(problem.object("b")), False)
    fourth = engine.replan(problem, plan, 2, event=event)  # changed in place: loaded again
    assert len(loads) == 2 and engine._kept[1].task is not kept
    assert fourth.metrics["state_pddl"] != first.metrics["state_pddl"]
