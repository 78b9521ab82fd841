"""Every real IPC benchmark parses and checks; facts of the model they give."""

from __future__ import annotations

import pytest

from tests.conftest import BENCHMARKS, benchmark_domains, instance
from planner.pddl import load, parse_domain_file
from planner.pddl import model as m


def _instances() -> list[tuple[str, int]]:
    out = []
    for name in benchmark_domains():
        folder = BENCHMARKS / name / "instances"
        nums = sorted(int(p.stem.split("-")[1]) for p in folder.glob("instance-*.pddl"))
        out.extend((name, n) for n in nums)
    return out


@pytest.mark.parametrize("name", benchmark_domains())
def test_every_benchmark_domain_parses(name):
    domain = parse_domain_file(BENCHMARKS / name / "domain.pddl")
    assert domain.actions
    assert domain.span is not None and domain.span.line >= 1


@pytest.mark.parametrize("name,n", _instances())
def test_every_benchmark_instance_loads(name, n):
    d, p = instance(name, n)
    domain, problem = load(d, p)
    assert problem.domain_name == domain.name
    assert problem.objects and problem.init
    assert problem.goal.span is not None


def test_logistics_type_hierarchy():
    domain, _ = load(*instance("logistics", 1))
    parents = {t.name: t.parents for t in domain.types}
    assert parents["truck"] == ("vehicle",)
    assert parents["airplane"] == ("vehicle",)
    assert parents["vehicle"] == ("physobj",)
    assert parents["airport"] == ("place",)
    assert parents["physobj"] == ("object",)
    assert [a.name for a in domain.actions][0] == "load-truck"  # lower-cased


def test_logistics_objects_with_several_names_per_type():
    _, problem = load(*instance("logistics", 20))
    types = {o.name: o.types for o in problem.objects}
    assert types["apt4"] == types["apt1"] == ("airport",)
    assert types["obj11"] == ("package",)


def test_satellite_time_duration_is_a_fluent():
    domain, problem = load(*instance("satellite-time", 1))
    turn = next(a for a in domain.actions if a.name == "turn_to")
    assert isinstance(turn, m.DurativeAction)
    (dur,) = turn.duration
    assert dur.op == "="
    assert dur.value == m.FluentRef("slew_time", (m.Variable("?d_prev"), m.Variable("?d_new")))
    assert turn.conditions[0].when == "start"
    assert turn.conditions[1].when == "all"
    assert {e.when for e in turn.effects} == {"start", "end"}
    assert all(isinstance(e, m.TimedEffect) for e in turn.effects)
    assert problem.numeric_init[0].value == pytest.approx(5.9)


def test_satellite_time_simple_constant_duration():
    domain, _ = load(*instance("satellite-time-simple", 1))
    switch_on = next(a for a in domain.actions if a.name == "switch_on")
    assert switch_on.duration[0].value == m.Number(2.0)


def test_satellite_numeric_metric_and_effects():
    domain, problem = load(*instance("satellite-numeric", 1))
    assert problem.metric == m.Metric("minimize", m.FluentRef("fuel-used"))
    turn = next(a for a in domain.actions if a.name == "turn_to")
    ops = [e.op for e in turn.effects if isinstance(e, m.NumericEffect)]
    assert ops == ["decrease", "increase"]
    cmp = turn.precondition.parts[2]
    assert isinstance(cmp, m.Comparison) and cmp.op == ">="
    fuel = {n.fluent.args[0].name: n.value for n in problem.numeric_init
            if n.fluent.function == "fuel"}
    assert fuel == {"satellite0": 112.0}
    slews = [n.value for n in problem.numeric_init if n.fluent.function == "slew_time"]
    assert 18.17 in slews


def test_gripper_untyped_parameters_are_objects():
    domain, _ = load(*instance("gripper", 1))
    move = next(a for a in domain.actions if a.name == "move")
    assert [p.types for p in move.parameters] == [("object",), ("object",)]
    assert domain.types == ()


def test_blocks_uppercase_names_are_lower_cased_with_original_in_span():
    domain, problem = load(*instance("blocks", 20))
    assert domain.name == "blocks"
    atom = problem.init[0]
    assert atom.predicate == "clear"
    assert atom.span.source_line().lstrip().startswith("(:INIT (CLEAR C)")
