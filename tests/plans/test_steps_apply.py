"""StepsApply, the validator's incremental entry point for the scheduler:
its verdict on a plan that grows and whose steps move, call after call, is
validate()'s (valid or GOAL) on the same plan, on real PDDL missions."""

from __future__ import annotations

from dataclasses import replace
from pathlib import Path

import numpy as np
import pytest

from planner import api
from planner.generate import mission_pddl, random_mission, witness_plan
from planner.plans.plan import Plan
from planner.plans.planfile import parse_plan, read_plan
from planner.plans.validate import FailureReason, StepsApply, validate

from ..conftest import instance

ROOT = Path(__file__).resolve().parents[2]
UW_DOMAIN = ROOT / "domains" / "underwater.pddl"


def _case_study():
    loaded = api.load(UW_DOMAIN, ROOT / "problems" / "underwater" / "case-study.pddl")
    return loaded.task, read_plan(ROOT / "problems" / "underwater" / "case-study.plan")


def _generated(tmp_path):
    m = random_mission(3, 8, rng=np.random.default_rng(2), seed=2)
    prob = tmp_path / "uw.pddl"
    prob.write_text(mission_pddl(m))
    return api.load(UW_DOMAIN, prob).task, parse_plan(witness_plan(m))


def _satellite():
    from planner.plans.schedule import schedule
    loaded = api.load(*instance("satellite-time-simple", 2))
    ref = read_plan(ROOT / "tests" / "fixtures" / "plans" / "satellite-time-simple-2.plan")
    table = loaded.task.action_index()
    seq = [table[(s.name, s.args)][0] for s in sorted(ref.steps, key=lambda s: s.start)]
    return loaded.task, schedule(loaded.task, seq)       # satellites in parallel


def _applies(task, steps, reasons: set) -> bool:
    order = sorted(range(len(steps)), key=lambda k: (steps[k].start, k))
    v = validate(task, Plan(tuple(steps[k] for k in order), temporal=True))
    reasons.add(v.reason)
    return v.valid or v.reason is FailureReason.GOAL


#: the faults each case must meet (the underwater domain has no over-all
#: condition; satellite's take_image holds its pointing over all)
CASES = {"case-study": {FailureReason.PRECONDITION},
         "generated": {FailureReason.PRECONDITION},
         "satellite": {FailureReason.PRECONDITION, FailureReason.INVARIANT}}


@pytest.mark.parametrize("which", sorted(CASES))
def test_incremental_verdicts_are_validate_verdicts(which, tmp_path):
    task, plan = {"case-study": _case_study, "satellite": _satellite,
                  "generated": lambda: _generated(tmp_path)}[which]()
    rest = sorted(plan.steps, key=lambda s: s.start)
    rng = np.random.default_rng(7)
    check = StepsApply(task)
    steps: list = []
    seen = {True: 0, False: 0}
    reasons: set = set()
    for _ in range(150):
        op = rng.integers(7)
        if (op <= 1 or not steps) and len(steps) < len(rest):
            steps.append(rest[len(steps)])                      # grow, as the scheduler does
        elif op == 2 and steps:
            steps.pop()
        elif steps:
            k = int(rng.integers(len(steps)))
            s = steps[k]
            times = [t for x in steps for t in (x.start, x.start + (x.duration or 0.0))]
            new = {3: s.start + float(rng.choice([0.0005, 0.001, 0.0011, -0.0005, 0.01])),
                   4: float(rng.choice(times)),                 # onto another event: mutex?
                   5: max(0.0, s.start + float(rng.normal(0, 300))),
                   6: float(rng.choice([x.start + (x.duration or 0.0) / 2 for x in steps]))
                   }[int(op)]                                   # into another's interval
            steps[k] = replace(s, start=round(new, 4))
            if rng.random() < 0.5:                              # and back, sometimes
                got = check(steps)
                assert got == _applies(task, steps, reasons)
                seen[got] += 1
                steps[k] = s
        got = check(steps)
        assert got == _applies(task, steps, reasons), [str(s) for s in steps]
        seen[got] += 1
    assert seen[True] >= 10 and seen[False] >= 10, seen
    assert CASES[which] <= reasons, reasons


def test_a_step_running_across_the_resumed_happening_keeps_its_invariant():
    """Turning a satellite away in the middle of its take_image, after a call that
    simulated the whole plan: the image's over-all pointing fails, although the
    simulation resumes after the image started."""
    task, plan = _satellite()
    steps = sorted(plan.steps, key=lambda s: s.start)
    check = StepsApply(task)
    assert check(steps)
    k, image = next((k, s) for k, s in enumerate(steps) if s.name == "take_image"
                    and any(t.name == "turn_to" and t.args[0] == s.args[0]
                            for t in steps[k + 1:]))
    j = next(j for j in range(k + 1, len(steps))
             if steps[j].name == "turn_to" and steps[j].args[0] == image.args[0])
    moved = list(steps)
    moved[j] = replace(steps[j], start=image.start + image.duration / 2)
    reasons: set = set()
    assert not _applies(task, moved, reasons) and FailureReason.INVARIANT in reasons
    assert not check(moved)
    assert check(steps)
