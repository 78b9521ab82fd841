"""The search for a first plan where the construction stalls (issue 24):
FF's enforced hill-climbing (:class:`planner.ga.heuristics.best_first.HillClimb`),
the lazy best-first search (:class:`~planner.ga.heuristics.best_first.LazySearch`)
where it fails, their successor check, and their slices between the GA's
generations (:class:`planner.ga.search.init.FirstPlan`)."""

from __future__ import annotations

import numpy as np
import pytest

from planner import api
from planner.experiments import depots as dep
from planner.ga import GAConfig
from planner.ga.heuristics.best_first import (PLATEAU, FirstPlanSearch, HillClimb, LazySearch,
                                               best_first)
from planner.ga.heuristics.construct import constructed, missed, reaches_goal
from planner.ga.search.init import FirstPlan, rows_stop
from planner.ga.heuristics.state_space import Successors
from planner.ga.sim.fitness import evaluate
from planner.plans.planfile import format_plan

from ..conftest import ROOT, ipc_extra
from .searches import constructor


def _depots(tmp_path, form: str, n: int):
    """Instance ``n`` of bench/bench_depots.py's problem set 0 in ``form``,
    written as the bench writes it."""
    sizes = dict(zip(("depots", "distributors", "trucks", "pallets", "hoists", "crates"),
                     dep.IPC_LIKE[n - 1]))
    problem = dep.random_depots(**sizes, form=form, seed=n, rng=np.random.default_rng(n),
                                name=f"depots-{form}-{n}")
    p = tmp_path / f"{form}-{n}.pddl"
    p.write_text(dep.depots_pddl(problem))
    return ROOT / "domains" / dep.DOMAIN_FILES[form], p


@pytest.mark.parametrize("variant", ["ipc-2011/storage-temporal-satisficing",
                                     "ipc-2014/driver-log-temporal-satisficing"])
def test_successors_are_the_steps_that_apply_one_by_one(variant):
    """The check of every action at once (over-all and end conditions on the
    state the start effects make) gives the steps that
    :meth:`Constructor.applicable` takes, on the states of a random walk."""
    _model, con = constructor(*ipc_extra(variant, 1))
    succ = Successors(con)
    rng = np.random.default_rng(0)
    st, vs = con.init.copy(), con.init_values.copy()
    for _ in range(25):
        fast = succ(st, vs).tolist()
        slow = [a for a in range(con.A) if con.applicable(a, st, vs)]
        assert fast == slow
        if not fast:
            break
        con.apply(int(rng.choice(fast)), st, vs)


@pytest.mark.parametrize("form", ["strips", "time"])
def test_lazy_search_finds_the_depots_plan_the_construction_misses(tmp_path, form):
    """Instance 5 of the crates-and-pallets set, where the construction of
    3771233 missed goal atoms (a crate must come off its pallet again; the
    construction that keeps what it reached now misses none in the STRIPS
    form): the lazy search alone reaches every one, in the time form in as
    few states as in the STRIPS form (a state's key leaves out the last
    step's duration)."""
    model, con = constructor(*_depots(tmp_path, form, 5))
    search = FirstPlanSearch(con)
    steps = search.step(8000)
    assert steps is not None, search.evaluated
    assert missed(con, steps) == 0
    if con.snap is None:
        assert reaches_goal(con, steps)
    assert evaluate(model, con.chromosome(steps)[None, :]).feasible[0]


def test_lazy_search_resumed_in_slices_is_the_search_at_once(tmp_path):
    """Slices of 300 states end where one search of the same states ends:
    the same plan, found after the same number of states."""
    _model, con = constructor(*_depots(tmp_path, "strips", 3))
    whole = LazySearch(con)
    plan = whole.run(20000)
    assert plan is not None
    sliced = LazySearch(con)
    got = None
    while got is None and not sliced.done:
        got = sliced.run(300)
    assert got == plan and sliced.evaluated == whole.evaluated


@pytest.mark.parametrize("seed", [0, 1])
def test_driver_log_2014_is_solved_by_the_search_beside_the_ga_and_val_accepts(val, seed):
    """IPC 2014 driver-log 2 (temporal): the construction misses goal
    atoms and the fallback's states are not enough (no plan at
    --time-limit 20 before); the search's slices between generations find
    one (a fixed number of generations and no time limit: the slices are a
    fixed number of states, the run does not depend on the machine's
    speed), and VAL accepts it."""
    d, p = ipc_extra("ipc-2014/driver-log-temporal-satisficing", 2)
    out = api.solve(api.load(d, p), GAConfig(population=20, generations=40, polish=False),
                    seed=seed)
    assert out.solved, out.validation.message
    verdict = val(d, p, format_plan(out.plan))
    assert verdict.valid, verdict.output


def test_the_climb_resumed_in_slices_is_the_climb_at_once(tmp_path):
    """Slices of 50 states end where one climb of the same states ends."""
    _model, con = constructor(*_depots(tmp_path, "strips", 5))
    whole = HillClimb(con)
    plan = whole.run(20000)
    assert plan is not None and reaches_goal(con, plan)
    sliced = HillClimb(con)
    got = None
    while got is None and not sliced.failed:
        got = sliced.run(50)
    assert got == plan and sliced.evaluated == whole.evaluated


