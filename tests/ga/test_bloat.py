"""Bloat control: the agent-gene cleanup keeps every decoded plan, and the
per-gene cost makes a shorter chromosome of the same plan cheaper."""

from __future__ import annotations

import numpy as np

from planner.ga import build_encoding, evaluate, mutation, prepare
from planner.ga.config import GAConfig
from planner.ga.init import init_random
from planner.ga.simulate import simulate

from .tasks import robots_task

TASK = robots_task()
ENC = build_encoding(TASK, "robot")  # 2 agents: genes 1, 2
A1, A2 = 1, 2
T = [ENC.task_gene(i) for i in range(6)]


def test_redundant_agent_genes_are_the_empty_and_repeated_ones():
    pop = np.array([[A1, A1, T[0], 0],            # first A1 starts an empty segment
                    [A1, T[0], A1, T[1]],          # second A1 repeats the current agent
                    [A1, T[0], A2, 0],             # trailing A2 has no task
                    [T[0], A1, T[1], A2]],         # an orphan task stays an orphan
                   dtype=np.int32)
    red = mutation.redundant_agent_genes(pop, ENC.n_agents)
    assert red.tolist() == [[True, False, False, False],
                            [False, False, True, False],
                            [False, False, True, False],
                            [False, False, False, True]]


def test_compaction_keeps_the_decoded_plan_and_its_fitness_terms():
    rng = np.random.default_rng(3)
    pop = init_random(ENC, 300, 12, 4, rng=rng, agent_gene_rate=0.4)
    out = mutation.mut_compact(pop, rng=rng, enc=ENC, rate=1.0)
    assert ((out > 0).sum(axis=1) <= (pop > 0).sum(axis=1)).all()
    assert ((out > 0).sum(axis=1) < (pop > 0).sum(axis=1)).any()
    model = prepare(TASK, GAConfig(agent_type="robot"))
    f0, f1 = evaluate(model, pop), evaluate(model, out)
    for name in ("penalty", "feasible", "counts", "makespan", "energy"):
        assert np.array_equal(getattr(f0, name), getattr(f1, name)), name
    for i in range(0, 300, 7):
        a, b = simulate(TASK, ENC, pop[i]), simulate(TASK, ENC, out[i])
        assert a.actions == b.actions and a.agents == b.agents


def test_gene_cost_prefers_the_shorter_chromosome_of_one_plan():
    row = np.array([[A1, T[0], A1, T[1], A2, 0]], dtype=np.int32)
    lean = mutation.mut_compact(row, rng=np.random.default_rng(0), enc=ENC, rate=1.0)
    pop = np.concatenate([row, lean])
    on = evaluate(prepare(TASK, GAConfig(agent_type="robot", gene_cost=0.1)), pop)
    assert on.cost[1] == on.cost[0] - 0.1 * 2
    paper = evaluate(prepare(TASK, GAConfig.paper(agent_type="robot", gene_cost=0.1)), pop)
    assert paper.cost[0] == paper.cost[1]              # the paper's fitness has no such term
