"""The genetic operators do what the paper says, on hand-made populations."""

from __future__ import annotations

import numpy as np
import pytest

from planner.ga import build_encoding, evaluate, prepare
from planner.ga.search import achievers, crossover, mutation, selection
from planner.ga.config import GAConfig
from planner.ga.search.init import init_random
from planner.ga.sim.kernel import F_MISSING

from .tasks import genes, keys_task, robots_task

ENC = build_encoding(robots_task(), "robot")  # 2 agents: genes 1, 2; tasks from 3
A1, A2 = 1, 2
T = [ENC.task_gene(i) for i in range(6)]


def pop_of(*rows):
    return np.array(rows, dtype=np.int32)


def test_fixing_moves_the_first_agent_gene_to_the_front():
    pop = pop_of([T[0], 0, T[1], A2, T[2], A1],
                 [A1, T[0], T[1], 0, 0, 0],
                 [0, A2, T[0], 0, 0, 0],
                 [T[0], T[1], 0, 0, 0, 0])
    fixed = crossover.fix_first_agent(pop, ENC.n_agents)
    assert fixed[0].tolist() == [A2, T[0], 0, T[1], T[2], A1]
    assert fixed[1].tolist() == pop[1].tolist()          # already starts with an agent
    assert fixed[2].tolist() == pop[2].tolist()          # only dummies before the agent
    assert fixed[3].tolist() == pop[3].tolist()          # no agent gene: nothing to move
    assert sorted(fixed[0].tolist()) == sorted(pop[0].tolist())


def test_one_point_crossover_keeps_length_and_swaps_tails():
    rng = np.random.default_rng(0)
    a = np.full((50, 8), A1, dtype=np.int32)
    b = np.full((50, 8), T[0], dtype=np.int32)
    c1, c2 = crossover.cx_one_point(a, b, rng=rng)
    assert c1.shape == a.shape and c2.shape == b.shape
    for x, y in zip(c1, c2):
        cut = int(np.argmax(x != A1))
        assert 1 <= cut <= 7
        assert (x[:cut] == A1).all() and (x[cut:] == T[0]).all()
        assert (y[:cut] == T[0]).all() and (y[cut:] == A1).all()
    assert a[0, -1] == A1 and b[0, 0] == T[0]            # inputs untouched


def test_swap_preserves_the_multiset_of_genes():
    rng = np.random.default_rng(0)
    pop = init_random(ENC, 40, 8, 4, rng=rng)
    out = mutation.mut_swap(pop, rng=rng, enc=ENC, rate=1.0)
    assert out.shape == pop.shape
    assert (np.sort(out, axis=1) == np.sort(pop, axis=1)).all()
    assert (out != pop).any()


def test_shrink_makes_one_active_gene_inactive():
    rng = np.random.default_rng(1)
    pop = pop_of([A1, T[0], T[1], 0], [A2, T[2], 0, 0])
    out = mutation.mut_shrink(pop, rng=rng, enc=ENC, rate=1.0)
    assert ((pop > 0).sum(axis=1) - (out > 0).sum(axis=1)).tolist() == [1, 1]
    changed = out != pop
    assert (out[changed] == 0).all()


def test_growth_fills_one_inactive_gene():
    rng = np.random.default_rng(2)
    pop = pop_of([A1, 0, T[1], 0], [A2, T[2], 0, 0])
    out = mutation.mut_growth(pop, rng=rng, enc=ENC, rate=1.0)
    assert ((out > 0).sum(axis=1) - (pop > 0).sum(axis=1)).tolist() == [1, 1]
    changed = out != pop
    assert (pop[changed] == 0).all() and (out[changed] > 0).all()
    assert (out <= ENC.n_genes).all()


def test_replace_keeps_the_kind_of_gene():
    rng = np.random.default_rng(3)
    pop = np.tile(pop_of([A1, T[0], 0, 0]), (200, 1))
    out = mutation.mut_replace(pop, rng=rng, enc=ENC, rate=1.0)
    assert ((out > 0) == (pop > 0)).all()
    assert (ENC.is_agent_gene(out) == ENC.is_agent_gene(pop)).all()
    assert (out != pop).any()


def test_rate_zero_changes_nothing():
    rng = np.random.default_rng(4)
    pop = init_random(ENC, 30, 6, 3, rng=rng)
    for op in (mutation.mut_swap, mutation.mut_replace, mutation.mut_shrink, mutation.mut_growth):
        assert (op(pop, rng=rng, enc=ENC, rate=0.0) == pop).all()


def test_rank_selection_favours_low_cost_and_elite_is_the_best():
    rng = np.random.default_rng(5)
    cost = np.array([5.0, 1.0, 3.0, 9.0])
    assert selection.ranks(cost).tolist() == [2.0, 4.0, 3.0, 1.0]
    picks = np.bincount(selection.sel_rank(cost, 20000, rng=rng), minlength=4) / 20000
    assert picks == pytest.approx([0.2, 0.4, 0.3, 0.1], abs=0.02)
    assert selection.sel_elite(cost, 2).tolist() == [1, 2]
    m, f = selection.sel_parent_groups(cost, 7, rng=rng)
    assert len(m) == len(f) == 7


