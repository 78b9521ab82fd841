"""The novelty search (BFWS, :mod:`planner.ga.heuristics.novelty`, issue 24):
storage's depot, where the relaxed plan closes the entry cell and the
heuristic searches sit on that plateau."""

from __future__ import annotations

import numpy as np

from planner import api
from planner.ga import GAConfig
from planner.ga.heuristics.best_first import FirstPlanSearch
from planner.ga.heuristics.construct import missed
from planner.ga.heuristics.novelty import NoveltySearch
from planner.ga.sim.fitness import evaluate
from planner.plans.planfile import format_plan

from ..conftest import ipc_extra
from .searches import constructor

STORAGE = "ipc-2011/storage-temporal-satisficing"



def test_novelty_is_a_new_fact_then_a_new_pair_then_none():
    """Within one (#g, #r) class: a state with a fact not seen is 1, one
    whose facts were all seen but not together 2, a repeat 3; another
    class has seen nothing."""
    _model, con = constructor(*ipc_extra(STORAGE, 2))
    search = NoveltySearch(con)
    F = con.F
    a, b, ab = (np.zeros(F, dtype=bool) for _ in range(3))
    a[[0, 1]] = True
    b[[2, 3]] = True
    ab[[0, 2]] = True
    cls = (99, 0)
    assert search._novelty(a, cls) == 1
    assert search._novelty(b, cls) == 1
    assert search._novelty(ab, cls) == 2
    assert search._novelty(ab, cls) == 3
    assert search._novelty(ab, (99, 1)) == 1


def test_the_novelty_search_fills_storage_s_depot(val):
    """Storage 2011 2: the lazy search sits at 7 crates outside (none in
    20,000 states, docs/tuning.md); the novelty search reaches the goal in
    about 14,000, the same steps each time, and a short run (the
    construction's fallback gives it its turn) writes a plan VAL accepts."""
    d, p = ipc_extra(STORAGE, 2)
    model, con = constructor(d, p)
    steps = NoveltySearch(con).run(20000)
    assert steps is not None and missed(con, steps) == 0
    assert evaluate(model, con.chromosome(steps)[None, :]).feasible[0]
    again = FirstPlanSearch(con, climb=False, lazy=False).step(20000)
    assert again is not None
    out = api.solve(api.load(d, p), GAConfig(population=20, generations=5, polish=False,
                                             stop_when_feasible=True), seed=0)
    assert out.solved, out.validation.message
    verdict = val(d, p, format_plan(out.plan))
    assert verdict.valid, verdict.output
