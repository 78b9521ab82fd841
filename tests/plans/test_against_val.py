"""Our verdicts against VAL's on real benchmark plans and their corruptions.

The valid plans are the shared fixtures tests/fixtures/plans/<domain>-<n>.plan;
each is corrupted in the ways a planner or a student gets plans wrong (a
dropped step, two steps swapped, a wrong argument, times shifted by a lot or
by less than the tolerance, a wrong duration), and our verdict must equal
VAL's on every variant.
"""

from __future__ import annotations

from dataclasses import replace
from functools import lru_cache
from pathlib import Path

import pytest

from tests.conftest import instance, run_val_many
from planner.grounding import diagnose_instance, ground
from planner.pddl import load
from planner.plans import FailureReason, Plan, format_plan, parse_plan, read_plan, validate

FIXTURES = Path(__file__).resolve().parent.parent / "fixtures" / "plans"
CASES = [(d, n) for d in ("blocks", "gripper", "logistics", "satellite", "satellite-time-simple",
                          "satellite-time", "satellite-numeric") for n in (1, 2)]


@lru_cache(maxsize=None)
def _load(domain: str, n: int):
    d, p = instance(domain, n)
    dom, prob = load(d, p)
    return d, p, dom, prob, ground(dom, prob)


def _steps(plan: Plan, steps) -> Plan:
    return Plan(tuple(steps), temporal=plan.temporal)


def corruptions(plan: Plan, objects: list[str]) -> dict[str, Plan]:
    s = list(plan.steps)
    mid = len(s) // 2
    out = {
        "drop-first": _steps(plan, s[1:]),
        "drop-middle": _steps(plan, s[:mid] + s[mid + 1:]),
        "drop-last": _steps(plan, s[:-1]),
    }
    if plan.temporal:
        # swap the start times of two consecutive steps
        a, b = s[mid - 1], s[mid]
        out["swap"] = _steps(plan, s[:mid - 1] + [replace(a, start=b.start), replace(b, start=a.start)]
                             + s[mid + 1:])
    else:
        out["swap"] = _steps(plan, s[:mid - 1] + [s[mid], s[mid - 1]] + s[mid + 1:])
    # a wrong argument: the first argument of the middle step replaced by another object
    step = s[mid]
    other = next((o for o in objects if o not in step.args), None)
    if other is not None and step.args:  # (grounded STRIPS files have no objects)
        out["wrong-arg"] = _steps(plan, s[:mid] + [replace(step, args=(other,) + step.args[1:])]
                                  + s[mid + 1:])
    same_kind = next((o for o in reversed(objects) if step.args and o != step.args[-1]
                      and o[:4] == step.args[-1][:4]), None)
    if same_kind:
        out["similar-arg"] = _steps(plan, s[:mid] + [replace(step, args=step.args[:-1] + (same_kind,))]
                                    + s[mid + 1:])
    if plan.temporal:
        prev, cur = s[mid - 1], s[mid]
        end = prev.start + prev.duration

        def at(t: float, k: int = mid) -> Plan:
            return _steps(plan, s[:k] + [replace(s[k], start=t)] + s[k + 1:])
        out["shift-late"] = _steps(plan, s[:mid] + [replace(x, start=x.start + 100.0) for x in s[mid:]])
        out["shift-early-overlap"] = at(prev.start)
        out["shift-under-tolerance"] = at(end + 0.005)     # separate happenings for VAL
        out["shift-under-tenth"] = at(end + 0.0005)        # one happening with prev's end
        out["shift-exactly-at-end"] = at(end)
        out["duration-slightly-off"] = _steps(plan, s[:mid] + [replace(cur, duration=cur.duration + 0.005)]
                                              + s[mid + 1:])
        out["duration-wrong"] = _steps(plan, s[:mid] + [replace(cur, duration=cur.duration + 0.5)]
                                       + s[mid + 1:])
        # every step moved next to its predecessor's end: just after it (0.005,
        # separate happenings), within a tenth of the tolerance (one happening),
        # exactly at it, and overlapping it
        for k in range(1, len(s)):
            end_k = s[k - 1].start + s[k - 1].duration
            for tag, t in (("after", end_k + 0.005), ("tenth", end_k + 0.0005),
                           ("at", end_k), ("before", end_k - 0.0005),
                           ("overlap", s[k - 1].start + s[k - 1].duration / 2)):
                out[f"step{k}-{tag}"] = at(t, k)
    return out


@pytest.mark.parametrize("domain, n", CASES)
def test_verdicts_match_val(domain, n):
    d, p, dom, prob, task = _load(domain, n)
    path = FIXTURES / f"{domain}-{n}.plan"
    plan = read_plan(path)
    objects = sorted(name for name, _ in task.objects)
    texts = {what: format_plan(bad)  # both validators judge the same text
             for what, bad in corruptions(plan, objects).items()}
    # the fixture and every corruption: one VAL run
    theirs, *rest = run_val_many(d, p, [path.read_text(), *texts.values()])
    verdicts = dict(zip(texts, rest))
    ours = validate(task, plan)
    assert ours.valid and theirs.valid, ours.message
    if task.metric is not None and theirs.value is not None:
        assert ours.metric == pytest.approx(theirs.value, abs=1e-3)

    def diagnose(name, args):
        return diagnose_instance(dom, prob, task, name, args)
    disagreements = []
    for what, text in texts.items():
        ours = validate(task, parse_plan(text), diagnose=diagnose)
        theirs = verdicts[what]
        assert ours.message
        if ours.valid != theirs.valid:
            disagreements.append(f"{what}: ours {ours.valid} ({ours.message}) vs VAL {theirs.valid}")
    assert not disagreements, "\n".join(disagreements)


@pytest.mark.parametrize("domain", ["satellite-time-simple", "satellite-time"])
def test_sequential_plan_for_durative_domain_is_refused_like_val(domain, val):
    d, p, dom, prob, task = _load(domain, 1)
    plan = read_plan(FIXTURES / f"{domain}-1.plan")
    seq = Plan(tuple(replace(s, start=None, duration=None) for s in plan.steps))
    ours = validate(task, seq)
    assert ours.reason is FailureReason.PLAN_FORM
    assert not val(d, p, format_plan(seq)).valid
