"""schedule(): earliest starts keep interfering steps ordered; the temporal
plans it writes are valid for our validator and for VAL."""

from __future__ import annotations

import numpy as np
import pytest

from planner.ga import GAConfig, evolve
from planner.plans.planfile import format_plan
from planner.plans.schedule import parallel_layers, plan_of, schedule
from planner.plans.validate import FailureReason, validate

from ..conftest import instance
from .tasks import robots_task, rover_task


def _executes(task, plan) -> bool:
    """Every step applies (the goal may be unreached: these are fragments)."""
    v = validate(task, plan)
    return v.valid or v.reason is FailureReason.GOAL


def _idx(task, *labels):
    table = task.action_index()
    out = []
    for lab in labels:
        name, *args = lab.split()
        out.append(table[(name, tuple(args))][0])
    return out


def test_independent_agents_act_in_parallel_and_dependent_steps_wait():
    task = rover_task()
    seq = _idx(task, "navigate u1 p0 p1", "sample u2 p2", "sample u1 p1", "unload u2 p2")
    plan = schedule(task, seq, ["u1", "u2", "u1", "u2"], epsilon=0.01)
    assert plan.temporal
    by = {s.label: s for s in plan.steps}
    assert by["(navigate u1 p0 p1)"].start == 0.0 and by["(navigate u1 p0 p1)"].duration == 5.0
    assert by["(sample u2 p2)"].start == 0.0                      # other agent: parallel
    assert by["(sample u1 p1)"].start == pytest.approx(5.01)      # needs (at u1 p1)
    assert by["(unload u2 p2)"].start == pytest.approx(3.01)      # needs (full u2)
    assert by["(sample u1 p1)"].agent == "u1"
    assert [s.start for s in plan.steps] == sorted(s.start for s in plan.steps)
    v = validate(task, plan)
    assert v.valid, v.message
    assert v.makespan == pytest.approx(8.01)


def test_duration_bounds_use_the_lower_bound():
    task = rover_task()
    plan = schedule(task, _idx(task, "navigate u1 p0 p1", "recharge u1"))
    rec = [s for s in plan.steps if s.name == "recharge"][0]
    assert rec.duration == 5.0 and rec.start == pytest.approx(5.01)   # reads energy u1
    assert _executes(task, plan)


def test_non_interfering_steps_of_one_agent_overlap():
    task = rover_task()
    # u2 samples at p2 (holds the store), u1 independent; u2's navigate reads (at u2 p2),
    # which sample's over-all reads too: read/read does not interfere, but navigate
    # deletes it, so it must wait
    plan = schedule(task, _idx(task, "sample u2 p2", "navigate u2 p2 p1"))
    nav = [s for s in plan.steps if s.name == "navigate"][0]
    assert nav.start == pytest.approx(3.01)
    # two steps of u1 that touch nothing in common overlap
    plan = schedule(task, _idx(task, "sample u1 p0", "recharge u1"))
    assert [s.start for s in plan.steps] == [0.0, 0.0]
    assert _executes(task, plan)


def test_instantaneous_tasks_give_a_sequential_plan_and_layers():
    task = robots_task()
    seq = _idx(task, "pick r1 x a", "light c", "pick r2 y c", "move r1 a b", "drop r1 x b")
    plan = schedule(task, seq)
    assert not plan.temporal and [s.start for s in plan.steps] == [None] * 5
    assert [s.label for s in plan.steps][0] == "(pick r1 x a)"
    # layers: {pick r1 x a, light c}, {pick r2 y c, move r1 a b}, {drop r1 x b}
    assert parallel_layers(task, seq) == 3
    assert _executes(task, plan)


@pytest.mark.parametrize("n", [1, 2, 3])
def test_scheduled_satellite_plans_are_valid_for_val(n, val):
    from planner.grounding import ground
    from planner.pddl import load
    d, p = instance("satellite-time-simple", n)
    task = ground(*load(d, p))
    res = evolve(task, GAConfig(population=200, generations=400, stop_when_feasible=True),
                 rng=np.random.default_rng(n))
    assert res.feasible
    plan = plan_of(res.task, res.actions, res.step_agents, res.start, res.duration)
    starts = [s.start for s in plan.steps]
    assert len(set(starts)) < len(starts) or len(plan) < 3   # some parallelism
    assert validate(task, plan).valid
    verdict = val(d, p, format_plan(plan))
    assert verdict.valid, verdict.output
    assert verdict.value == pytest.approx(validate(task, plan).makespan, abs=0.002)


# ---------------------------------------------------------------- task parallelism

ROOT = __import__("pathlib").Path(__file__).resolve().parents[2]
UW_DOMAIN = ROOT / "domains" / "underwater.pddl"
UW_PROBLEM = ROOT / "problems" / "underwater" / "case-study.pddl"


