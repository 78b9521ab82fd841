"""The final polish's structural moves: pair transfers, critical agents and
detour cuts across other steps (planner.ga.search.local)."""

from __future__ import annotations

import numpy as np
import pytest

from planner.ga.search import kicks
from planner.ga.search.kicks import _settle
from planner.ga.search.local import (FAR, STRUCTURAL, Repair, Tables, assignments,
                                     critical_agents, neighbours, paired, polish, transferred)
from planner.ga.sim.fitness import evaluate

from .tasks import rover_model_and_genes as _model_and_genes


def test_paired_moves_two_main_tasks_and_keeps_the_rest():
    model, genes = _model_and_genes()
    enc = model.encoding
    # each rover samples one place: the two may trade their main tasks
    y = genes("u1", "navigate u1 p0 p1", "sample u1 p1", "u2", "sample u2 p2")
    assert evaluate(model, y[None, :]).feasible[0]
    assert 0 in critical_agents(model, y)       # u1 drives too: it finishes last
    rows, donors, _ = paired(model, y, [0, 1])
    assert len(rows) > 0
    tasks = sorted(int(g) for g in y if g > enc.n_agents)
    for r, d in zip(rows, donors):
        moved = sorted(int(g) for g in r if g > enc.n_agents)
        assert moved == tasks                   # the same tasks, other agents
        assert set(d.tolist()) == {0, 1}


def test_far_neighbours_extend_the_plain_ones_and_polish_stays_valid():
    model, genes = _model_and_genes()
    # u2 drives to p1 and back, with its sample between the two moves
    detour = genes("u1", "navigate u1 p0 p1", "sample u1 p1", "u2", "navigate u2 p2 p1",
                   "navigate u2 p1 p2", "sample u2 p2")
    plain = {r[r > 0].tobytes() for r in neighbours(model, detour)}
    far = {r[r > 0].tobytes() for r in neighbours(model, detour, FAR)}
    assert plain <= far
    f0 = evaluate(model, detour[None, :])
    for kw in ({}, {"moves": STRUCTURAL}):
        x, fx, _ = polish(model, detour, **kw)
        assert fx.feasible[0] and fx.cost[0] < f0.cost[0]


def test_a_transfer_takes_the_steps_that_use_what_the_task_made():
    model, genes = _model_and_genes()
    enc = model.encoding
    y = genes("u1", "navigate u1 p0 p1", "sample u1 p1", "unload u1 p1", "u2", "sample u2 p2")
    rows, donors, given = transferred(model, y)
    sample, unload = (int(g) for g in genes("sample u1 p1", "unload u1 p1"))
    to_u2 = [r for r, d in zip(rows, donors) if d == 0 and r[-3] == enc.agent_gene(1)]
    assert len(to_u2) == 1
    assert to_u2[0][-2:].tolist() == [sample, unload]   # unload needs the sample's load
    assert (to_u2[0][:-3] != unload).all()              # and left u1 with it
    assert given[0].any()


def test_settling_a_trade_keeps_the_tasks_each_agent_received():
    model, genes = _model_and_genes()
    y = genes("u1", "navigate u1 p0 p1", "sample u1 p1", "u2", "sample u2 p2")
    rows, donors, given = paired(model, y, [0, 1])
    trade = [i for i, d in enumerate(donors) if set(d.tolist()) == {0, 1}]
    assert trade
    i = trade[0]
    swapped = assignments(model, genes("u1", "sample u1 p2", "u2", "sample u2 p1")[None, :])[0]
    for rounds in (1, 10):
        # each received task fails at first (its new agent is elsewhere): it
        # gets a move inserted, and is not dropped as a donor's step would be
        settled, _ = _settle(model, rows[i:i + 1], donors[i:i + 1], given[i:i + 1],
                             Repair(rounds=rounds, room=6),
                             np.random.default_rng(0))
        assert assignments(model, settled)[0] == swapped


