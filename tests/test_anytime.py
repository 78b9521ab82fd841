"""Anytime reporting (planner/api/anytime.py, api.solve): the same search, each
reported plan valid (ours and VAL), better than the one before, and the
throttle that keeps validation from dominating a run."""

from __future__ import annotations

import numpy as np
import pytest

from planner import api
from planner.api import anytime
from planner.ga import GAConfig, evolve
from planner.plans.planfile import format_plan
from tests.conftest import ROOT, instance

SMALL = GAConfig(population=60, generations=150, seed_fraction=0.0)   # the random start improves often


@pytest.mark.parametrize("files", [
    (ROOT / "domains" / "underwater.pddl", ROOT / "problems" / "underwater" / "case-study.pddl"),
    "satellite-time-simple-3"])
def test_anytime_changes_nothing_and_reports_valid_improving_plans(files, val):
    d, p = instance("satellite-time-simple", 3) if isinstance(files, str) else files
    loaded = api.load(d, p)
    plain = api.solve(loaded, SMALL, seed=2)
    told = []
    any_ = api.solve(loaded, SMALL, seed=2, on_plan=told.append)
    assert np.array_equal(plain.evolution.chromosome, any_.evolution.chromosome)
    assert plain.evolution.cost == any_.evolution.cost
    assert format_plan(plain.scheduled) == format_plan(any_.scheduled)
    assert any_.solved and told == list(any_.improvements) and told
    assert any_.first_plan_seconds == told[0].seconds
    # both tasks have (:metric minimize (total-time)): each plan is shorter than
    # the one before, or as short and cheaper (the fitness breaks ties)
    for a, b in zip(told, told[1:]):
        assert b.metric < a.metric or (b.metric <= a.metric + 1e-9 and (
            b.cost < a.cost or b.makespan < a.makespan))
    assert told[-1].makespan == any_.validation.makespan
    # without the hook too, every improvement was validated: the same answer
    assert plain.improvements and plain.improvements[-1].metric == any_.validation.metric
    assert any_.validation.metric == min(r.metric for r in told)
    for rec in told:
        assert rec.validation.valid
        verdict = val(d, p, format_plan(rec.plan))
        assert verdict.valid, verdict.output


class _Clock:
    def __init__(self) -> None:
        self.t = 0.0

    def __call__(self) -> float:
        return self.t


def test_throttle_first_at_once_then_at_most_every_gap_and_the_waiting_one_later():
    d, p = instance("satellite-time-simple", 3)
    loaded = api.load(d, p)
    found = []
    evolve(loaded.task, SMALL, rng=np.random.default_rng(4), on_improvement=found.append)
    assert len(found) >= 3, "the run should improve a few times"
    clock = _Clock()
    rep = anytime.Reporter(loaded, 0.01, None, 0.0, clock=clock)
    rep.offer(found[0])
    assert rep.validated == 1 and len(rep.improvements) == 1     # the first at once
    rep.offer(found[1])
    rep.offer(found[2])                     # replaces found[1], still waiting
    assert rep.validated == 1
    clock.t = anytime.MIN_GAP * 0.5
    rep.tick()
    assert rep.validated == 1
    clock.t = 10_000.0                      # long after: the waiting one is validated
    rep.tick()
    assert rep.validated == 2 and rep.improvements[-1].cost == found[2].cost
    rep.tick()
    assert rep.validated == 2               # nothing waits


def test_deadline_lowers_the_time_limit_and_the_run_stops_before_it():
    import time

    d, p = instance("satellite-time-simple", 3)
    loaded = api.load(d, p)
    t0 = time.monotonic()
    out = api.solve(loaded, GAConfig(generations=10**6), seed=1, deadline=t0 + 3.0)
    assert out.evolution.stop_reason == "time limit"
    assert time.monotonic() - t0 < 3.0 + 3.0   # generous: a loaded machine (bench for the figure)


def test_by_metric_a_cheaper_but_longer_plan_does_not_replace_the_best():
    """umts-temporal (issue 21): the fitness (with the paper's award for
    every contributing agent) fell while the makespan, the problem's
    metric, rose, and the last plan was written.  A task whose search
    follows its ``:metric`` keeps the best by the metric; a named objective
    keeps the paper's fitness as the judge."""
    from tests.conftest import ipc_extra

    import dataclasses

    from planner.plans.plan import Plan

    d, p = ipc_extra("ipc-2004/umts-temporal-strips", 3)
    loaded = api.load(d, p)
    short = api.solve(loaded, GAConfig(population=60, generations=60), seed=1)
    assert short.solved and loaded.task.metric.sense == "minimize"
    # the same steps 5 later: valid (no time window), longer
    later = Plan(tuple(dataclasses.replace(s, start=s.start + 5) for s in short.plan.steps),
                 temporal=True)
    verdict = loaded.validate(later)
    assert verdict.valid and verdict.metric > short.validation.metric
    for config, kept in ((GAConfig(), short.validation.metric),
                         (GAConfig(objective="makespan"), verdict.metric)):
        rep = anytime.Reporter(loaded, 0.01, None, 0.0,
                               metric=anytime.by_metric(loaded.task, config))
        rep.record(1, -90.0, 0.0, short.plan, short.validation)
        rep.record(2, -95.0, 0.0, later, verdict)          # cheaper, longer
        assert rep.improvements[-1].metric == kept


def test_catch_up_validates_the_skipped_improvements_shortest_first_up_to_a_count(monkeypatch):
    d, p = instance("satellite-time-simple", 3)
    loaded = api.load(d, p)
    found = []
    evolve(loaded.task, SMALL, rng=np.random.default_rng(4), on_improvement=found.append)
    assert len(found) >= 3, "the run should improve a few times"
    monkeypatch.setattr(anytime, "CATCH_UP", 2)
    rep = anytime.Reporter(loaded, 0.01, None, 0.0, metric=True, live=False)
    for imp in found:
        rep.offer(imp)
    assert rep.validated == 0               # not live: nothing during the run
    rep.catch_up()
    assert rep.validated == 2
    shortest = sorted(found, key=lambda i: i.makespan)[:2]
    assert {r.cost for r in rep.improvements} <= {i.cost for i in shortest}
