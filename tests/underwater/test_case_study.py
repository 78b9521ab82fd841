"""The case study of section VII and its reference plan."""

from __future__ import annotations

import dataclasses

import pytest

from planner.api import load
from planner.plans.plan import Plan
from planner.plans.planfile import format_plan, parse_plan, read_plan
from planner.plans.validate import FailureReason
from tests.conftest import ROOT

DOMAIN = ROOT / "domains" / "underwater.pddl"
PROBLEM = ROOT / "problems" / "underwater" / "case-study.pddl"
PLAN = ROOT / "problems" / "underwater" / "case-study.plan"


@pytest.fixture(scope="module")
def loaded():
    return load(DOMAIN, PROBLEM)


@pytest.fixture(scope="module")
def plan():
    return read_plan(PLAN)


def test_reference_plan_is_valid_for_val_and_for_us(loaded, plan, val):
    verdict = val(DOMAIN, PROBLEM, PLAN.read_text())
    assert verdict.valid, verdict.output
    ours = loaded.validate(plan)
    assert ours.valid, ours.message
    assert ours.makespan == pytest.approx(verdict.value, abs=1e-3)


def test_five_heterogeneous_auvs_and_six_main_tasks(loaded):
    task = loaded.task
    auvs = [n for n, types in task.objects if "auv" in types]
    assert len(auvs) == 5
    for fn in ("velocity", "energy-rate", "battery"):
        values = {ni.value for ni in loaded.problem.numeric_init if ni.fluent.function == fn}
        assert len(values) == 5, fn
    goal = {task.fact_name(i) for i in task.goal[0].pos}
    assert sum(g.startswith("(scanned") for g in goal) == 3
    assert sum(g.startswith("(imaged") for g in goal) == 3


def test_plan_uses_every_agent_and_runs_tasks_in_parallel_on_one(plan):
    assert 25 <= len(plan) <= 32
    by_agent: dict[str, list] = {}
    for s in plan.steps:
        by_agent.setdefault(s.args[0], []).append(s)
    assert len(by_agent) == 5
    overlapping = set()
    for agent, steps in by_agent.items():
        for a in steps:
            for b in steps:
                if a is not b and a.start < b.start < a.start + a.duration:
                    overlapping.add((agent, a.name, b.name))
    assert ("auv1", "scan-area", "take-image") in overlapping
    assert {a for a, _, _ in overlapping} == {"auv1", "auv2", "auv3", "auv4", "auv5"}


def test_sending_data_during_a_scan_is_refused(loaded, plan, val):
    """Table I: the sonar and the acoustic modem cannot work together, so
    auv1 must wait for the end of its scan to send the wreck's image."""
    steps = list(plan.steps)
    k = next(i for i, s in enumerate(steps) if s.label == "(comm-send-data auv1 wreck-a)")
    image = next(s for s in steps if s.label == "(take-image auv1 wreck-a site-a)")
    steps[k] = dataclasses.replace(steps[k], start=image.start + image.duration + 0.01)
    bad = Plan(tuple(sorted(steps, key=lambda s: s.start)), temporal=True)
    assert not val(DOMAIN, PROBLEM, format_plan(bad)).valid
    ours = loaded.validate(bad)
    assert not ours.valid and ours.reason is FailureReason.PRECONDITION
    assert "acoustic-free auv1" in ours.message


def test_low_battery_vehicle_cannot_reach_the_far_site(loaded, val):
    text = "0.000: (goto-below-surface auv5 base site-d) [2202.000]\n" \
           "2202.010: (goto-below-surface auv5 site-d base) [2202.000]\n"
    assert not val(DOMAIN, PROBLEM, text).valid
    ours = loaded.validate(parse_plan(text))
    assert not ours.valid and "battery auv5" in ours.message