def test_assignments_tell_who_does_which_main_task():
    model, genes = _model_and_genes()
    a = genes("u1", "navigate u1 p0 p1", "sample u1 p1", "u2", "sample u2 p2")
    b = genes("u2", "sample u2 p2", "u1", "navigate u1 p0 p1", "sample u1 p1")
    c = genes("u1", "navigate u1 p0 p2", "sample u1 p2", "u2", "navigate u2 p2 p1",
              "sample u2 p1")
    ka, kb, kc = assignments(model, np.stack([a, b]).astype(np.int32)) + assignments(model, c[None])
    assert ka == kb and ka != kc


def test_polish_returns_its_best_at_the_first_poll_past_the_deadline():
    from planner.ga.search.local import LONG
    model, genes = _model_and_genes()
    detour = genes("u1", "navigate u1 p0 p1", "sample u1 p1", "u2", "navigate u2 p2 p1",
                   "navigate u2 p1 p2", "sample u2 p2")
    f0 = evaluate(model, detour[None, :])
    for n in (0, 1, 3):
        polls = []

        def late() -> bool:
            polls.append(1)
            return len(polls) > n

        x, fx, evals = polish(model, detour, moves=STRUCTURAL, budget=LONG, out_of_time=late)
        assert len(polls) == n + 1                  # nothing polled (nor done) after it
        assert fx.feasible[0] and fx.cost[0] <= f0.cost[0]
        if n == 0:
            assert x.tolist() == detour.tolist() and evals == 1


def test_block_kicks_past_the_cap_are_a_sample_of_the_full_set(monkeypatch):
    from planner.ga.search import local
    model, genes = _model_and_genes()
    y = genes("u1", "navigate u1 p0 p1", "sample u1 p1", "unload u1 p1", "u2", "sample u2 p2")
    full = {r.tobytes() for r in local.reassigned(model, y)}
    monkeypatch.setattr(kicks, "MAX_BLOCKS", 2)
    some = local.reassigned(model, y, rng=np.random.default_rng(1))
    assert len(full) > 2 and len(some) == 2
    assert {r.tobytes() for r in some} <= full


def test_kick_repairs_in_blocks_keep_every_row(monkeypatch):
    from planner.ga.search import local
    model, genes = _model_and_genes()
    y = genes("u1", "navigate u1 p0 p1", "sample u1 p1", "unload u1 p1", "u2", "sample u2 p2")
    rows = local.reassigned(model, y)
    monkeypatch.setattr(kicks, "CHUNK_CELLS", 1)      # one row a block
    out, evals = kicks._repair(model, rows, local.BLOCK_REPAIR, np.random.default_rng(0))
    assert len(out) == len(rows) and evals == len(rows) * local.BLOCK_REPAIR.rounds
    feasible, cost = kicks._ranked(model, out)
    f = evaluate(model, out)
    assert (feasible == f.feasible).all() and np.allclose(cost, f.cost)


def test_neighbourhoods_sharing_their_tables_are_those_with_their_own():
    """The climb moves' look-ups (``Tables``) belong to their owner (a
    polish; here the caller): neighbourhoods built with one model's shared
    tables are those each builds with its own, and another model's tables
    are refused."""
    model, genes = _model_and_genes()
    starts = [genes("u1", "navigate u1 p0 p1", "sample u1 p1", "u2", "navigate u2 p2 p1",
                    "navigate u2 p1 p2", "sample u2 p2"),
              genes("u1", "navigate u1 p0 p1", "sample u1 p1", "unload u1 p1", "u2",
                    "sample u2 p2")]
    shared = Tables(model)
    for g in starts:
        assert (neighbours(model, g, FAR, shared) == neighbours(model, g, FAR)).all()
    assert shared.alts and shared.feeds               # filled by the first, read by the second
    other, _ = _model_and_genes()
    with pytest.raises(ValueError, match="another model's"):
        neighbours(other, starts[0], FAR, shared)
