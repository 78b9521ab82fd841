"""Following a mission (planner monitor, api.Monitor): timed events, the
checks, the re-plans, the executed timeline, the mission that cannot be
completed.  Every plan the monitor goes on with is checked with VAL against
the state written for it."""

from __future__ import annotations

import json

import pytest

from planner import api
from planner.api.monitor import Monitor, makespan
from planner.cli import main
from planner.ga import GAConfig
from planner.pddl.event import parse_events, read_events
from planner.plans.planfile import format_plan, read_plan
from tests.conftest import ROOT, run_val

UW = ROOT / "problems" / "underwater"
DOMAIN, PROBLEM, PLAN = ROOT / "domains" / "underwater.pddl", UW / "case-study.pddl", \
    UW / "case-study.plan"
WDOMAIN, WPROBLEM, WPLAN = ROOT / "domains" / "underwater-windows.pddl", \
    UW / "case-study-windows.pddl", UW / "case-study-windows.plan"
#: re-plans stop at their first valid plan: the tests check what the monitor
#: does with a plan, not how good the search makes it in a budget
FIRST = GAConfig(stop_when_feasible=True)


def _val_on_state(domain, check, tmp_path, name):
    state = tmp_path / f"{name}.pddl"
    state.write_text(check.state_text)
    return run_val(domain, state, format_plan(check.plan))


@pytest.fixture(scope="module")
def mission():
    """The case study through events/mission.pddl, event by event (as a
    program feeding them live would), with the checks kept."""
    m = Monitor(api.load(DOMAIN, PROBLEM), read_plan(PLAN), budget=30.0, config=FIRST)
    checks = [m.event(e.at, e) for e in read_events(UW / "events" / "mission.pddl")]
    return checks, m.finish()


def test_each_kind_of_event_is_checked_and_the_mission_completed(mission, tmp_path):
    checks, result = mission
    longer, lost, battery, target = checks
    # auv1's longer transit: the plan holds once its next steps wait for it
    assert longer.holds and longer.delayed and not longer.replanned
    auv1 = [s for s in longer.plan.steps if s.args[0] == "auv1"]
    assert min(s.start for s in auv1) >= 0.5 * 961.333 + 961.333 - 700 - 1e-6
    # auv2 lost: its scan cannot start, the others take its survey
    assert not lost.holds and lost.replanned and "auv2" in lost.reason
    assert not any(s.args[0] == "auv2" for s in lost.plan.steps)
    # a new target: the plan misses its goals, a re-plan reaches them
    assert not target.holds and target.replanned and "pipe-b" in target.reason
    assert any(s.args[1:2] == ("pipe-b",) for s in target.plan.steps)
    assert battery.plan is not None
    for k, c in enumerate(checks):
        verdict = _val_on_state(DOMAIN, c, tmp_path, f"state-{k}")
        assert verdict.valid, verdict.output
    assert result.completed and result.log()["completed"]
    assert result.log()["replans"] == 2


def test_the_timeline_is_what_ran_in_mission_time(mission):
    checks, result = mission
    steps = result.timeline
    assert [s.start for s in steps] == sorted(s.start for s in steps)
    # the longer transit ran for 1.5 times its planned 961.333
    transit = next(s for s in steps if s.label == "(goto-below-surface auv1 base site-a)")
    assert transit.duration == pytest.approx(1.5 * 961.333)
    # nothing of auv2 starts after it was lost at 800
    assert all(s.start < 800 for s in steps if s.args[0] == "auv2")
    # the last plan's steps ran, moved to mission time
    last = checks[-1]
    assert result.end == pytest.approx(last.at + makespan(last.plan), abs=1e-6)
    assert len(result.segments) == 1 + len(checks)


