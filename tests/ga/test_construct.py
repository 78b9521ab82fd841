"""The constructed part of the first population (planner.ga.heuristics.construct).

Issue 10 item 2: with the informed operators a few chromosomes of the first
population are constructed (an h_add-guided achiever chain per goal atom, given
to the agent that would finish it first), so that a first valid plan is there
before the first generation; ``operators="paper"`` keeps exactly the paper's
random start.
"""

from __future__ import annotations

import numpy as np
import pytest

from planner.ga import GAConfig, evolve
from planner.ga.heuristics.construct import Constructor, constructed
from planner.ga.sim.bundles import C_END, C_INV, C_POST, C_PRE
from planner.ga.sim.fitness import evaluate, prepare, steps_of
from planner.ga.search.init import init_population, init_random
from planner.grounding import ground
from planner.pddl import load
from planner.plans.planfile import format_plan
from planner.plans.schedule import plan_of
from planner.plans.validate import validate

from ..conftest import ROOT, instance, ipc_extra


def _first_population_plan(val, d, p):
    """The grounded task and the best plan of the first population of
    ``d``/``p`` (no generation, no polish): asserted valid by our validator
    and by VAL."""
    task = ground(*load(d, p))
    res = evolve(task, GAConfig(generations=0, polish=False), rng=np.random.default_rng(1))
    assert res.feasible, res.counts
    plan = plan_of(res.task, res.actions, res.step_agents, res.start, res.duration)
    assert validate(task, plan).valid
    verdict = val(d, p, format_plan(plan))
    assert verdict.valid, verdict.output
    return task, plan


def _task(domain: str, n: int):
    d, p = instance(domain, n)
    return d, p, ground(*load(d, p))


def test_seeded_start_has_a_valid_plan_where_random_start_has_none(val):
    """satellite-time-simple 12 (the issue's 25 s from a random start): the
    first population already holds a valid plan, which VAL accepts; the
    random start (seed_fraction 0) has none in its first population."""
    d, p, task = _task("satellite-time-simple", 12)
    first = GAConfig(generations=0, polish=False)
    seeded = evolve(task, first, rng=np.random.default_rng(1))
    random = evolve(task, first.with_(seed_fraction=0.0), rng=np.random.default_rng(1))
    assert not random.feasible
    assert seeded.feasible, seeded.counts
    plan = plan_of(seeded.task, seeded.actions, seeded.step_agents, seeded.start, seeded.duration)
    assert validate(task, plan).valid
    verdict = val(d, p, format_plan(plan))
    assert verdict.valid, verdict.output


def test_case_study_is_solved_from_the_first_population(val):
    """The paper's underwater case study (numeric batteries, durative
    actions, population 100): a constructed chromosome is valid (VAL)."""
    d = ROOT / "domains" / "underwater.pddl"
    p = ROOT / "problems" / "underwater" / "case-study.pddl"
    task = ground(*load(d, p))
    res = evolve(task, GAConfig(generations=0, polish=False, population=100),
                 rng=np.random.default_rng(3))
    assert res.feasible, res.counts
    plan = plan_of(res.task, res.actions, res.step_agents, res.start, res.duration)
    verdict = val(d, p, format_plan(plan))
    assert verdict.valid, verdict.output


@pytest.mark.parametrize("domain,n", [("logistics", 4), ("satellite", 5), ("gripper", 3),
                                      ("satellite-time", 4)])
def test_constructed_rows_reach_every_goal_atom(domain, n):
    """On STRIPS and temporal benchmarks the construction alone reaches the
    whole goal (numeric conditions aside, these have none that bind)."""
    _, _, task = _task(domain, n)
    model = prepare(task, GAConfig())
    rows = constructed(model.compiled, model.encoding, model.task.goal[0].pos, 3,
                       rng=np.random.default_rng(0), snap=model.task, eps=model.eps)
    pop = np.zeros((3, max(len(r) for r in rows)), dtype=np.int32)
    for i, r in enumerate(rows):
        pop[i, :len(r)] = r
    fit = evaluate(model, pop)
    assert fit.feasible.all(), fit.counts


