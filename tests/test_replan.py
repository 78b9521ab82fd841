"""Re-planning (planner replan, api.replan): the state at T, events, the
warm-started search, the unchanged plan, bad event files.  Every new plan
is checked with VAL against the state file written for it."""

from __future__ import annotations

import dataclasses

import numpy as np
import pytest

from planner import api
from planner.cli import main
from planner.ga import GAConfig
from planner.pddl.event import parse_event, read_event
from planner.plans.planfile import format_plan, read_plan
from planner.api.replanning import HOLD_EPSILON, ReplanOptions, replan, state_at
from tests.conftest import ROOT, run_val

DOMAIN = ROOT / "domains" / "underwater.pddl"
PROBLEM = ROOT / "problems" / "underwater" / "case-study.pddl"
PLAN = ROOT / "problems" / "underwater" / "case-study.plan"
EVENTS = ROOT / "problems" / "underwater" / "events"
SMALL = GAConfig(population=30, generations=15)
MID = 1000.0     # mid-mission: 4 steps done, 7 running, 16 to come (makespan 2838)


@pytest.fixture(scope="module")
def loaded():
    return api.load(DOMAIN, PROBLEM)


@pytest.fixture(scope="module")
def plan():
    return read_plan(PLAN)


def _val_on_state(outcome, tmp_path):
    state = tmp_path / "state.pddl"
    state.write_text(outcome.state_text)
    return run_val(DOMAIN, state, format_plan(outcome.scheduled))


def test_unchanged_plan_is_returned_at_once(loaded, plan, tmp_path):
    out = replan(loaded, plan, MID)
    assert out.unchanged and out.solved and out.search is None
    assert len(out.scheduled.steps) == 16 and min(s.start for s in out.scheduled.steps) >= 0
    # the same steps as the old plan's rest, moved by -T
    rest = [(s.name, s.args, round(s.start - MID, 3)) for s in plan.steps if s.start >= MID]
    assert [(s.name, s.args, round(s.start, 3)) for s in out.scheduled.steps] == rest
    assert _val_on_state(out, tmp_path).valid


def test_options_as_an_object_or_as_keywords(loaded, plan):
    """``replan(loaded, plan, T, ReplanOptions(...))`` is the keyword call;
    keywords given too override the object's; an unknown one is refused."""
    opts = ReplanOptions(abort_running=True, state_file="mid.pddl")
    by_object = replan(loaded, plan, MID, opts, abort_running=False)
    by_keywords = replan(loaded, plan, MID, state_file="mid.pddl")
    assert by_object.unchanged and by_keywords.unchanged
    assert by_object.state_text == by_keywords.state_text
    assert not by_object.execution.aborted and not by_keywords.execution.aborted
    with pytest.raises(TypeError, match="speed"):
        replan(loaded, plan, MID, speed=2)


def test_at_zero_keeps_the_whole_plan(loaded, plan):
    ex, state, _text = state_at(loaded, plan, 0.0)
    assert not ex.finished and not ex.running and len(ex.remaining) == len(plan)
    assert np.array_equal(state.task.init, loaded.task.init)
    assert replan(loaded, plan, 0.0).unchanged


def test_beyond_the_makespan_the_goal_holds(loaded, plan, tmp_path):
    out = replan(loaded, plan, 5000.0)
    assert out.unchanged and out.solved and not out.scheduled.steps
    assert len(out.execution.finished) == len(plan)
    assert _val_on_state(out, tmp_path).valid


def test_abort_running_keeps_start_effects(loaded, plan):
    ex, state, text = state_at(loaded, plan, MID, abort_running=True)
    text = text.split("(:goal")[0]
    assert len(ex.running) == 7 and ex.aborted and not ex.busy
    # auv1 was half-way through its scan of area-a: the scan's start took its
    # motion, its end never came
    assert "(motion-free auv1)" not in text and "(scanned area-a)" not in text
    finished = state_at(loaded, plan, MID)[2].split("(:goal")[0]
    assert "(scanned area-a)" in finished and "(motion-free auv1)" in finished


