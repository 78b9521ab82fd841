"""evaluate_near (the local search's prefix-sharing evaluation) gives
exactly what evaluate gives, on neighbours and on arbitrary edits, whether
or not the base chromosome fails somewhere."""

from __future__ import annotations

import numpy as np
import pytest

from planner import api
from planner.ga import GAConfig
from planner.ga.search import local
from planner.ga.sim.fitness import FIELDS, evaluate, evaluate_near, prepare

from ..conftest import ROOT
from .tasks import rover_model_and_genes


def _same(a, b) -> None:
    for f in FIELDS:
        assert np.allclose(getattr(a, f), getattr(b, f), equal_nan=True), f


@pytest.fixture(scope="module")
def case_study():
    loaded = api.load(ROOT / "domains" / "underwater.pddl",
                      ROOT / "problems" / "underwater" / "case-study.pddl")
    config = GAConfig(population=30, generations=40)
    model = prepare(loaded.task, config)
    x = api.solve(loaded, config, seed=1).evolution.chromosome
    return model, x[x > 0]


def test_neighbours_evaluate_alike(case_study):
    model, x = case_study
    for moves in (local.CLIMB, local.FAR):
        nb = local.neighbours(model, x, moves)
        _same(evaluate(model, nb), evaluate_near(model, x, nb))


def test_random_edits_of_failing_and_valid_bases_evaluate_alike(case_study):
    model, x = case_study
    rng = np.random.default_rng(7)
    G = model.encoding.n_genes
    for t in range(12):
        base = x.copy()
        if t % 2:
            base[rng.integers(len(base))] = rng.integers(1, G + 1)   # may fail from here
        pop = np.tile(base, (40, 1))
        for r in range(40):
            k = int(rng.integers(len(base)))
            if rng.random() < 0.3:
                pop[r, k:] = rng.integers(0, G + 1, len(base) - k)
            pop[r, k] = rng.integers(0, G + 1)
        _same(evaluate(model, pop), evaluate_near(model, base, pop))


def test_rover_neighbours_evaluate_alike():
    model, genes = rover_model_and_genes()
    y = genes("u1", "navigate u1 p0 p1", "sample u1 p1", "u2", "sample u2 p2")
    nb = local.neighbours(model, y, local.FAR)
    _same(evaluate(model, nb), evaluate_near(model, y, nb))
