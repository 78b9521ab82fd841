"""The teaching blocksworld shipped in domains/ and problems/."""

from __future__ import annotations

from tests.conftest import ROOT
from planner.pddl import load
from planner.pddl import model as m

DOMAIN = ROOT / "domains" / "blocksworld.pddl"
PROBLEMS = ROOT / "problems" / "blocksworld"


def test_teaching_domain_has_four_typed_operators():
    domain, _ = load(DOMAIN, PROBLEMS / "p01.pddl")
    assert sorted(a.name for a in domain.actions) == ["pick-up", "put-down", "stack", "unstack"]
    assert domain.types == (m.TypeDecl("block"),)
    assert set(domain.requirements) == {"strips", "typing"}


def test_problems_sizes():
    _, p01 = load(DOMAIN, PROBLEMS / "p01.pddl")
    _, p02 = load(DOMAIN, PROBLEMS / "p02.pddl")
    assert len(p01.objects) == 3
    assert 4 <= len(p02.objects) <= 5


def test_shipped_plan_is_accepted_by_val(val):
    plan = (PROBLEMS / "p01.plan").read_text()
    steps = [ln for ln in plan.splitlines() if ln.startswith("(")]
    assert 4 <= len(steps) <= 6
    verdict = val(DOMAIN, PROBLEMS / "p01.pddl", plan)
    assert verdict.valid, verdict.output


def test_a_wrong_plan_is_refused_by_val(val):
    verdict = val(DOMAIN, PROBLEMS / "p01.pddl", "(pick-up a)\n")
    assert not verdict.valid
