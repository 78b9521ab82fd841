"""The Pareto front's plot: its axes say what their values are quantities of."""

from __future__ import annotations

import pytest

from planner.api import load
from planner.report.front import front_plot, objective_labels
from tests.conftest import ROOT

pytest.importorskip("matplotlib")

UW = ROOT / "domains" / "underwater.pddl"
CASE = ROOT / "problems" / "underwater" / "case-study.pddl"


@pytest.fixture(scope="module")
def case():
    return load(UW, CASE)


def test_each_objective_label_names_its_unit(case):
    labels = objective_labels(case.task, ("makespan", "energy", "battery"), "battery")
    assert labels == ("makespan (time units of the plan)",
                      "energy: drain of (battery ...), summed (units of battery)",
                      "final (battery ...), summed (units of battery)")


def test_energy_without_a_fluent_is_the_sum_of_durations():
    blocks = load(ROOT / "domains" / "blocksworld.pddl",
                  ROOT / "problems" / "blocksworld" / "p01.pddl")
    (label,) = objective_labels(blocks.task, ("energy",))
    assert label == "energy: sum of the step durations (time units)"


def test_the_plot_carries_the_labels(case, tmp_path):
    labels = objective_labels(case.task, ("makespan", "energy"), "battery")
    svg = front_plot(("makespan", "energy"), [(2491.0, 1507.0), (2530.3, 1434.5)],
                     tmp_path / "front.svg", labels=labels).read_text()
    assert all(label in svg for label in labels)