def test_a_mission_that_cannot_be_completed_stops_and_says_why(tmp_path, capsys):
    out = tmp_path / "out"
    code = main(["monitor", str(WDOMAIN), str(WPROBLEM), str(WPLAN), "--events",
                 str(UW / "events" / "windows-closed.pddl"), "--out", str(out), "--no-chart"])
    assert code == 1
    text = capsys.readouterr().out
    assert "event 1 at 1020: the plan holds (a busy vehicle's next steps wait for it)" in text
    assert "event 2 at 1030: the plan no longer holds and no plan was found" in text
    log = json.loads((out / "log.json").read_text())
    assert not log["completed"] and log["stopped_at"] == 1030
    assert "(data-sent area-c) is unreachable" in log["checks"][1]["reason"]
    # the state at each event was written; the executed steps end with the
    # ones running at 1030 (they finish)
    assert (out / "state-1.pddl").is_file() and (out / "state-2.pddl").is_file()
    assert not (out / "plan-2.plan").exists()
    timeline = read_plan(out / "timeline.plan")
    assert max(s.start for s in timeline.steps) < 1030


def test_cli_writes_every_plan_the_log_and_the_chart(tmp_path, capsys):
    out = tmp_path / "out"
    events = tmp_path / "events.pddl"
    events.write_text((UW / "events" / "auv-lost.pddl").read_text()
                      .replace("(:event", "(:event :at 1000", 1))
    code = main(["monitor", str(DOMAIN), str(PROBLEM), str(PLAN), "--events", str(events),
                 "--out", str(out), "--budget", "4"])
    assert code == 0
    assert "event 1 at 1000: the plan no longer holds" in capsys.readouterr().out
    for name in ("plan-0.plan", "plan-1.plan", "state-1.pddl", "timeline.plan", "log.json",
                 "mission.png"):
        assert (out / name).is_file(), name
    verdict = run_val(DOMAIN, out / "state-1.pddl", (out / "plan-1.plan").read_text())
    assert verdict.valid, verdict.output
    log = json.loads((out / "log.json").read_text())
    assert log["checks"][0]["replanned"] and log["checks"][0]["first_plan_seconds"] is not None
    assert {e["agent"] for e in log["timeline"]} >= {"auv1", "auv3"}


@pytest.mark.parametrize("text,fragment,line,column", [
    ("(:event (scale-up (battery auv1) 0.7))", "needs its time", 1, 1),
    ("(:event :at 900 (scale-up (battery auv1) 0.7))\n(:event :at 800)",
     "not in time order: 800 after 900", 2, 1),
    ("(:event :at 10 (:longer (take-image auv1 wreck-a site-a) 0.5))",
     "a factor of at least 1", 1, 58),
])
def test_bad_scripts_are_refused_at_their_position(text, fragment, line, column):
    from planner.errors import PDDLSyntaxError

    with pytest.raises(PDDLSyntaxError) as info:
        parse_events(text, "events.pddl")
    assert fragment in info.value.message
    assert (info.value.span.line, info.value.span.column) == (line, column)


def test_a_longer_step_that_is_not_running_is_bad_input(tmp_path, capsys):
    events = tmp_path / "events.pddl"
    events.write_text("(:event :at 100\n  (:longer (take-image auv5 anchor-e site-e) 1.5))\n")
    code = main(["monitor", str(DOMAIN), str(PROBLEM), str(PLAN), "--events", str(events),
                 "--out", str(tmp_path / "out")])
    assert code == 2
    err = capsys.readouterr().err
    assert "events.pddl:2:3" in err and "is not running at 100" in err


def test_replan_refuses_a_monitors_longer_step(tmp_path, capsys):
    event = tmp_path / "event.pddl"
    event.write_text("(:event (:longer (take-image auv5 anchor-e site-e) 1.5))\n")
    code = main(["replan", str(DOMAIN), str(PROBLEM), str(PLAN), "--at", "800", "--event",
                 str(event), "-o", str(tmp_path / "new.plan")])
    assert code == 2
    err = capsys.readouterr().err
    assert "event.pddl:1:9" in err and "for planner monitor's scripts" in err
    assert not (tmp_path / "new.plan").exists()