def test_auv_lost_mid_mission_cli(tmp_path):
    out, state, chart = tmp_path / "new.plan", tmp_path / "state.pddl", tmp_path / "chart.png"
    code = main(["replan", str(DOMAIN), str(PROBLEM), str(PLAN), "--at", str(MID),
                 "--event", str(EVENTS / "auv-lost.pddl"), "-o", str(out),
                 "--state-out", str(state), "--gantt", str(chart),
                 "--population", "20", "--generations", "8", "--seed", "1"])
    assert code == 0
    new = read_plan(out)
    assert new.steps and not any("auv2" in s.args for s in new.steps)
    assert "(at auv2 base)" not in state.read_text().split("(:goal")[1]
    assert run_val(DOMAIN, state, out.read_text()).valid
    assert chart.stat().st_size > 0


def test_battery_lower_new_plan_is_valid(loaded, plan, tmp_path):
    ex, _state, _t = state_at(loaded, plan, MID)
    out = replan(loaded, plan, MID, event=read_event(EVENTS / "battery-low.pddl"),
                 config=SMALL, seed=1)
    level = float(ex.state.values[loaded.task.fluents.index(("battery", ("auv1",)))])
    assert f"(= (battery auv1) {round(0.7 * level, 6)!r}" in out.state_text or \
        f"(= (battery auv1) {0.7 * level!r})" in out.state_text
    assert out.solved and _val_on_state(out, tmp_path).valid


def test_new_take_image_task(loaded, plan, tmp_path):
    out = replan(loaded, plan, MID, event=read_event(EVENTS / "new-target.pddl"),
                 config=SMALL, seed=1)
    assert not out.unchanged and out.solved
    assert any(s.name == "take-image" and "pipe-b" in s.args for s in out.scheduled.steps)
    assert _val_on_state(out, tmp_path).valid
    # agents busy at T (their running steps finish) start nothing before those end
    for agent, end in out.execution.busy:
        starts = [s.start for s in out.scheduled.steps if (s.agent or s.args[0]) == agent]
        assert all(t >= end + HOLD_EPSILON - 1e-6 for t in starts)


def test_bad_event_file_position_and_exit_2(tmp_path, capsys):
    bad = tmp_path / "bad.pddl"
    bad.write_text("(:event\n  (not (motion-free auv1))\n  (= (battery auv9) 40))\n")
    code = main(["replan", str(DOMAIN), str(PROBLEM), str(PLAN), "--at", "10",
                 "--event", str(bad), "-o", str(tmp_path / "x.plan"),
                 "--state-out", str(tmp_path / "s.pddl")])
    err = capsys.readouterr().err
    assert code == 2 and f"{bad}:3:15: undefined object 'auv9'" in err
    assert "Traceback" not in err and not list(tmp_path.glob("*.plan"))
    assert not (tmp_path / "s.pddl").exists()
    bad.write_text("(:event\n  (:remove-goal (at auv1 site-a)))\n")
    assert main(["replan", str(DOMAIN), str(PROBLEM), str(PLAN), "--at", "10",
                 "--event", str(bad)]) == 2
    assert f"{bad}:2:17: the goal has no conjunct (at auv1 site-a)" in capsys.readouterr().err


def test_event_syntax_error_has_its_position():
    with pytest.raises(Exception) as exc:
        parse_event("(:event\n  (at 10 (motion-free auv1)))", "ev.pddl")
    assert str(exc.value).startswith("ev.pddl:2:3:")


def test_written_problem_reads_back_the_same(loaded):
    from planner.pddl.parser import parse_problem
    from planner.pddl.writer import problem_text

    p = loaded.problem
    back = parse_problem(problem_text(p), "back.pddl", domain=loaded.domain)
    assert {(a.predicate, tuple(t.name for t in a.args)) for a in back.init} == \
        {(a.predicate, tuple(t.name for t in a.args)) for a in p.init}
    assert sorted((n.fluent.function, tuple(t.name for t in n.fluent.args), n.value)
                  for n in back.numeric_init) == \
        sorted((n.fluent.function, tuple(t.name for t in n.fluent.args), n.value)
               for n in p.numeric_init)
    assert problem_text(back) == problem_text(p)


