"""The restated task (planner/grounding/restate.py) and the per-actions
memos it shares: relaxed reachability as the grounder computes it, the
guards, and the direct reads/writes against their definition."""

from __future__ import annotations

import dataclasses

import numpy as np
import pytest

from planner import api
from planner.ga import GAConfig
from planner.grounding.interference import (_reads_writes_by_touch, commuting_fluents,
                                            reads_writes)
from planner.grounding.restate import forget, relaxed_reachable, restate, shared
from planner.grounding.task import tables_of
from tests.conftest import ROOT, instance

CASES = [("underwater.pddl", "underwater/case-study.pddl"),
         ("underwater-windows.pddl", "underwater/case-study-windows.pddl"),
         ("briefcase.pddl", "briefcase/p01.pddl"), ("briefcase.pddl", "briefcase/p02.pddl"),
         ("blocksworld.pddl", "blocksworld/p01.pddl")]


def _load(d: str, p: str):
    return api.load(ROOT / "domains" / d, ROOT / "problems" / p)


@pytest.mark.parametrize("d,p", CASES)
def test_reads_writes_is_the_union_of_the_touches(d, p):
    task = _load(d, p).task
    for a in task.actions:
        assert reads_writes(task, a) == _reads_writes_by_touch(task, a)


@pytest.mark.parametrize("bench", ["satellite-time", "satellite-numeric", "logistics",
                                   "gripper"])
def test_reads_writes_on_benchmarks(bench):
    task = api.load(*instance(bench, 1)).task
    for a in task.actions:
        assert reads_writes(task, a) == _reads_writes_by_touch(task, a)


@pytest.mark.parametrize("d,p", CASES)
def test_relaxed_reachability_is_the_grounders(d, p):
    """From the initial state every fact the grounder reached (all but
    unreachable goal facts) is reached, and nothing else (timed literals'
    facts aside: restate leaves such problems to the grounder)."""
    task = _load(d, p).task
    if task.timed is not None:
        pytest.skip("timed initial literals: not restated")
    reached = relaxed_reachable(task, task.init)
    goal_only = {int(i) for g in task.goal for i in g.pos} | {
        int(i) for g in task.goal for i in g.neg}
    added = set()
    for a in task.actions:
        for e in (a.start_effect, a.end_effect):
            added |= set(e.add.tolist())
            for ce in e.conditional:
                added |= set(ce.effect.add.tolist())
    for i in range(task.num_facts):
        if i not in goal_only:
            assert reached[i], task.fact_name(i)
        elif reached[i]:
            assert task.init[i] or i in added


def test_restate_with_its_own_problem_is_the_task():
    loaded = _load("underwater.pddl", "underwater/case-study.pddl")
    t = restate(loaded.task, loaded.domain, loaded.problem, loaded.problem)
    assert t is not None and t.actions is loaded.task.actions and shared(t) is not None
    assert np.array_equal(t.init, loaded.task.init)
    assert np.array_equal(t.init_values, loaded.task.init_values, equal_nan=True)
    assert [list(g.pos) for g in t.goal] == [list(g.pos) for g in loaded.task.goal]
    assert t.metric.text == loaded.task.metric.text


def test_restate_refuses_an_unreachable_goal_and_new_objects():
    """A goal the state cannot reach ignoring deletes is left to the
    grounder (its diagnosis says why); so is a problem with another object."""
    from planner.pddl import model as m

    loaded = _load("underwater.pddl", "underwater/case-study.pddl")
    p = loaded.problem
    # nothing but the statics: no AUV is anywhere, nothing can move
    statics = tuple(a for a in p.init if a.predicate in ("area-at", "poi-at"))
    assert restate(loaded.task, loaded.domain, p, dataclasses.replace(p, init=statics)) is None
    more = dataclasses.replace(p, objects=p.objects + (m.TypedName("extra", ("poi",)),))
    assert restate(loaded.task, loaded.domain, p, more) is None


def test_derived_tables_belong_to_the_actions_not_the_frozen_task():
    """Solving, validating and restating write nothing into a GroundTask:
    what is derived from its actions (the index, the commuting fluents, the
    relaxed reachability, the re-plan dict) is in the tables its actions
    tuple owns, shared by the restated task, and ``forget`` clears them."""
    loaded = _load("underwater-windows.pddl", "underwater/case-study-windows.pddl")
    task = loaded.task
    fields = {f.name for f in dataclasses.fields(task)}
    index, commuting = task.action_index(), commuting_fluents(task)
    assert task.action_index() is index and commuting_fluents(task) is commuting
    outcome = api.solve(loaded, GAConfig(population=20, generations=5), seed=0)
    assert outcome.scheduled is not None      # scheduled (timed windows) and validated
    assert set(vars(task)) == fields
    assert set(vars(task.timed)) == {f.name for f in dataclasses.fields(task.timed)}

    plain = _load("underwater.pddl", "underwater/case-study.pddl")
    t = restate(plain.task, plain.domain, plain.problem, plain.problem)
    assert tables_of(t) is tables_of(plain.task) and shared(t) is shared(plain.task)
    index = t.action_index()
    assert plain.task.action_index() is index
    forget(t)
    assert shared(plain.task) is None and plain.task.action_index() is not index
    assert set(vars(t)) == fields
