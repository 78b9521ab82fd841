"""The front's maths (planner/ga/pareto.py) against brute force, and the
multi-objective search's front on a small trade-off (issue 13)."""

from __future__ import annotations

import itertools

import numpy as np
import pytest

from planner import api
from planner.errors import OptionError
from planner.ga import GAConfig, pareto
from planner.ga.front import evolve_front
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