# ------------------------------------------------- the restated task (reuse)
def _names(state):
    """The state task's initial facts, values and goal, by name."""
    t = state.task
    return ({t.facts[i] for i in np.flatnonzero(t.init)},
            {t.fluents[i]: v for i, v in enumerate(t.init_values) if v == v},
            [sorted(t.facts[i] for i in g.pos) for g in t.goal],
            [sorted(t.facts[i] for i in g.neg) for g in t.goal])


@pytest.mark.parametrize("event", [None, "auv-lost", "battery-low"])
def test_restated_task_is_the_grounded_state(loaded, plan, event):
    """Without a new object, the state task is the old one restated (the
    same actions), with the initial state and goal the written state file
    grounds to; a plan valid on one is valid on the other (an invalid one may
    fail for another reason: the restated task keeps actions that can no
    longer apply, where the grounded one has no such action)."""
    ev = read_event(EVENTS / f"{event}.pddl") if event else None
    ex, fast, text = state_at(loaded, plan, MID, event=ev)
    _, slow, text2 = state_at(loaded, plan, MID, event=ev, reuse=False)
    assert fast.task.actions is loaded.task.actions and slow.task.actions is not fast.task.actions
    assert text == text2 and _names(fast) == _names(slow)
    assert fast.unsolvable is None and slow.unsolvable is None
    for p in (ex.remaining, plan):
        a, b = fast.validate(p), slow.validate(p)
        assert a.valid == b.valid
        if a.valid:
            assert round(a.makespan, 6) == round(b.makespan, 6)


def test_an_event_with_a_new_object_extends_the_old_task(loaded, plan):
    """A new object: the old task extended by its bindings
    (grounding/extend.py), the task the written state file grounds to,
    warnings and diagnosis included."""
    from tests.grounding.test_bulk import assert_same

    ev = read_event(EVENTS / "new-target.pddl")
    _, state, text = state_at(loaded, plan, MID, event=ev)
    _, slow, text2 = state_at(loaded, plan, MID, event=ev, reuse=False)
    assert state.task.actions is not loaded.task.actions and text == text2
    assert any(a.name == "take-image" and "pipe-b" in a.args for a in state.task.actions)
    assert_same(dataclasses.replace(state.task, problem_name="x"),
                dataclasses.replace(slow.task, problem_name="x"))
    assert [w.message for w in state.warnings] == [w.message for w in slow.warnings]
    assert state.unsolvable == slow.unsolvable


def test_new_target_on_a_generated_mission_is_val_valid(tmp_path):
    """A generated mission's witness plan re-planned after a new target:
    the state task is extended, not grounded again, and the first plan
    (warm, from the old plan's rest) is VAL-valid against the written state."""
    from planner.generate import mission_pddl, random_mission, witness_plan
    from planner.grounding import grounder
    from planner.plans.planfile import parse_plan

    mission = random_mission(6, 14, rng=np.random.default_rng(3))
    prob = tmp_path / "gen.pddl"
    prob.write_text(mission_pddl(mission))
    gen = api.load(DOMAIN, prob)
    old = parse_plan(witness_plan(mission), "witness")
    ev = parse_event("(:event (:objects poi-new - poi) (poi-at poi-new site2)"
                     " (= (image-time poi-new) 100) (= (data-size poi-new) 160)"
                     " (:add-goal (imaged poi-new) (data-sent poi-new)))", "new")
    at = max(s.start + s.duration for s in old.steps) / 2
    calls = []
    real = grounder._ground
    grounder._ground = lambda *a: calls.append(a) or real(*a)
    try:
        out = replan(gen, old, at, event=ev, config=GAConfig(
            population=40, generations=10, stop_when_feasible=True, polish=False), seed=1)
    finally:
        grounder._ground = real
    assert not calls and out.solved and not out.unchanged
    assert any("poi-new" in s.args for s in out.scheduled.steps)
    state = tmp_path / "state.pddl"
    state.write_text(out.state_text)
    assert run_val(DOMAIN, state, format_plan(out.scheduled)).valid


