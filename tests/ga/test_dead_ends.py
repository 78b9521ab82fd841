"""The first plan's searches' dead-end tests from h^2 mutexes
(:mod:`planner.ga.heuristics.dead_ends`, issue 24): floor-tile's robots,
which the delete relaxation lets stand on two tiles at once, no longer paint
themselves into a corner."""

from __future__ import annotations

import numpy as np
import pytest

from planner import api
from planner.ga import GAConfig
from planner.ga.heuristics.best_first import FirstPlanSearch, LazySearch
from planner.ga.heuristics.construct import missed
from planner.ga.heuristics.dead_ends import dead_ends
from planner.ga.sim.fitness import evaluate
from planner.plans.planfile import format_plan

from ..conftest import ipc_extra
from .searches import constructor

FLOOR_TILE_2014 = "ipc-2014/floor-tile-temporal-satisficing"



def _state(model, con, steps: list[str]) -> np.ndarray:
    """The compressed state after the named steps, from the initial state."""
    names = {"(" + " ".join((a.name,) + tuple(a.args)) + ")": i
             for i, a in enumerate(model.task.actions)}
    st, vs = con.init.copy(), con.init_values.copy()
    for s in steps:
        a = names[s]
        assert con.applicable(a, st, vs), s
        con.apply(a, st, vs)
    return st


#: IPC 2014 floor-tile 1: robot2 ends on tile 2-1 below the unpainted 3-1;
#: 2-1 can only be painted from 3-1 (its other neighbours are painted) and
#: 3-1 from 2-1 (4-1 above it is painted), so whichever is painted first
#: leaves the other without a tile to be painted from
CORNERED = ["(up robot2 tile_0-1 tile_1-1)", "(down robot1 tile_3-3 tile_2-3)",
            "(paint-down robot1 tile_1-3 tile_2-3 white)", "(up robot2 tile_1-1 tile_2-1)",
            "(change-color robot1 white black)", "(change-color robot2 black white)",
            "(paint-down robot2 tile_1-1 tile_2-1 white)", "(left robot1 tile_2-3 tile_2-2)",
            "(paint-down robot1 tile_1-2 tile_2-2 black)", "(change-color robot1 black white)",
            "(up robot1 tile_2-2 tile_3-2)", "(paint-down robot1 tile_2-2 tile_3-2 white)",
            "(change-color robot1 white black)", "(left robot1 tile_3-2 tile_3-1)",
            "(paint-up robot1 tile_4-1 tile_3-1 black)", "(right robot1 tile_3-1 tile_3-2)",
            "(right robot1 tile_3-2 tile_3-3)", "(paint-down robot1 tile_2-3 tile_3-3 black)"]


def test_a_robot_between_two_tiles_that_need_each_other_is_a_dead_end():
    """The relaxation alone finds a relaxed plan from the cornered state
    (the robot paints 3-1 from 2-1 and 2-1 from 3-1); the goal orders see
    the cycle, and the searches' estimate is infinite."""
    model, con = constructor(*ipc_extra(FLOOR_TILE_2014, 1))
    st = _state(model, con, CORNERED)
    h, _plan = con.h_ff(st)
    assert np.isfinite(h)
    de = dead_ends(con)
    assert de is not None and de.cyclic(st, con._h_add_all(st, de.banned(st))[1][:con.A])
    u = LazySearch(con).h
    assert not np.isfinite(u.h_ff(st)[0])


def test_a_painted_tile_bans_standing_on_it():
    """painted(x) stays true (no action deletes it) and is mutex with
    clear(x) and with every robot on x: those are banned once it holds."""
    model, con = constructor(*ipc_extra(FLOOR_TILE_2014, 1))
    st = _state(model, con, CORNERED[:7])     # tile 1-1 painted white
    banned = dead_ends(con).banned(st)
    names = {model.task.fact_name(f) for f in np.nonzero(banned)[0]}
    assert {"(clear tile_1-1)", "(robot-at robot1 tile_1-1)",
            "(robot-at robot2 tile_1-1)", "(painted tile_1-1 black)"} <= names


def test_no_state_of_a_plan_found_without_the_tests_is_called_dead():
    """The tests are sound on what they judge: every state along a plan
    the lazy search finds without them (IPC 2011 floor-tile 1) keeps a
    finite estimate with them."""
    model, con = constructor(*ipc_extra("ipc-2011/floor-tile-temporal-satisficing", 1))
    plain = LazySearch(con)
    plain.h.dead = None
    steps = plain.run(30000)
    assert steps is not None and missed(con, steps) == 0
    u = LazySearch(con).h
    st, vs = con.init.copy(), con.init_values.copy()
    for a in steps:
        assert np.isfinite(u.h_ff(st)[0])
        con.apply(a, st, vs)


@pytest.mark.parametrize("variant, n", [(FLOOR_TILE_2014, 1), (FLOOR_TILE_2014, 2),
                                        ("ipc-2011/floor-tile-temporal-satisficing", 2)])
def test_the_climb_paints_floor_tile_and_val_accepts(val, variant, n):
    """Floor-tile, where the searches found no plan in 50,000 states (none
    at --time-limit 20): the climb reaches the goal within 2,000 states,
    and a run of a few generations (no time limit: the fallback's and the
    slices' states are fixed counts) writes a plan VAL accepts."""
    d, p = ipc_extra(variant, n)
    model, con = constructor(d, p)
    search = FirstPlanSearch(con)
    steps = search.step(2000)
    assert steps is not None and search.evaluated <= 2000
    assert evaluate(model, con.chromosome(steps)[None, :]).feasible[0]
    out = api.solve(api.load(d, p), GAConfig(population=20, generations=5, polish=False,
                                             stop_when_feasible=True), seed=0)
    assert out.solved, out.validation.message
    verdict = val(d, p, format_plan(out.plan))
    assert verdict.valid, verdict.output