def test_paper_operators_keep_the_random_start():
    """``operators="paper"`` draws exactly init_random's population, and leaves
    the generator where init_random leaves it (the later draws are the same)."""
    _, _, task = _task("satellite-time-simple", 3)
    config = GAConfig.paper()
    model = prepare(task, config)
    r1, r2 = np.random.default_rng(7), np.random.default_rng(7)
    a = init_population(model, config, 100, 12, 10, rng=r1)
    b = init_random(model.encoding, 100, 12, 10, rng=r2,
                    agent_gene_rate=config.agent_gene_rate)
    assert np.array_equal(a, b)
    assert r1.random() == r2.random()


def test_seeded_start_is_deterministic_and_keeps_most_rows_random():
    _, _, task = _task("satellite-time-simple", 5)
    config = GAConfig(seed_fraction=0.05)
    model = prepare(task, config)
    a = init_population(model, config, 200, 12, 10, rng=np.random.default_rng(4))
    b = init_population(model, config, 200, 12, 10, rng=np.random.default_rng(4))
    assert np.array_equal(a, b)
    fit = evaluate(model, a)
    assert 1 <= fit.feasible.sum() <= 10           # the 10 constructed rows
    assert fit.feasible[-10:].any() and not fit.feasible[:190].any()


def test_without_a_kept_construction_the_start_is_the_random_one():
    """satellite-numeric 2: every construction runs out of fuel and misses
    more than 5 % of the goal, none is kept, and the population and the
    generator's later draws are the random start's (the construction draws
    from a spawned child generator)."""
    _, _, task = _task("satellite-numeric", 2)
    config = GAConfig()
    model = prepare(task, config)
    r1, r2 = np.random.default_rng(1), np.random.default_rng(1)
    a = init_population(model, config, 200, 12, 10, rng=r1)
    b = init_random(model.encoding, 200, 12, 10, rng=r2,
                    agent_gene_rate=config.agent_gene_rate)
    assert np.array_equal(a, b)
    assert r1.random() == r2.random()


@pytest.mark.parametrize("variant, n", [
    ("ipc-1998/logistics-round-1-adl", 1), ("ipc-1998/logistics-round-1-adl", 2),
    ("ipc-2004/promela-optical-telegraph-strips", 1),
    ("ipc-2004/promela-optical-telegraph-strips", 2),
    ("ipc-2004/settlers-strips", 2), ("ipc-2002/settlers-numeric-automatic", 2)])
def test_the_first_population_holds_a_valid_plan(val, variant, n):
    """The constructed start, where before no row of the first population
    was valid and instances 1 were unsolved in 30 s (VAL checks the plan):

    - IPC-1998 logistics (ADL): a package rides along by a conditional
      effect and must be unloaded (a delete-only step) before it can be
      loaded again; every goal atom is reached only by making such facts
      false and by taking the split conditional effect's variant that
      applies in the state reached;
    - IPC-2004 promela optical telegraph, the STRIPS variant (no derived
      predicates): the goal, every process blocked, holds only in one joint
      configuration that no goal atom's achiever chain leads to; the
      best-first start, before only for PDDL 2.2 tasks, now starts a plain
      task whose construction misses more than :data:`LOST` of the goal
      atoms;
    - settlers 2, both variants: the goal asks for houses (``(>= (housing
      l) 2)``) and each step on the way for amounts (a sawmill takes two
      timber, a house wood and stone); the construction repeats the step
      that moves such a condition the right way (fell timber, saw wood,
      break stone), its own conditions first."""
    d, p = ipc_extra(variant, n)
    task, plan = _first_population_plan(val, d, p)


def test_match_cellar_is_constructed_with_each_fuse_mended_in_a_light(val):
    """IPC-2011 match-cellar 1 (three matches, six fuses): ``mend_fuse``
    needs ``(light ?m)`` over all, which ``light_match`` adds at its start
    and deletes at its end.  The construction places its steps in the
    kernel's snap walk, so it sees the light while the match burns and
    mends each fuse during it; simulated start-to-end it saw the light gone
    and reached no fuse.  The first population holds a valid plan without
    a generation or the polish, and VAL accepts it."""
    d, p = ipc_extra("ipc-2011/match-cellar-temporal-satisficing", 1)
    task, plan = _first_population_plan(val, d, p)
    mends = [s for s in plan.steps if s.name == "mend_fuse"]
    assert len(mends) == 6
    model = prepare(task, GAConfig())
    compressed = constructed(model.compiled, model.encoding, model.task.goal[0].pos, 1,
                             rng=np.random.default_rng(0))
    assert not evaluate(model, np.asarray(compressed, dtype=np.int32)).feasible.any()


