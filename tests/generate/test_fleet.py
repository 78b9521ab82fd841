"""A mixed fleet (issue 26): vehicles of three classes carrying the sensors
their tasks need (domains/underwater-fleet.pddl), generated with a witness
plan; the chart's rows say what each vehicle carries; the uniform fleet's
missions are those of before, draw for draw."""

from __future__ import annotations

from pathlib import Path

import numpy as np
import pytest

from planner import api
from planner.experiments.cli import main
from planner.generate import CLASSES, SENSOR_OF, mission_pddl, random_mission, witness_plan
from planner.plans.planfile import parse_plan
from planner.report.gantt import chart_rows

ROOT = Path(__file__).resolve().parents[2]
FLEET = ROOT / "domains" / "underwater-fleet.pddl"


def _mission(agents: int, tasks: int, seed: int):
    return random_mission(agents, tasks, rng=np.random.default_rng(seed), seed=seed,
                          fleet="mixed")


@pytest.mark.parametrize("agents,tasks,seed", [(3, 8, 0), (4, 12, 1), (1, 6, 2), (6, 20, 3)])
def test_witness_gives_each_task_to_a_vehicle_with_its_sensor(tmp_path, val, agents, tasks,
                                                              seed):
    m = _mission(agents, tasks, seed)
    for v, tour in zip(m.vehicles, m.assignment):
        assert v.kind in CLASSES and v.sensors
        for i in tour:
            assert SENSOR_OF[m.tasks[i].kind] in v.sensors, (v, m.tasks[i])
    path = tmp_path / "fleet.pddl"
    path.write_text(mission_pddl(m))
    text = witness_plan(m)
    verdict = val(FLEET, path, text)
    assert verdict.valid, verdict.output[-800:]
    loaded = api.load(FLEET, path)
    assert loaded.validate(parse_plan(text)).valid


def test_a_task_needs_its_sensor_in_the_domain(tmp_path):
    """Without the sensor the vehicle's task does not ground: the witness
    fails at the first step of a vehicle whose sensor is taken away."""
    m = _mission(3, 8, 0)
    v = next(v for v, tour in zip(m.vehicles, m.assignment) if tour)
    text = mission_pddl(m)
    taken = " ".join(f"(carries {v.name} {s})" for s in v.sensors)
    path = tmp_path / "fleet.pddl"
    path.write_text(text.replace(taken, ""))
    verdict = api.load(FLEET, path).validate(parse_plan(witness_plan(m)))
    assert not verdict.valid and v.name in verdict.message


def test_classes_differ_in_speed_and_battery():
    m = _mission(10, 30, 1)
    assert len({v.kind for v in m.vehicles}) == 3
    assert len({v.velocity for v in m.vehicles}) > 3 and len({v.battery for v in m.vehicles}) > 3
    for v in m.vehicles:
        lo, hi = CLASSES[v.kind][1]
        assert lo <= v.velocity <= hi


def test_the_chart_rows_say_what_each_vehicle_carries(tmp_path):
    m = _mission(3, 8, 0)
    path = tmp_path / "fleet.pddl"
    path.write_text(mission_pddl(m))
    loaded = api.load(FLEET, path)
    rows = {r.name: r for r in chart_rows(loaded.task, parse_plan(witness_plan(m))).rows}
    for v in m.vehicles:
        assert rows[v.name].detail == "carries " + ", ".join(sorted(v.sensors))


def test_the_uniform_fleet_draws_as_before():
    """The default fleet's missions are what they were (the same draws):
    no sensors, for domains/underwater.pddl."""
    m = random_mission(4, 8, rng=np.random.default_rng(7))
    assert all(not v.sensors and not v.kind for v in m.vehicles)
    assert "(:domain underwater)" in mission_pddl(m) and "carries" not in mission_pddl(m)


def test_cli_mixed_fleet_and_its_refusal_with_windows(tmp_path, capsys):
    out = tmp_path / "m.pddl"
    assert main(["generate", "underwater", "--agents", "3", "--tasks", "6", "--fleet", "mixed",
                 "-o", str(out)]) == 0
    assert "(:domain underwater-fleet)" in out.read_text()
    assert "auv1" in capsys.readouterr().err
    code = main(["generate", "underwater", "--agents", "3", "--tasks", "6", "--fleet", "mixed",
                 "--windows", "-o", str(tmp_path / "w.pddl")])
    assert code == 2
    assert "domains/underwater-fleet.pddl" in capsys.readouterr().err
    assert not (tmp_path / "w.pddl").exists()


def test_the_genetic_planner_plans_a_mixed_fleet_val_accepts(tmp_path, val):
    from planner.ga import GAConfig
    from planner.plans.planfile import format_plan

    m = _mission(3, 8, 0)
    path = tmp_path / "fleet.pddl"
    path.write_text(mission_pddl(m))
    loaded = api.load(FLEET, path)
    outcome = api.solve(loaded, GAConfig(stop_when_feasible=True, generations=500), seed=1)
    assert outcome.solved, outcome.validation.message
    verdict = val(FLEET, path, format_plan(outcome.plan))
    assert verdict.valid, verdict.output[-800:]
