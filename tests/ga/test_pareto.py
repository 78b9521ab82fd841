"""The front's maths (planner/ga/search/pareto.py) against brute force, and the
multi-objective search's front on a small trade-off (issue 13)."""

from __future__ import annotations

import itertools

import numpy as np
import pytest

from types import SimpleNamespace

from planner import api
from planner.api import front as fr
from planner.errors import OptionError
from planner.ga import GAConfig
from planner.ga.search import pareto
from planner.ga.search import front as gfront
from planner.ga.search.algorithm import STOP_TIME
from planner.ga.search.front import evolve_front
from tests.conftest import ROOT

DOMAIN = ROOT / "domains" / "underwater.pddl"
TWO_AUV = ROOT / "tests" / "fixtures" / "pareto" / "two-auv.pddl"


def _brute_ranks(F: np.ndarray) -> list[int]:
    """Non-dominated ranks the slow way: peel the points no remaining point dominates."""
    left, rank, r = set(range(len(F))), [None] * len(F), 0
    while left:
        front = [i for i in left
                 if not any(all(F[j] <= F[i]) and any(F[j] < F[i]) for j in left if j != i)]
        for i in front:
            rank[i] = r
        left -= set(front)
        r += 1
    return rank


@pytest.mark.parametrize("m", [2, 3])
@pytest.mark.parametrize("seed", range(4))
def test_sort_agrees_with_brute_force(m, seed):
    rng = np.random.default_rng(seed)
    F = rng.integers(0, 6, size=(60, m)).astype(float)     # ties and duplicates included
    assert pareto.fronts(F).tolist() == _brute_ranks(F)
    assert pareto.non_dominated(F).tolist() == [r == 0 for r in _brute_ranks(F)]


def test_crowding_extremes_are_infinite_and_gaps_normalised():
    F = np.array([[0.0, 4.0], [1.0, 2.0], [3.0, 1.0], [4.0, 0.0]])
    d = pareto.crowding(F, np.zeros(4, dtype=np.int64))
    assert np.isinf(d[0]) and np.isinf(d[3])
    assert d[1] == pytest.approx(3 / 4 + 3 / 4) and d[2] == pytest.approx(3 / 4 + 2 / 4)


def test_hypervolume_matches_a_grid_count():
    rng = np.random.default_rng(1)
    for m in (2, 3):
        F = rng.integers(0, 8, size=(12, m)).astype(float)
        ref = np.full(m, 8.0)
        cells = itertools.product(range(8), repeat=m)       # unit cells [c, c + 1)
        count = sum(any(all(f <= np.array(c)) for f in F) for c in cells)
        assert pareto.hypervolume(F, ref) == pytest.approx(count)


def test_order_puts_valid_distinct_plans_first():
    F = np.array([[1.0, 3.0], [1.0, 3.0], [3.0, 1.0], [2.0, 2.0], [5.0, 5.0], [0.0, 0.0]])
    feasible = np.array([True, True, True, True, True, False])
    o = pareto.order(F, feasible, cost=np.zeros(6))
    assert set(np.argsort(o)[:3].tolist()) == {0, 2, 3}     # the front, one copy of each
    assert np.argsort(o)[3] == 4 and np.argsort(o)[4] == 1  # rank 1, then the copy
    assert np.argsort(o)[5] == 5                            # the invalid one, however good


def test_thin_keeps_the_extremes():
    F = np.array([[float(i), 10.0 - i] for i in range(11)])
    keep = pareto.thin(F, 4)
    assert len(keep) == 4 and {0, 10} <= set(keep.tolist())


def test_snap_makes_a_sum_in_another_order_equal():
    # one plan's energy from two summation orders (measured on the case study)
    F = np.array([[3196.674, 1266.9448038628032], [3196.674, 1266.944803862803],
                  [3196.684, 1266.944803862803]])
    S = pareto.snap(F)
    assert S[0, 1] == S[1, 1] == S[2, 1]
    assert pareto.non_dominated(S).tolist() == [True, True, False]
    assert pareto.snap(np.array([0.0, -1.5, np.inf])).tolist() == [0.0, -1.5, np.inf]
    # a weighted plan equal to a front plan but for the last bits is covered
    cmp = fr.comparison(F[1:2], F[0:1])
    assert cmp["covered"] == [True]


def _pop(F, feasible=None):
    F = np.asarray(F, dtype=np.float64)
    ok = np.ones(len(F), dtype=bool) if feasible is None else np.asarray(feasible)
    pop = np.arange(1, len(F) + 1, dtype=np.int32)[:, None]
    return pop, SimpleNamespace(feasible=ok, cost=F.sum(axis=1)), F


