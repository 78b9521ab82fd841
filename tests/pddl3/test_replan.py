"""Re-planning and monitoring a PDDL 3 mission (issue 28): the state at T
is a PDDL 3 problem of its own, with the problem's preferences and
constraints (their clock times moved by -T, windows already past left
out) and the counters of the violations starting at 0 there, so that VAL
on the state file and the project's validator judge the new plan alike.
Seeded searches limited by generations, on IPC-2006 instances and their
plans in tests/pddl3/plans."""

from __future__ import annotations

import json
from pathlib import Path

import pytest

from planner import api
from planner.cli import main
from planner.ga import GAConfig
from planner.pddl import model as m
from planner.pddl.event import parse_event
from planner.pddl.parser import parse_problem
from planner.plans.execute import shift_constraints
from planner.plans.planfile import format_plan, read_plan
from tests.conftest import ipc_extra, run_val

PLANS = Path(__file__).parent / "plans"
SMALL = GAConfig(population=60, generations=40)


def _replanned(variant: str, at: float, event: str, **options):
    d, p = ipc_extra(variant, 1)
    loaded = api.load(d, p)
    plan = read_plan(PLANS / f"{variant.split('/')[1]}-1.plan")
    out = api.replan(loaded, plan, at, event=parse_event(event, "event.pddl"), config=SMALL,
                     seed=1, **options)
    return d, out


def test_preferences_are_carried_and_counted_from_the_state(tmp_path):
    """tpp-preferences-complex: the market sells 10 fewer of goods3 at T=1;
    the new plan's metric counts the violations from T on, as VAL does on
    the state file (whose (is-violated p) counters are no functions: they
    are not written)."""
    d, out = _replanned("ipc-2006/tpp-preferences-complex", 1.0,
                        "(:event (decrease (on-sale goods3 market1) 10))")
    assert "is-violated" not in out.state_text.split("(:metric")[0]
    assert "(preference p0a (sometime-before" in out.state_text
    assert out.solved, out.validation.message
    state = tmp_path / "state.pddl"
    state.write_text(out.state_text)
    verdict = run_val(d, state, format_plan(out.scheduled))
    assert verdict.valid, verdict.output
    assert verdict.value == pytest.approx(out.validation.metric, abs=1e-6)


def test_hard_constraints_read_the_shifted_clock(tmp_path):
    """trucks-time-constraints at T=1100, the running drive aborted and the
    truck put at l3: the two deliveries due by 919.7 are history (left
    out), the third's deadline 1813.7 is 713.7 from the state, and the new
    plan keeps it for VAL too."""
    d, out = _replanned("ipc-2006/trucks-time-constraints", 1100.0, "(:event (at truck1 l3))",
                        abort_running=True)
    assert "(within 713.7 (delivered package3 l2))" in out.state_text
    assert "919.7" not in out.state_text
    assert out.solved and not out.validation.constraints_broken, out.validation.message
    state = tmp_path / "state.pddl"
    state.write_text(out.state_text)
    verdict = run_val(d, state, format_plan(out.scheduled))
    assert verdict.valid, verdict.output
    # the state file reads back with the constraints it was written from
    problem = parse_problem(out.state_text, "state.pddl", domain=out.state.domain)
    assert [(c.op, c.times) for c in problem.constraints] == [("within", (713.7,))]


def test_windows_move_with_the_clock():
    f = m.Atom("p", ())
    cs = (m.Trajectory("hold-during", (f,), (5.0, 20.0)), m.Trajectory("hold-during", (f,), (1.0, 8.0)),
          m.Trajectory("hold-after", (f,), (3.0,)), m.Trajectory("always-within", (f, f), (4.0,)),
          m.Trajectory("within", (f,), (12.0,)), m.Trajectory("sometime", (f,)))
    shifted = shift_constraints(cs, 10.0)
    assert [(c.op, c.times) for c in shifted] == [
        ("hold-during", (0.0, 10.0)),          # open at T: from the state on
        ("hold-after", (0.0,)),                # (hold-during 1 8) has passed: left out
        ("always-within", (4.0,)),             # a delay, not a clock time
        ("within", (2.0,)), ("sometime", ())]
    # a preference whose every part has passed keeps its name, with nothing to violate
    pref = shift_constraints((m.ConstraintPreference("late", (m.Trajectory("within", (f,), (2.0,)),)),), 10.0)
    assert pref[0].name == "late" and pref[0].parts[0].op == "always"
    assert pref[0].parts[0].formulas == (m.Or((f, m.Not(f))),)


def test_monitor_runs_a_constrained_mission_to_its_end(tmp_path, capsys):
    """planner monitor on trucks-time-constraints: the truck is found at l3
    at 1100; the re-plan's plan is VAL-valid on its state file, and the
    mission's timeline delivers by the original deadline (VAL cannot check
    the timeline on the original problem: the event moved the truck)."""
    d, p = ipc_extra("ipc-2006/trucks-time-constraints", 1)
    events = tmp_path / "events.pddl"
    events.write_text("(:event :at 1100 (not (at truck1 l1)) (at truck1 l3))\n")
    out = tmp_path / "out"
    code = main(["monitor", str(d), str(p), str(PLANS / "trucks-time-constraints-1.plan"),
                 "--events", str(events), "--out", str(out), "--no-chart", "--budget", "4"])
    assert code == 0, capsys.readouterr().out
    log = json.loads((out / "log.json").read_text())
    assert log["completed"] and log["checks"][0]["replanned"]
    verdict = run_val(d, out / "state-1.pddl", (out / "plan-1.plan").read_text())
    assert verdict.valid, verdict.output
    # in mission time the third delivery still comes by the original deadline
    timeline = read_plan(out / "timeline.plan")
    last = next(s for s in timeline.steps if s.label == "(deliver package3 l2)")
    assert last.start + last.duration <= 1813.7