def test_where_the_climb_dead_ends_the_best_first_search_finds_the_plan():
    """IPC 2014 driver-log 1: the helpful actions alone lead the climb to a
    state whose breadth-first search runs dry (a dead end, before
    :data:`PLATEAU` states), and the lazy search from the initial state then
    finds the plan (the search's states count both phases')."""
    d, p = ipc_extra("ipc-2014/driver-log-temporal-satisficing", 1)
    model, con = constructor(d, p)
    search = FirstPlanSearch(con)
    steps = None
    while steps is None and search.evaluated < 20000 and not search.done:
        steps = search.step(1000)
    assert steps is not None
    assert search.climb.failed and search.climb.spent < PLATEAU
    assert search.search is not None
    assert search.evaluated == search.climb.evaluated + search.search.evaluated
    assert missed(con, steps) == 0
    assert evaluate(model, con.chromosome(steps)[None, :]).feasible[0]


def test_parc_printer_2011_2_is_solved_by_the_climb_and_val_accepts(val):
    """IPC 2011 parc-printer 2 (temporal): no plan from the lazy search in
    20,000 states, so none at --time-limit 20 once it ran beside the GA;
    FF's climb reaches the goal in a few hundred states (the construction's
    fallback runs it before the snap walk's search).  A fixed number of
    generations, no time limit (the run does not depend on the machine),
    and VAL accepts the plan."""
    d, p = ipc_extra("ipc-2011/parc-printer-temporal-satisficing", 2)
    out = api.solve(api.load(d, p), GAConfig(population=20, generations=10, polish=False,
                                             stop_when_feasible=True), seed=0)
    assert out.solved, out.validation.message
    verdict = val(d, p, format_plan(out.plan))
    assert verdict.valid, verdict.output


def test_the_depots_time_form_first_population_holds_the_climbs_plan(tmp_path, val):
    """Instance 3 of the crates-and-pallets set in the time form: the
    construction misses goal atoms, the lazy search finds no plan in its
    share of the fallback (it needs 8,200 states), and the snap walk's
    search none in its 5,000 (6 s of CPU); the climb, before the latter,
    finds one in a few hundred, so the first population holds a valid
    plan (VAL)."""
    d, p = _depots(tmp_path, "time", 3)
    out = api.solve(api.load(d, p), GAConfig(generations=0, polish=False), seed=1)
    assert out.evolution.feasible and out.solved, out.validation.message
    verdict = val(d, p, format_plan(out.plan))
    assert verdict.valid, verdict.output


def test_the_search_beside_the_ga_goes_on_from_the_fallbacks(tmp_path):
    """Instance 3 of the crates-and-pallets set (STRIPS), the fallback's
    lazy search given 300 states (it needs 8,200): no plan; the
    construction's constructor handed to the search beside the GA
    (:meth:`FirstPlan.adopt`) brings that lazy search along, its 300 states
    walked already, and the slices go on to a plan that reaches the goal."""
    model, con = constructor(*_depots(tmp_path, "strips", 3))
    assert best_first(con, 300) is None
    kept = con.searched
    assert kept is not None and kept.search.evaluated == 300
    first = FirstPlan(model)
    first.adopt(con)
    assert first.search is kept and first.con is con
    steps = None
    while steps is None and not kept.done and kept.evaluated < 20000:
        steps = kept.step(500)
    assert steps is not None and reaches_goal(con, steps)
    assert evaluate(model, con.chromosome(steps)[None, :]).feasible[0]


def test_the_rows_after_a_fruitless_fallback_stop_when_told(tmp_path):
    """Instance 8 of the crates-and-pallets set (STRIPS): the construction
    misses goal atoms and its fallback finds no plan either; the rows after
    it stop once ``stop`` says so (with a time limit,
    :func:`planner.ga.search.init.rows_stop`: each costs about the first's,
    and the search beside the GA goes on from the fallback's states)."""
    model, _ = constructor(*_depots(tmp_path, "strips", 8))
    kept: list = []
    polls: list = []
    rows = constructed(model.compiled, model.encoding, model.task.goal[0].pos, 4, rng=np.random.default_rng(0), snap=model.task, eps=model.eps,
                       keep=kept.append, stop=lambda: polls.append(1) or len(polls) > 1)
    assert len(kept) == 1 and kept[0].searched is not None
    assert len(rows) == 2 and len(polls) == 2


def test_with_a_time_limit_the_rows_after_a_fruitless_fallback_take_as_long_as_it():
    """:func:`rows_stop`: polled first right after the fallback (4 s into
    the run), it lets the rows run until they took as long (8 s)."""
    times = iter([4.0, 6.0, 7.9, 8.0])
    stop = rows_stop(lambda: next(times))
    assert [stop(), stop(), stop(), stop()] == [False, False, False, True]
