"""Issue 12 item 3: the search on PDDL 2.2 tasks (timed initial literals and
derived predicates): plans VAL accepts, steps placed in their windows."""

from __future__ import annotations

import numpy as np
import pytest

from planner import api
from planner.ga import GAConfig
from planner.ga.sim.fitness import evaluate, prepare
from planner.grounding.derived import close
from planner.grounding.semantics import State
from planner.plans.planfile import format_plan
from tests.conftest import ROOT, ipc_extra, run_val

FIX = ROOT / "tests" / "fixtures" / "pddl22"
SMALL = GAConfig(population=30, generations=60, patience=20)


def _solve(d, p, config=SMALL, seed=0):
    loaded = api.load(d, p)
    out = api.solve(loaded, config, seed=seed)
    assert out.solved, out.validation.message
    verdict = run_val(d, p, format_plan(out.plan))
    assert verdict.valid, verdict.output
    return out


def test_a_step_needing_a_window_starts_in_it_and_val_accepts():
    out = _solve(FIX / "window-domain.pddl", FIX / "window-p01.pddl")
    (step,) = [s for s in out.plan.steps if s.name.startswith("work")]
    # each reads (open) where its condition is: work-end only at its end,
    # so it may start before the window opens (the snap walk, issue 23)
    start, end = step.start, step.start + step.duration
    assert 10.0 < end < 20.0 and (step.name == "work-end" or 10.0 < start)


def test_derived_goal_reached_through_its_rules_and_val_accepts():
    out = _solve(FIX / "lights-domain.pddl", FIX / "lights-p01.pddl")
    assert out.plan.steps


def test_kernel_recomputes_derived_facts_after_each_step():
    loaded = api.load(FIX / "lights-domain.pddl", FIX / "lights-p01.pddl")
    model = prepare(loaded.task, SMALL)
    assert model.ext is not None
    rng = np.random.default_rng(3)
    pop = rng.integers(0, model.encoding.n_genes, size=(40, 8)).astype(np.int32)
    fit = evaluate(model, pop)
    task = model.task
    for row in range(len(pop)):
        facts = fit.final_facts[row]
        closed = close(task.derived, State(facts.copy(), np.asarray(task.init_values))).facts
        assert (closed == facts).all()


def test_plain_tasks_use_the_plain_kernel():
    loaded = api.load(ROOT / "domains" / "blocksworld.pddl",
                      ROOT / "problems" / "blocksworld" / "p01.pddl")
    assert prepare(loaded.task, SMALL).ext is None


@pytest.mark.parametrize("variant", ["ipc-2004/satellite-complex-time-windows-strips"])
def test_ipc_time_windows_instance_solved_and_val_accepts(variant):
    d, p = ipc_extra(variant)
    out = _solve(d, p, GAConfig(population=40, generations=40, patience=15))
    sends = [s for s in out.plan.steps if s.name == "send_image"]
    assert sends and all(143.0 < s.start and s.start + s.duration < 223.04 for s in sends)


@pytest.mark.parametrize("variant, n", [
    # derived goals on a plateau of the per-goal construction: every line fed
    # and no breaker affected (psr), every process blocked (promela)
    ("ipc-2004/psr-middle-derived-predicates-strips", 3),
    ("ipc-2004/promela-optical-telegraph-derived-predicates-strips", 1),
    # one airplane's long taxi to a runway a landing blocks for a window:
    # the per-goal construction runs out of its budget on the chain
    ("ipc-2004/airport-temporal-time-windows-strips", 4),
])
def test_best_first_start_solves_what_the_construction_misses_and_val_accepts(variant, n):
    from planner.ga.heuristics.construct import Constructor, best_first, reaches_goal

    d, p = ipc_extra(variant, n)
    loaded = api.load(d, p)
    model = prepare(loaded.task, SMALL)
    con = Constructor(model.compiled, model.encoding, model.task.goal[0].pos, model.task)
    steps = best_first(con)
    assert steps is not None and reaches_goal(con, steps)
    fit = evaluate(model, con.chromosome(steps)[None, :])
    assert fit.feasible[0]
    _solve(d, p, GAConfig(population=20, generations=3, patience=3))


def test_constructor_closure_is_the_reference_closure():
    from planner.ga.heuristics.construct import Constructor

    loaded = api.load(FIX / "lights-domain.pddl", FIX / "lights-p01.pddl")
    model = prepare(loaded.task, SMALL)
    con = Constructor(model.compiled, model.encoding, model.task.goal[0].pos, model.task)
    rng = np.random.default_rng(5)
    for _ in range(50):
        facts = rng.random(con.F) < 0.5
        mine = facts.copy()
        con.close(mine, con.init_values.copy())
        ref = close(model.task.derived, State(facts, con.init_values[:-1])).facts
        assert (mine == ref).all()


def test_derived_goal_no_construction_reaches_gets_the_best_first_start_and_val_accepts():
    # (tower a b c) from the Sussman anomaly: the construction reaches a
    # derived fact's body fact by fact, and either order undoes the other
    from planner.ga.heuristics.construct import Constructor, constructed, reaches_goal

    d, p = FIX / "sussman-domain.pddl", FIX / "sussman-p01.pddl"
    model = prepare(api.load(d, p).task, SMALL)
    con = Constructor(model.compiled, model.encoding, model.task.goal[0].pos, model.task)
    assert not any(reaches_goal(con, con.plan(np.random.default_rng(s))) for s in range(5))
    rows = constructed(model.compiled, model.encoding, model.task.goal[0].pos, 3,
                       rng=np.random.default_rng(0), task=model.task)
    assert evaluate(model, rows[0][None, :]).feasible[0]
    out = _solve(d, p, GAConfig(population=10, generations=1, patience=1))
    assert [s.name for s in out.plan.steps][-1] == "stack"