def test_a_compiled_airport_twin_is_constructed_with_its_taxis_and_its_landing_window(val):
    """IPC-2004's compiled time-window airport 3: the runway's landing window
    is ``land_1`` (it occupies the runway segments), after ``idle_1``, both
    needing ``(landing_global)`` over all, which the envelope
    ``landing_wrapper`` adds at its start and deletes at its end; the goal
    asks for ``(landed_last)`` and for two airplanes' taxis (one to park,
    one to take off).  The construction places the window chain inside the
    envelope but misses the taxis; the search over the snap walk's states
    ran out of its states on them, the compressed search completes them and
    the walk lays them out around the window.  The first population holds a
    valid plan without a generation or the polish, and VAL accepts it."""
    d, p = ipc_extra("ipc-2004/airport-temporal-time-windows-compiled-strips", 3)
    task, plan = _first_population_plan(val, d, p)
    names = {s.name for s in plan.steps}
    assert {"landing_wrapper", "idle_1", "land_1", "park_seg_pp_0_60_south",
            "takeoff_seg_rwe_0_50_south"} <= names


@pytest.mark.parametrize("variant, n", [
    ("satellite-time-simple", 12), ("satellite-time", 4),
    ("ipc-2011/match-cellar-temporal-satisficing", 2), ("case-study", 0)])
def test_the_kernel_walks_a_constructed_row_as_the_construction_placed_it(variant, n):
    """The construction's simulation of a durative task is the kernel's:
    every step it placed, the kernel's walk of its row applies, in the
    same order, with no fault (a step that could not start, an end
    condition that failed, an over-all condition broken while its action
    ran)."""
    if variant == "case-study":
        d = ROOT / "domains" / "underwater.pddl"
        p = ROOT / "problems" / "underwater" / "case-study.pddl"
    elif "/" in variant:
        d, p = ipc_extra(variant, n)
    else:
        d, p = instance(variant, n)
    task = ground(*load(d, p))
    model = prepare(task, GAConfig())
    con = Constructor(model.compiled, model.encoding, model.task.goal[0].pos,
                      snap=model.task, eps=model.eps)
    for seed in range(3):
        steps = con.plan(np.random.default_rng(seed))
        row = np.asarray(con.chromosome(steps), dtype=np.int32)[None, :]
        counts = evaluate(model, row).counts[0]
        assert counts[[C_PRE, C_POST, C_END, C_INV]].tolist() == [0, 0, 0, 0]
        assert list(steps_of(model, row[0]).actions) == steps


@pytest.mark.parametrize("form", ["strips", "numeric"])
@pytest.mark.parametrize("seed", [1, 2])
def test_a_depots_tower_rebuilt_is_constructed_whole(tmp_path, val, form, seed):
    """bench_depots' instance 5 (10 crates in towers of 4 on 3 pallets, 3
    hoists, 2 trucks; problem seed 5): every tower is taken down and built
    anew.  Before issue 24 the construction stopped after 12-22 steps with
    5-6 of the 10 goal atoms missed, in every form and seed: a hoist freed
    by putting its crate back on the one it had just cleared, a crate
    fetched before its place was cleared by the same hoist, an achiever
    that needed the crate it was lifting to be at the place already.  Now
    the first population holds a valid plan (VAL)."""
    from planner.experiments import depots as dp
    counts = ("depots", "distributors", "trucks", "pallets", "hoists", "crates")
    problem = dp.random_depots(**dict(zip(counts, dp.IPC_LIKE[4])), form=form, seed=5,
                               rng=np.random.default_rng(5), name=f"depots-{form}-5")
    p = tmp_path / "instance-5.pddl"
    p.write_text(dp.depots_pddl(problem))
    d = ROOT / "domains" / dp.DOMAIN_FILES[form]
    task = ground(*load(d, p))
    res = evolve(task, GAConfig(generations=0, polish=False), rng=np.random.default_rng(seed))
    assert res.feasible, res.counts
    plan = plan_of(res.task, res.actions, res.step_agents, res.start, res.duration)
    assert validate(task, plan).valid
    verdict = val(d, p, format_plan(plan))
    assert verdict.valid, verdict.output
