"""The final polish's structural moves: pair transfers, critical agents and
detour cuts across other steps (planner.ga.local)."""

from __future__ import annotations


from planner.ga.fitness import evaluate
from planner.ga.local import critical_agents, neighbours, paired, polish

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
    far = {r[r > 0].tobytes() for r in neighbours(model, detour, far=True)}
    assert plain <= far
    f0 = evaluate(model, detour[None, :])
    for kw in ({}, {"far": True, "pairs": True}):
        x, fx, _ = polish(model, detour, **kw)
        assert fx.feasible[0] and fx.cost[0] < f0.cost[0]