def test_archive_keeps_an_end_the_population_lost():
    arch = gfront._Archive(cap=4)
    arch.add(*_pop([[1.0, 9.0], [9.0, 1.0], [5.0, 5.0]]))
    arch.add(*_pop([[4.0, 4.0], [10.0, 10.0]]))          # the ends gone from the population
    assert sorted(map(tuple, arch.F.tolist())) == [(1.0, 9.0), (4.0, 4.0), (9.0, 1.0)]
    arch.add(*_pop([[0.5, 9.5], [0.5, 9.5]], feasible=[False, True]))
    arch.add(*_pop([[2.0, 1.0]], feasible=[False]))      # invalid plans never enter
    assert sorted(map(tuple, arch.F.tolist())) == [(0.5, 9.5), (1.0, 9.0), (4.0, 4.0),
                                                    (9.0, 1.0)]
    arch.add(*_pop([[3.0, 6.0]]))                         # over the cap: thinned, ends kept
    assert len(arch.rows) == 4 and {(0.5, 9.5), (9.0, 1.0)} <= set(map(tuple, arch.F.tolist()))


def test_end_directions_break_ties_by_the_other_objective(loaded):
    from planner.ga.sim.fitness import prepare

    model = prepare(loaded.task, GAConfig(objective="weighted", energy_fluent="battery"))
    F = np.array([[900.0, 50.0], [800.0, 50.0], [100.0, 90.0], [100.0, 95.0]])
    names = ("makespan", "energy")
    _, s0 = gfront._direction(model, F, names, 0.0)
    _, s1 = gfront._direction(model, F, names, 1.0)
    assert int(np.argmin(s0)) == 1 and int(np.argmin(s1)) == 2
    m0, _ = gfront._direction(model, F, names, 0.0)
    assert 0 < m0.w_time < m0.w_energy


@pytest.fixture(scope="module")
def loaded():
    return api.load(DOMAIN, TWO_AUV)


def test_front_with_a_fluent_objective_is_non_dominated(loaded):
    config = GAConfig(population=30, generations=10, energy_fluent="battery", polish=False)
    r = evolve_front(loaded.task, ("makespan", "energy", "battery"), config,
                     rng=np.random.default_rng(0))
    F = np.array([m.values for m in r.members])
    assert len(F) >= 1 and pareto.non_dominated(F).all()
    assert len(np.unique(F, axis=0)) == len(F)
    # the fluent's value is the batteries' sum at the end: the start less the energy drawn
    assert F[:, 2] == pytest.approx(5400 + 1800 - F[:, 1])


def test_unknown_objective_is_refused_with_the_fluents(loaded):
    with pytest.raises(OptionError, match="unknown objective 'risk'") as err:
        evolve_front(loaded.task, ("makespan", "risk"), GAConfig(population=10),
                     rng=np.random.default_rng(0))
    assert "battery" in err.value.hint
    with pytest.raises(OptionError, match="two or three"):
        evolve_front(loaded.task, ("makespan",), GAConfig(population=10),
                     rng=np.random.default_rng(0))


def test_sub_runs_add_their_best_plan_to_the_archive(loaded, monkeypatch):
    # a single-objective run of the same rng gives the plan that joins the archive
    import time

    from planner.ga import evolve
    from planner.ga.sim.fitness import prepare

    config = GAConfig(population=20, generations=8, energy_fluent="battery")
    model = prepare(loaded.task, config.with_(objective="weighted"))
    monkeypatch.setattr(gfront, "SUB_RUNS", ((0.25, 8),))
    arch = gfront._Archive(cap=10)
    obj = gfront._Objectives(model, ("makespan", "energy"))
    gfront._sub_runs(model.task, model, obj, arch, config, config.inactive_genes,
                     rng=np.random.default_rng(3), clock=time.perf_counter, end=None,
                     should_stop=None)
    ref = evolve(model.task, config.with_(objective="weighted", w_time=0.25, w_energy=0.75,
                                          polish=False), rng=np.random.default_rng(3))
    assert ref.feasible and len(arch.rows) == 1
    assert arch.F[0].tolist() == pytest.approx([ref.makespan, ref.energy], rel=1e-12)


def test_polish_reports_its_climbs_ends_and_returns_the_same_plan(loaded):
    # the harvest of the final polish: every end seen is a valid plan, the answer one of them
    from planner.ga import evolve
    from planner.ga.search import local
    from planner.ga.sim.fitness import evaluate, prepare
    from planner.ga.heuristics.seeds import seed_rows

    config = GAConfig(population=20, generations=30, energy_fluent="battery",
                      objective="weighted", polish=False)
    model = prepare(loaded.task, config)
    start = evolve(model.task, config, rng=np.random.default_rng(1))
    assert start.feasible
    x0 = start.chromosome
    ends = []
    x, fx, _ = local.polish(model, x0, rng=np.random.default_rng(2), seen=ends.append)
    y, fy, _ = local.polish(model, x0, rng=np.random.default_rng(2))
    assert np.array_equal(x, y) and float(fx.cost[0]) == float(fy.cost[0])
    assert ends and evaluate(model, seed_rows(ends, 0)).feasible.all()
    assert any(np.array_equal(e, x) for e in ends)


def test_time_limit_bounds_the_generations_runs_and_polish(loaded):
    # the generations, the short weighted runs and the final polish share the limit
    config = GAConfig(population=20, generations=10**6, energy_fluent="battery", time_limit=3.0)
    r = evolve_front(loaded.task, ("makespan", "energy"), config, rng=np.random.default_rng(0))
    assert r.stop_reason == STOP_TIME and r.members
    assert r.seconds < 3.0 + 1.5