def _case_study():
    from planner import api
    from planner.plans.planfile import read_plan
    loaded = api.load(UW_DOMAIN, UW_PROBLEM)
    ref = read_plan(ROOT / "problems" / "underwater" / "case-study.plan")
    steps = sorted(ref.steps, key=lambda s: s.start)
    table = loaded.task.action_index()
    return loaded, [table[(s.name, s.args)][0] for s in steps], [s.args[0] for s in steps]


def test_battery_is_a_commuting_fluent_and_satellite_has_none():
    from planner.grounding import ground
    from planner.pddl import load
    from planner.plans.schedule import commuting_fluents
    loaded, _, _ = _case_study()
    task = loaded.task
    names = sorted(task.fluent_name(i) for i in commuting_fluents(task))
    assert names == [f"(battery auv{k})" for k in range(1, 6)]
    d, p = instance("satellite-time-simple", 1)
    assert commuting_fluents(ground(*load(d, p))) == frozenset()


def test_reference_sequence_overlaps_tasks_of_one_auv(val):
    """The case study's reference plan, as a sequence, is scheduled as tightly as it was
    written by hand (2838.481): auv1 scans and photographs at once; the strict rule
    (every task changes the battery) runs them one after the other."""
    loaded, seq, agents = _case_study()
    task = loaded.task
    strict = schedule(task, seq, agents, commuting=False)
    plan = schedule(task, seq, agents)
    vs, v = loaded.validate(strict), loaded.validate(plan)
    assert vs.valid and v.valid, v.message
    assert vs.makespan == pytest.approx(3165.393, abs=0.01)
    assert v.makespan <= 2838.481 + 0.01
    auv1 = sorted((s.start, s.start + s.duration) for s in plan.steps if s.agent == "auv1")
    assert any(b[0] < a[1] for a, b in zip(auv1, auv1[1:]))        # overlap on auv1
    verdict = val(UW_DOMAIN, UW_PROBLEM, format_plan(plan))
    assert verdict.valid, verdict.output
    assert verdict.value == pytest.approx(v.makespan, abs=0.002)


def test_fitness_makespan_uses_the_ordered_rule():
    """The kernel's makespan is that of the ordered rule (ends in sequence order), which
    the validator accepts; the final schedule may only be tighter."""
    from planner.ga import prepare
    from planner.ga.sim.fitness import evaluate
    from planner.plans.schedule import earliest_start
    loaded, seq, agents = _case_study()
    task = loaded.task
    model = prepare(task, GAConfig())
    enc = model.encoding
    genes = []
    for ai, ag in zip(seq, agents):
        genes += [enc.agent_gene(enc.agents.index(ag)), enc.task_gene(int(enc.action_task[ai]))]
    fit = evaluate(model, np.asarray([genes], dtype=np.int32))
    assert fit.feasible[0]
    ordered = earliest_start(task, seq)
    assert fit.makespan[0] == pytest.approx(ordered.makespan, abs=0.05)
    assert fit.makespan[0] < 3165.0
    tm = earliest_start(task, seq, verify=False)
    plan = schedule(task, seq, agents)
    assert loaded.validate(plan).makespan <= tm.makespan + 1e-6
    from planner.plans.schedule import _temporal
    assert loaded.validate(_temporal(task, seq, agents, tm)).valid


@pytest.mark.parametrize("n", [1, 2])
def test_satellite_schedules_are_unchanged_by_the_relaxation(n):
    from planner.grounding import ground
    from planner.pddl import load
    d, p = instance("satellite-time-simple", n)
    task = ground(*load(d, p))
    res = evolve(task, GAConfig(population=100, generations=200, stop_when_feasible=True),
                 rng=np.random.default_rng(n))
    a = schedule(task, res.actions)
    b = schedule(task, res.actions, commuting=False)
    assert a.steps == b.steps and validate(task, a).valid


def test_tables_kept_by_the_caller_give_the_plans_of_fresh_ones():
    """A caller that schedules one task again and again may keep its
    ScheduleTables (the anytime reporter): the plans
    are those of calls that build their own, and the tables keep no task."""
    import gc
    import weakref

    from planner.plans.schedule import ScheduleTables
    loaded, seq, agents = _case_study()
    task = loaded.task
    tables = ScheduleTables.of(task)
    for verify in (False, True):
        kept = schedule(task, seq, agents, verify=verify, tables=tables)
        assert kept == schedule(task, seq, agents, verify=verify)
        assert loaded.validate(kept).valid
    shorter = seq[:len(seq) // 2]
    assert (schedule(task, shorter, agents[:len(shorter)], tables=tables)
            == schedule(task, shorter, agents[:len(shorter)]))
    probe = weakref.ref(task)
    del task, loaded
    gc.collect()
    assert probe() is None and tables.soft       # the tables outlive the task, holding none of it
