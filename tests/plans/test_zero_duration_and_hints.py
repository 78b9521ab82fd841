"""Issue 11 on real files: zero-duration actions are planned with [0.000], and
`planner validate` counts steps as its message does, reports no makespan for
an invalid plan, and hints where VAL users stumble."""

from __future__ import annotations

import json
import re
from pathlib import Path

import pytest

from planner import api
from planner.cli import main
from planner.plans.planfile import format_plan
from planner.plans.schedule import schedule
from tests.conftest import ROOT, run_val

UMTS = Path("/work/shared/ipc-extra/ipc-2004/umts-temporal-strips")
UMTS_D, UMTS_P = UMTS / "domain.pddl", UMTS / "instances" / "instance-1.pddl"
#: a sequence that solves UMTS instance 1; (am ...) has (= ?duration 0)
UMTS_SEQUENCE = ["(trm a1 m1 l1)", "(ct a1 m1 l1)", "(am a1 m1 l1)", "(aeem a1 m1 l1 ae)",
                 "(rrc a1 m1 l1 ae)", "(rab a1 m1 l1 ae)", "(aeei a1 m1 l1 ae)",
                 "(bs a1 m1 l1 ms1 ms2 ae)"]
CASE_D = ROOT / "domains" / "underwater.pddl"
CASE_P = ROOT / "problems" / "underwater" / "case-study.pddl"
CASE_PLAN = (ROOT / "problems" / "underwater" / "case-study.plan").read_text()
#: step 6 of the case-study plan needs (at auv5 site-e), made true by the end
#: of step 5 at 721.000; the reference plan starts it at 721.010
TAKE_IMAGE = "721.010: (take-image auv5 anchor-e site-e)"

needs_umts = pytest.mark.skipif(not UMTS_P.is_file(), reason="ipc-extra UMTS files absent")


def run(capsys, *argv: str) -> tuple[int, str]:
    code = main(list(argv))
    return code, capsys.readouterr().out


@needs_umts
def test_scheduler_keeps_a_zero_duration_and_both_validators_accept():
    """Issue 11, zero-duration actions: the step keeps [0.000] (it used to be
    raised to epsilon, which the duration constraint then refused)."""
    loaded = api.load(UMTS_D, UMTS_P)
    by_label = {a.label: i for i, a in enumerate(loaded.task.actions)}
    plan = schedule(loaded.task, [by_label[s] for s in UMTS_SEQUENCE])
    text = format_plan(plan)
    assert re.search(r"\(am a1 m1 l1\) \[0\.000\]", text), text
    assert loaded.validate(plan).valid, loaded.validate(plan).message
    verdict = run_val(UMTS_D, UMTS_P, text)
    assert verdict.valid, verdict.output


@needs_umts
def test_planner_solve_plans_umts_instance_1_and_val_accepts(capsys, tmp_path: Path):
    """Issue 11, zero-duration actions, end to end on the command line."""
    out = tmp_path / "umts.plan"
    code, _ = run(capsys, "solve", str(UMTS_D), str(UMTS_P), "--seed", "0",
                  "--generations", "40", "-o", str(out))
    assert code == 0
    text = out.read_text()
    assert "[0.000]" in text
    verdict = run_val(UMTS_D, UMTS_P, text)
    assert verdict.valid, verdict.output


def _case_plan(tmp_path: Path, start: str) -> Path:
    assert TAKE_IMAGE in CASE_PLAN
    path = tmp_path / f"case-{start}.plan"
    path.write_text(CASE_PLAN.replace(TAKE_IMAGE, f"{start}: (take-image auv5 anchor-e site-e)"))
    return path


def test_validate_json_counts_steps_as_the_message_and_gives_no_makespan(capsys, tmp_path):
    """Issue 11, `validate --json`: "step" is 6 where the message says "Step 6";
    an invalid plan has no makespan."""
    plan = _case_plan(tmp_path, "721.000")
    code, out = run(capsys, "validate", str(CASE_D), str(CASE_P), str(plan), "--json")
    data = json.loads(out)
    assert code == 1 and data["valid"] is False
    assert data["step"] == 6 and data["message"].startswith("Step 6, (take-image auv5")
    assert data["makespan"] is None
    ok = tmp_path / "ok.plan"
    ok.write_text(CASE_PLAN)
    code, out = run(capsys, "validate", str(CASE_D), str(CASE_P), str(ok), "--json")
    data = json.loads(out)
    assert code == 0 and data["step"] is None and data["makespan"] == pytest.approx(2838.481)


def test_hint_when_the_supporter_is_in_the_same_happening(capsys, tmp_path: Path):
    """Issue 11, hint: two steps at one time see the state before the happening."""
    plan = _case_plan(tmp_path, "721.000")
    code, out = run(capsys, "validate", str(CASE_D), str(CASE_P), str(plan))
    assert code == 1
    assert "Step 6, (take-image auv5 anchor-e site-e) at time 721.000, cannot start" in out
    assert ("Hint: the end of step 5, (goto-below-surface auv5 base site-e) at time 721.000, "
            "makes (at auv5 site-e) true in the same happening") in out
    assert "see the state before it" in out
    assert not run_val(CASE_D, CASE_P, plan.read_text()).valid


def test_hint_when_the_step_is_a_little_too_early(capsys, tmp_path: Path):
    """Issue 11, hint: a step 0.005 before its supporter's end."""
    plan = _case_plan(tmp_path, "720.995")
    code, out = run(capsys, "validate", str(CASE_D), str(CASE_P), str(plan))
    assert code == 1
    assert ("Hint: the end of step 5, (goto-below-surface auv5 base site-e) at time 721.000, "
            "makes (at auv5 site-e) true only 0.005 later; start this step at least the "
            "tolerance 0.01 after it.") in out
    assert not run_val(CASE_D, CASE_P, plan.read_text()).valid
    far = _case_plan(tmp_path, "720.000")      # a real fault, not a rounding slip: no hint
    code, out = run(capsys, "validate", str(CASE_D), str(CASE_P), str(far))
    assert code == 1 and "Hint" not in out
