"""Copied and side-by-side walks give the fitness of a single plain walk.

The memo (:mod:`planner.ga.sim.memo`) copies a known chromosome's result, and
the lanes (:mod:`planner.ga.sim.lanes`) split a batch over threads; both only
save time, so every field of the fitness must equal the plain walk's.
"""

from __future__ import annotations

import dataclasses

import numpy as np
import pytest

from planner.ga import GAConfig, evaluate, prepare
from planner.ga.sim.fitness import evaluate_near
from planner.ga.search.init import init_random
from planner.ga.sim.lanes import Lanes
from planner.ga.sim import kernel

from .tasks import rover_task

FIELDS = ("cost", "penalty", "feasible", "counts", "makespan", "sum_agent_time", "energy",
          "fail", "final_facts", "fail_facts", "agent_end")


def _same(a, b) -> None:
    for name in FIELDS:
        np.testing.assert_array_equal(getattr(a, name), getattr(b, name), err_msg=name)


@pytest.fixture(scope="module")
def rover():
    model = prepare(rover_task(), GAConfig(threads=1))
    rng = np.random.default_rng(3)
    pop = init_random(model.encoding, 120, 12, 4, rng=rng, agent_gene_rate=0.2)
    pop[:60, 0] = rng.integers(1, model.encoding.n_agents + 1, size=60)
    return model, pop


def _fresh(model, capacity=None):
    """A copy of ``model`` with an empty memo (of ``capacity`` rows)."""
    m = dataclasses.replace(model)
    if capacity is not None:
        m.memo.reserve(kernel.N_COUNTS, m.compiled.num_facts, m.encoding.n_agents, capacity)
    return m


def _plain(model, pop, *args):
    """The fitness by walking every row (a fresh model, so nothing is recalled)."""
    return evaluate(_fresh(model), pop, *args)


def test_the_memo_copies_repeated_and_known_rows_exactly(rover):
    model, pop = rover
    pop = np.concatenate([pop, pop[::3], pop[5:9]])        # repeats inside one batch
    m = _fresh(model)
    _same(evaluate(m, pop), _plain(model, pop))
    assert len(m.memo.slot) == len({r.tobytes() for r in pop})
    # a second batch of the same rows, widened by inactive genes, is all recalled
    wide = np.pad(pop, ((0, 0), (0, 5)))
    rows = np.arange(len(wide))
    known, _, todo, _, _ = m.memo.split(m.memo.keys_of(wide, rows), rows)
    assert len(known) == len(wide) and len(todo) == 0
    _same(evaluate(m, wide), _plain(model, wide))


def test_a_full_memo_forgets_the_oldest_and_stays_exact(rover):
    model, pop = rover
    m = _fresh(model, capacity=25)
    for lo in range(0, len(pop), 20):
        batch = pop[lo:lo + 40]
        _same(evaluate(m, batch), _plain(model, batch))
        assert len(m.memo.slot) <= 25
    # only copies of rows the memo still holds; the rest are walked
    rows = np.arange(len(pop))
    known, _, todo, _, _ = m.memo.split(m.memo.keys_of(pop, rows), rows)
    assert 0 < len(known) <= 25 and len(todo) >= len(pop) - 25


def test_rows_given_with_a_base_are_the_only_ones_looked_up(rover):
    model, pop = rover
    m = _fresh(model)
    base = evaluate(m, pop)
    changed = pop.copy()
    changed[::4, -1] = 0
    rows = np.arange(0, len(pop), 4)
    _same(evaluate(m, changed, rows, base), _plain(model, changed))


def test_a_replaced_model_has_its_own_memo(rover):
    model, _ = rover
    assert dataclasses.replace(model).memo is not model.memo


def test_the_local_searchs_neighbours_are_recalled_exactly(rover):
    model, pop = rover
    m = _fresh(model)
    x = pop[3]
    near = np.repeat(x[None], 40, axis=0)
    near[np.arange(40), np.arange(40) % pop.shape[1]] = pop[7, :1]
    first = evaluate_near(m, x, near)
    _same(first, evaluate_near(_fresh(model), x, near))
    _same(evaluate_near(m, x, near[::-1]), first.take(np.arange(39, -1, -1)))


@pytest.mark.parametrize("threads", [2, 3])
def test_lanes_give_the_single_walks_result(rover, threads):
    model, pop = rover
    lanes = dataclasses.replace(model, lanes=Lanes(threads))
    _same(evaluate(lanes, pop), _plain(model, pop))
    # the local search's neighbours restore the base row's recorded walk
    x = pop[3]
    near = np.repeat(x[None], 40, axis=0)
    near[np.arange(40), np.arange(40) % pop.shape[1]] = pop[7, :1]
    _same(evaluate_near(lanes, x, near), evaluate_near(_fresh(model), x, near))


def test_small_batches_stay_on_the_callers_thread():
    seen = []
    Lanes(4).run(lambda part: seen.append(part.tolist()), np.arange(10))
    assert seen == [list(range(10))]
    parts = []
    Lanes(2).run(lambda part: parts.append(sorted(part.tolist())), np.arange(20))
    assert sorted(parts) == [list(range(0, 20, 2)), list(range(1, 20, 2))]


def test_threads_must_be_positive():
    with pytest.raises(ValueError, match="threads"):
        GAConfig(threads=0)


@pytest.mark.xdist_group("pddl22-kernels")
@pytest.mark.parametrize("files", [
    ("domains/underwater-windows.pddl", "problems/underwater/case-study-windows.pddl"),
    ("tests/fixtures/pddl22/lights-domain.pddl", "tests/fixtures/pddl22/lights-p01.pddl")],
    ids=["timed-literals", "derived"])
def test_pddl22_walks_are_the_same_on_lanes_and_from_the_memo(files):
    from pathlib import Path

    from planner import api

    root = Path(__file__).resolve().parents[2]
    loaded = api.load(root / files[0], root / files[1])
    model = prepare(loaded.task, GAConfig(threads=1))
    assert model.ext is not None        # the PDDL 2.2 kernel
    rng = np.random.default_rng(5)
    pop = init_random(model.encoding, 80, 10, 4, rng=rng, agent_gene_rate=0.2)
    pop[:40, 0] = rng.integers(1, model.encoding.n_agents + 1, size=40)
    pop = np.concatenate([pop, pop[::2]])
    plain = [evaluate(_fresh(model), pop[i:i + 1]) for i in range(len(pop))]
    both = dataclasses.replace(model, lanes=Lanes(2))
    got = evaluate(both, pop)
    for i, f in enumerate(plain):
        _same(got.take(np.array([i])), f)