@pytest.mark.parametrize("text", [
    "(:event (not (poi-at rock-d site-d)))",           # a static fact false
    "(:event (= (velocity auv1) 1))",                   # a static value changed
    "(:event (submerged auv1) (at auv1 site-e))",       # maybe unreachable facts: checked
])
def test_a_changed_static_grounds_again(loaded, plan, text):
    """A static fact or value the grounder folded away is not restated: the
    state is grounded (its actions differ); facts that are reachable are."""
    from planner.grounding.restate import restate

    ev = parse_event(text, "ev.pddl")
    ex, state, _ = state_at(loaded, plan, MID, event=ev)
    _, slow, _ = state_at(loaded, plan, MID, event=ev, reuse=False)
    if "poi-at" in text or "velocity" in text:
        assert state.task.actions is not loaded.task.actions
        assert restate(loaded.task, loaded.domain, loaded.problem, state.problem) is None
    assert _names(state) == _names(slow)


def test_restated_kernel_arrays_are_compiled_arrays(loaded, plan):
    """The kept arrays with a restated task's state and goal are those
    compile_task lays out for it."""
    from planner.ga.sim.compiled import compile_task
    from planner.ga.sim.restated import with_state

    _, a, _ = state_at(loaded, plan, MID, event=read_event(EVENTS / "auv-lost.pddl"))
    _, b, _ = state_at(loaded, plan, 1800.0, event=read_event(EVENTS / "battery-low.pddl"))
    assert a.task.actions is b.task.actions
    got, want = with_state(compile_task(a.task), b.task, None), compile_task(b.task)
    for f in vars(want):
        x, y = getattr(got, f), getattr(want, f)
        assert (np.array_equal(x, y, equal_nan=True) if isinstance(y, np.ndarray)
                else x == y), f


def test_warm_replan_on_the_restated_task_is_val_valid(loaded, plan, tmp_path):
    """The warm re-plan searches the restated task, stops at its first
    valid plan from the seeds (no population built), and that plan is
    valid for VAL against the written state file and on the grounded one."""
    cfg = GAConfig(population=60, generations=10, stop_when_feasible=True, polish=False)
    ev = read_event(EVENTS / "auv-lost.pddl")
    out = replan(loaded, plan, MID, event=ev, config=cfg, seed=2)
    assert out.state.task.actions is loaded.task.actions
    assert out.solved and not out.unchanged and out.first_plan_seconds is not None
    assert out.search.evolution.evaluations < cfg.population      # seeds and repair only
    assert not any("auv2" in s.args for s in out.scheduled.steps)
    assert _val_on_state(out, tmp_path).valid
    _, slow, _ = state_at(loaded, plan, MID, event=ev, reuse=False)
    assert slow.validate(out.scheduled).valid
    cold = replan(loaded, plan, MID, event=ev, config=cfg, seed=2, warm=False)
    assert cold.state.task.actions is not loaded.task.actions
    assert cold.solved and _val_on_state(cold, tmp_path).valid


def test_warm_replan_keeps_improving_when_asked(loaded, plan, tmp_path):
    """Without stop_when_feasible the seeds' first plan is reported at once
    and the run goes on with the whole population."""
    cfg = GAConfig(population=30, generations=6, polish=False)
    seen = []
    out = replan(loaded, plan, MID, event=read_event(EVENTS / "auv-lost.pddl"), config=cfg,
                 seed=3, on_plan=seen.append)
    assert seen and seen[0].generation == 0 and out.search.evolution.generations == 6
    assert out.solved and _val_on_state(out, tmp_path).valid


def test_a_replan_of_a_replan_restates_the_first_task(loaded, plan, tmp_path):
    """The state of a re-plan, re-planned later (a second event): restated
    from the same actions again, and its plan VAL-valid against the second
    state file."""
    cfg = GAConfig(population=30, generations=8, polish=False)
    first = replan(loaded, plan, MID, event=read_event(EVENTS / "auv-lost.pddl"), config=cfg,
                   seed=1)
    assert first.solved
    again = replan(first.state, first.scheduled, 300.0,
                   event=read_event(EVENTS / "battery-low.pddl"), config=cfg, seed=1)
    assert again.state.task.actions is loaded.task.actions
    assert again.solved and _val_on_state(again, tmp_path).valid


def test_nothing_is_kept_for_a_task_never_restated():
    """Only a re-planned task keeps its kernel arrays: a solve keeps none."""
    from planner.grounding.restate import shared

    fresh = api.load(DOMAIN, PROBLEM)
    api.solve(fresh, GAConfig(population=10, generations=1, polish=False))
    assert shared(fresh.task) is None
