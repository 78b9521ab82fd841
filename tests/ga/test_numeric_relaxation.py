"""The first plan's numeric estimate (issue 24,
:class:`planner.ga.heuristics.numeric.NumericRelaxation`): the recharges a
rover's drives need are counted, a rover stranded short of energy is a dead
end, and the lazy search it guides reaches a generated rovers-like goal that
the plain relaxed plan's length does not lead it to."""

from __future__ import annotations

from pathlib import Path

import numpy as np

from planner.experiments import rovers as rv
from planner.ga.heuristics.best_first import LazySearch, reaches_goal
from planner.ga.sim.fitness import evaluate

from ..conftest import ROOT
from .searches import constructor

DOMAIN = ROOT / "domains" / "rovers-like.pddl"

#: one rover in the sun at w0 with 10 energy; soil at w3, three roads away
#: (a chain), w3 in sight of the lander: drive 3 x 8, sample 3, send 4 =
#: 31 energy, so two recharges of 20 before leaving
LINE = """(define (problem line) (:domain rovers-like)
  (:objects general - lander colour - mode rover0 - rover rover0store - store
            w0 w1 w2 w3 - waypoint camera0 - camera objective0 - objective)
  (:init (= (recharges) 0) (at_lander general w0) (channel_free general)
    (visible w0 w1) (visible w1 w0) (visible w1 w2) (visible w2 w1) (visible w2 w3)
    (visible w3 w2) (visible w3 w0) (in_sun w0) (at_soil_sample w3)
    (at rover0 w0) (available rover0) (= (energy rover0) ENERGY) (store_of rover0store rover0)
    (empty rover0store) (equipped_for_soil_analysis rover0)
    (can_traverse rover0 w0 w1) (can_traverse rover0 w1 w0) (can_traverse rover0 w1 w2)
    (can_traverse rover0 w2 w1) (can_traverse rover0 w2 w3) (can_traverse rover0 w3 w2)
    (on_board camera0 rover0) (calibration_target camera0 objective0) (supports camera0 colour)
    (visible_from objective0 w1))
  (:goal (communicated_soil_data w3)) (:metric minimize (recharges)))
"""



def _line(tmp_path: Path, energy: int):
    p = tmp_path / f"line-{energy}.pddl"
    p.write_text(LINE.replace("ENERGY", str(energy)))
    return constructor(DOMAIN, p)


def _names(model, acts) -> list[str]:
    return [model.task.actions[a].label for a in acts]


def test_the_estimate_counts_the_recharges_the_drives_need(tmp_path):
    """Five steps in the relaxed plan; on 10 energy two recharges come first
    (the estimate 7, the recharge among its actions); on 60 none."""
    model, con = _line(tmp_path, 10)
    search = LazySearch(con)
    plain, plain_acts = con.h_ff(con.init, con.goal)
    h, acts = search.numeric.estimate(con.init, con.init_values, con.goal)
    assert len(set(plain_acts)) == 5
    assert h == 7
    assert any(n.startswith("(recharge") for n in _names(model, acts))
    model, rich = _line(tmp_path, 60)
    h, acts = LazySearch(rich).numeric.estimate(rich.init, rich.init_values, rich.goal)
    assert h == 5 and not any(n.startswith("(recharge") for n in _names(model, acts))


def test_a_rover_short_of_energy_away_from_the_sun_is_a_dead_end(tmp_path):
    """At w1 (no sun) with 7 energy the rover can neither drive nor
    recharge: no relaxed plan (the plain one drives on regardless)."""
    model, con = _line(tmp_path, 7)
    search = LazySearch(con)
    state, values = con.init.copy(), con.init_values.copy()
    at0, at1 = (model.task.facts.index(("at", ("rover0", w))) for w in ("w0", "w1"))
    state[at0], state[at1] = False, True
    assert np.isfinite(con.h_ff(state, con.goal)[0])
    h, _acts = search.numeric.estimate(state, values, con.goal)
    assert not np.isfinite(h)


def test_the_lazy_search_reaches_a_rovers_goal_and_val_accepts(tmp_path, val):
    """Bench instance 7 of bench/bench_rovers.py's set 0 (3 rovers, 8
    waypoints, 14 recharges in its witness): a plan in a few hundred
    states (none in 3,000 with the plain relaxed plan's length), VAL-valid."""
    problem = rv.random_rovers(**dict(zip(("rovers", "waypoints", "cameras", "objectives"),
                                          rv.IPC_LIKE[6])),
                               rng=np.random.default_rng(7), seed=7, name="rovers-7")
    p = tmp_path / "rovers-7.pddl"
    p.write_text(rv.rovers_pddl(problem))
    model, con = constructor(DOMAIN, p)
    search = LazySearch(con)
    steps = search.run(1000)
    assert steps is not None, search.evaluated
    assert reaches_goal(con, steps)
    res = evaluate(model, con.chromosome(steps)[None, :])
    assert res.feasible[0]
    text = "\n".join(model.task.actions[a].label for a in steps) + "\n"
    verdict = val(DOMAIN, p, text)
    assert verdict.valid, verdict.output[-800:]
