"""The genetic planner on a domain with conditional effects (briefcase)."""

from __future__ import annotations

from pathlib import Path

import numpy as np
import pytest

from planner.api import load, solve
from planner.cli import main
from planner.ga import GAConfig, evolve
from planner.grounding.conditional import split_conditional_effects
from planner.plans.planfile import read_plan
from planner.plans.schedule import plan_of
from tests.conftest import ROOT

DOMAIN = str(ROOT / "domains" / "briefcase.pddl")


def problem(name: str) -> str:
    return str(ROOT / "problems" / "briefcase" / f"{name}.pddl")


def test_cli_solves_briefcase_with_a_plan_both_validators_accept(capsys, tmp_path: Path, val):
    out_plan = tmp_path / "p01.plan"
    code = main(["solve", DOMAIN, problem("p01"), "--seed", "0", "-o", str(out_plan)])
    out = capsys.readouterr().out
    assert code == 0 and "solved" in out
    assert load(DOMAIN, problem("p01")).validate(read_plan(out_plan)).valid
    assert val(DOMAIN, problem("p01"), out_plan.read_text()).valid


@pytest.mark.parametrize("name", ["p01", "p02"])
def test_api_solves_briefcase(name):
    outcome = solve(load(DOMAIN, problem(name)), GAConfig(), seed=1)
    assert outcome.evolution.feasible and outcome.solved


def test_result_indices_refer_to_the_split_task():
    task = load(DOMAIN, problem("p01")).task
    split = split_conditional_effects(task)
    res = evolve(task, GAConfig(generations=50), rng=np.random.default_rng(0))
    labels = [split.actions[i].label for i in res.actions]
    plan = plan_of(res.task, res.actions, res.step_agents, res.start, res.duration)
    assert labels == [f"({s.name} {' '.join(s.args)})" for s in plan.steps]
