"""Our verdicts against VAL's on plans for the PDDL 2.2 variants of IPC 2004.

Timed initial literals (airport, satellite, umts time windows, pipesworld
deadlines) and derived predicates (psr-middle, promela optical-telegraph):
the valid plans are tests/fixtures/plans/<variant>-<n>.plan (LPG-td's, see
make_pddl22_fixtures.py), each corrupted as test_against_val.py corrupts the
benchmark plans, plus corruptions that only timed literals make meaningful
(every step moved to a literal's time, or just before it); our verdict must
equal VAL's on every one.
"""

from __future__ import annotations

from dataclasses import replace
from functools import lru_cache
from pathlib import Path

import pytest

from tests.conftest import ipc_extra, run_val_many
from tests.plans.test_against_val import corruptions
from planner.grounding import diagnose_instance, ground
from planner.pddl import load
from planner.plans import Plan, format_plan, parse_plan, read_plan, validate

FIXTURES = Path(__file__).resolve().parent.parent / "fixtures" / "plans"
TIMED = ["airport-temporal-time-windows-strips", "satellite-complex-time-windows-strips",
         "umts-temporal-time-windows-strips", "pipesworld-no-tankage-temporal-deadlines-strips"]
DERIVED = ["psr-middle-derived-predicates-strips",
           "promela-optical-telegraph-derived-predicates-strips"]
CASES = sorted((p.stem.rsplit("-", 1)[0], int(p.stem.rsplit("-", 1)[1]))
               for p in FIXTURES.glob("*.plan")
               if p.stem.rsplit("-", 1)[0] in TIMED + DERIVED)
#: VAL needs about 9 s of CPU per run on psr-middle (503 rules): its
#: instance 2 and the per-step corruptions of instance 1 are left to
#: bench/bench_pddl22_val.py, which runs every corruption of every fixture
SLOW = {("psr-middle-derived-predicates-strips", 2)}
QUICK = {"psr-middle-derived-predicates-strips"}
CASES = [c for c in CASES if c not in SLOW]


@lru_cache(maxsize=None)
def _load(variant: str, n: int):
    d, p = ipc_extra(f"ipc-2004/{variant}", n)
    dom, prob = load(d, p)
    return d, p, dom, prob, ground(dom, prob)


def timed_corruptions(plan: Plan, times: list[float]) -> dict[str, Plan]:
    """Each step in turn moved to start at a timed literal's time, just
    before it and just after it (within and beyond tolerance/10)."""
    out = {}
    s = list(plan.steps)
    for t in sorted(set(times))[:4]:
        for k in range(0, len(s), max(1, len(s) // 4)):
            for tag, at in (("at", t), ("before", t - 0.0005), ("after", t + 0.002)):
                if at >= 0:
                    out[f"step{k}-{tag}-{t:g}"] = Plan(
                        tuple(s[:k] + [replace(s[k], start=at)] + s[k + 1:]), temporal=True)
    # everything moved past the last literal, or before the first one
    last = max(times)
    out["all-after-last"] = Plan(tuple(replace(x, start=x.start + last) for x in s), temporal=True)
    return out


def all_corruptions(variant: str, plan: Plan, task) -> dict[str, Plan]:
    """Every corruption this test knows for a fixture plan."""
    objects = sorted(name for name, _ in task.objects)
    bad = corruptions(plan, objects)
    if task.timed is not None:
        bad.update(timed_corruptions(plan, task.timed.time.tolist()))
    if not plan.temporal:
        s = list(plan.steps)
        for k in range(len(s)):
            bad[f"drop{k}"] = Plan(tuple(s[:k] + s[k + 1:]))
            if k:
                bad[f"swap{k}"] = Plan(tuple(s[:k - 1] + [s[k], s[k - 1]] + s[k + 1:]))
    return bad


def test_fixtures_cover_every_variant():
    assert {v for v, _ in CASES} == set(TIMED + DERIVED)


def _val_many(d, p, texts: list[str]):
    """VAL's verdicts on many plans from one run: it reads psr-middle's
    domain (503 rules, about 4 s of CPU) once, not once a plan; time for
    it on a loaded machine (the shared helper gives up after two minutes)."""
    verdicts = run_val_many(d, p, texts, timeout=1800)
    assert not any("did not finish" in v.output for v in verdicts)
    return verdicts


@pytest.mark.parametrize("variant, n", CASES)
def test_verdicts_match_val(variant, n):
    d, p, dom, prob, task = _load(variant, n)
    path = FIXTURES / f"{variant}-{n}.plan"
    plan = read_plan(path)
    # the per-step moves of corruptions() for at most 6 steps
    keep = set(range(1, len(plan.steps), max(1, len(plan.steps) // 6)))
    bad = {k: v for k, v in all_corruptions(variant, plan, task).items()
           if not (k.startswith("step") and int(k[4:].split("-")[0]) not in keep)}
    if variant in QUICK:
        bad = {k: v for k, v in bad.items() if k in ("drop-first", "drop-last", "swap")}
    texts = {what: format_plan(wrong) for what, wrong in bad.items()}
    # the fixture and every corruption: one VAL run
    theirs, *rest = _val_many(d, p, [path.read_text(), *texts.values()])
    verdicts = dict(zip(texts, rest))
    ours = validate(task, plan)
    assert ours.valid and theirs.valid, ours.message
    # VAL reports the number of happenings, not total-time, for a domain
    # without :durative-actions (umts names only :typing :fluents)
    if task.metric is not None and theirs.value is not None and "durative-actions" in \
            dom.requirements:
        assert ours.metric == pytest.approx(theirs.value, abs=1e-3)

    def diagnose(name, args):
        return diagnose_instance(dom, prob, task, name, args)
    disagreements = []
    invalid = 0
    for what, text in texts.items():
        ours = validate(task, parse_plan(text), diagnose=diagnose)
        theirs = verdicts[what]
        assert ours.message
        invalid += not theirs.valid
        if ours.valid != theirs.valid:
            disagreements.append(f"{what}: ours {ours.valid} ({ours.message}) vs VAL {theirs.valid}")
    assert not disagreements, "\n".join(disagreements)
    assert invalid, "no corruption was invalid: the test cannot fail"