def test_insert_achiever_puts_the_missing_fact_s_achiever_before_the_failing_step():
    task = robots_task()
    model = prepare(task, GAConfig(agent_type="robot"))
    enc = model.encoding
    # r1 tries to pick x in a, but the room is lit: fine; then drop x in b without moving
    pick = enc.task_gene(int(enc.action_task[task.action_index()[("pick", ("r1", "x", "a"))][0]]))
    drop = enc.task_gene(int(enc.action_task[task.action_index()[("drop", ("r1", "x", "b"))][0]]))
    pop = pop_of([A1, pick, drop, 0, 0, 0])
    fit = evaluate(model, pop)
    assert fit.fail[0, 0] == 2 and fit.fail[0, 1] == F_MISSING
    assert task.fact_name(int(fit.fail[0, 2])) == "(at r1 b)"
    ach = achievers.build_achievers(model.compiled, task.goal)
    out = mutation.mut_insert_achiever(pop, rng=np.random.default_rng(0), enc=enc, rate=1.0,
                                       found=achievers.Findings(fit.fail, fit.final_facts),
                                       achievers=ach)
    assert out.shape == pop.shape
    inserted = task.actions[int(enc.bind[out[0, 2] - enc.n_agents - 1, 0])]
    assert inserted.name == "move" and inserted.args[0] == "r1" and inserted.args[2] == "b"
    assert out[0].tolist()[3] == drop
    assert evaluate(model, out).count("precondition")[0] < fit.count("precondition")[0]


def test_insert_achiever_puts_an_end_fault_s_provider_after_the_step():
    # use k2 d2 needs (held k2) at its end only: hold k2 makes it at its
    # start and takes it away at its end, so it goes after the use (the snap
    # walk's provider window holds the use's end inside it), not before it
    task = keys_task()
    model = prepare(task, GAConfig())
    enc = model.encoding
    use, hold = genes(task, enc, "use k2 d2", "hold k2")
    pop = pop_of([A1, use, 0, 0])
    fit = evaluate(model, pop)
    assert fit.count("end")[0] == 1 and fit.fail[0, 0] == 1
    assert task.fact_name(int(fit.fail[0, 2])) == "(held k2)"
    ach = achievers.build_achievers(model.compiled, task.goal)
    out = mutation.mut_insert_achiever(pop, rng=np.random.default_rng(0), enc=enc, rate=1.0,
                                       found=achievers.Findings(fit.fail, fit.final_facts),
                                       achievers=ach, compiled=model.compiled, explore=0.0)
    assert out[0].tolist() == [A1, use, hold, 0]
    grown = evaluate(model, out)
    assert grown.count("end")[0] == 0 and grown.fail[0, 0] < 0   # the use's end now holds


def test_drop_failing_removes_the_failing_gene():
    task = robots_task()
    model = prepare(task, GAConfig(agent_type="robot"))
    enc = model.encoding
    drop = enc.task_gene(int(enc.action_task[task.action_index()[("drop", ("r1", "x", "b"))][0]]))
    pop = pop_of([A1, drop, 0])
    fit = evaluate(model, pop)
    out = mutation.mut_drop_failing(pop, rng=np.random.default_rng(0), enc=enc, rate=1.0,
                                    fail=fit.fail)
    assert out[0].tolist() == [A1, 0, 0]


# ------------------------------------------------------------------ polish

def test_polish_drops_a_redundant_detour_and_never_makes_a_plan_worse():
    from planner.ga.sim.fitness import evaluate
    from planner.ga.search.local import neighbours, polish
    from .tasks import rover_model_and_genes
    model, genes = rover_model_and_genes()

    good = genes("u1", "navigate u1 p0 p1", "sample u1 p1", "u2", "sample u2 p2")
    # u2 also drives to p1 and back before sampling: valid, but longer
    detour = genes("u1", "navigate u1 p0 p1", "sample u1 p1", "u2", "navigate u2 p2 p1",
                   "navigate u2 p1 p2", "sample u2 p2")
    f0 = evaluate(model, detour[None, :])
    assert f0.feasible[0]
    assert len(neighbours(model, detour)) > len(detour)
    x, fx, evals = polish(model, detour)
    assert fx.feasible[0] and fx.cost[0] < f0.cost[0] and evals > 1
    assert fx.cost[0] <= evaluate(model, good[None, :]).cost[0] + 1e-9
    assert (x > model.encoding.n_agents).sum() == 3            # the round trip is gone
    again, fa, _ = polish(model, x)
    assert again.tolist() == x.tolist() and fa.cost[0] == fx.cost[0]
