"""`planner compare` on PDDL 2.2 files: rows that say why, not errors."""

from __future__ import annotations

import pytest

from planner.compare.runners import _run_engine, _run_genetic
from tests.conftest import ROOT

FIX = ROOT / "tests" / "fixtures" / "pddl22"


def test_up_engines_say_unified_planning_has_no_derived_predicates():
    pytest.importorskip("unified_planning")
    pytest.importorskip("up_pyperplan")
    report = _run_engine("pyperplan", str(FIX / "lights-domain.pddl"),
                         str(FIX / "lights-p01.pddl"), 10.0)
    assert report["status"] == "unsupported"
    assert report["reason"].startswith("unified-planning 1.3 has no derived predicates "
                                       "(the domain's first :derived rule is at ")
    assert report["reason"].endswith("lights-domain.pddl:6)")


@pytest.mark.xdist_group("pddl22-kernels")
@pytest.mark.parametrize("name", ["lights", "window"])
def test_the_genetic_row_solves_derived_predicates_and_timed_literals(name):
    # a generous limit that a plan ends ("extend": "plan"): a cold numba cache
    # compiles the PDDL 2.2 kernel path inside it (about 35 s on two idle
    # cores, several times that beside the other test worker's compile)
    report = _run_genetic(str(FIX / f"{name}-domain.pddl"), str(FIX / f"{name}-p01.pddl"),
                          300.0, 1, {"extend": "plan"})
    assert report["status"] == "solved", report


def test_the_engine_declares_timed_effects():
    pytest.importorskip("unified_planning")
    from planner.compare.engine import GeneticPlanner

    assert GeneticPlanner.supported_kind().has_timed_effects()
