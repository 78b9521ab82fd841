"""The vectorised fitness agrees with the semantics oracle, and its terms."""

from __future__ import annotations

import numpy as np
import pytest

from planner.ga import GAConfig, build_encoding, evaluate, infer_agent_type, prepare
from planner.ga.search.init import init_random
from planner.ga.sim.simulate import simulate
from planner.grounding import semantics as sem

from ..conftest import ROOT, instance, ipc_extra
from .tasks import dense_rows, genes, keys_task, robots_task, rover_task


def _ground(domain: str, n: int):
    return _ground_files(*instance(domain, n))


def _ground_files(domain, problem):
    from planner.grounding import ground
    from planner.pddl import load
    return ground(*load(domain, problem))


def _up_example(tmp_path, name):
    """unified-planning's example ``name``, written as PDDL by UP's writer
    and grounded (skips without unified-planning)."""
    pytest.importorskip("unified_planning")
    import warnings

    from unified_planning.io import PDDLWriter
    from unified_planning.test.examples import get_example_problems
    with warnings.catch_warnings():
        warnings.simplefilter("ignore")
        writer = PDDLWriter(get_example_problems()[name].problem)
    writer.write_domain(str(tmp_path / "domain.pddl"))
    writer.write_problem(str(tmp_path / "problem.pddl"))
    return _ground_files(tmp_path / "domain.pddl", tmp_path / "problem.pddl")


def _check_against_oracle(task, config, n=150, active=14, seed=0, objects=None):
    """The kernel's counts, final facts (and for a durative task its times)
    against the reference's on random chromosomes; with ``objects``, of the
    tasks over those objects only (dense rows, whose steps meet)."""
    model = prepare(task, config)
    enc = model.encoding
    rng = np.random.default_rng(seed)
    if objects is None:
        pop = init_random(enc, n, active, 4, rng=rng, agent_gene_rate=0.2)
        # make some rows start with an agent, so that long applicable prefixes occur
        pop[: n // 2, 0] = rng.integers(1, enc.n_agents + 1, size=n // 2)
    else:
        pop = dense_rows(enc, objects, n, active, rng=rng)
    fit = evaluate(model, pop)
    names = ["precondition", "postcondition", "orphan", "unbound", "goal", "applied"]
    if model.task.durative:      # the snap walk's faults at ends
        names += ["end", "invariant"]
    applied_any = 0
    for i in range(n):
        s = simulate(model.task, enc, pop[i], model.eps)
        got = {k: int(fit.count(k)[i]) for k in names}
        want = {k: len(s.actions) if k == "applied" else getattr(s, k) for k in names}
        assert got == want, f"row {i}: {pop[i].tolist()}"
        assert (fit.final_facts[i] == s.state.facts).all()
        assert bool(fit.feasible[i]) == (sum(want.values()) - want["applied"] == 0
                                         and bool((pop[i] > 0).any() and
                                                  enc.is_agent_gene(pop[i]).any()))
        if model.task.durative:
            _check_times(model, pop[i], fit.makespan[i], s)
        applied_any += len(s.actions) > 0
    assert applied_any > n // 4  # the comparison exercised applied steps


def _check_times(model, chromosome, makespan, s):
    """The kernel's applied steps of a durative task start and last as the
    reference's (the plan written is the walk's), and end at its makespan."""
    from planner.ga.sim.fitness import timed_steps

    steps = timed_steps(model, chromosome)
    row = chromosome.tolist()
    assert (steps.actions, steps.agents) == (s.actions, s.agents), f"row {row}"
    assert steps.start == pytest.approx(s.start, abs=1e-9), f"row {row}"
    assert steps.duration == pytest.approx(s.duration, abs=1e-9), f"row {row}"
    assert makespan == pytest.approx(s.makespan, abs=1e-9), f"row {row}"


def test_fitness_matches_semantics_on_a_multi_agent_strips_task():
    _check_against_oracle(robots_task(), GAConfig(agent_type="robot"))


def test_fitness_matches_semantics_on_a_durative_numeric_task():
    _check_against_oracle(rover_task(), GAConfig(), active=10)


@pytest.mark.parametrize("domain", ["satellite-numeric", "satellite-time-simple", "logistics"])
def test_fitness_matches_semantics_on_benchmarks(domain):
    _check_against_oracle(_ground(domain, 1), GAConfig(), n=80)


#: temporal IPC domains, each with objects its dense rows keep to
TEMPORAL = {
    "ipc-2011/match-cellar-temporal-satisficing": "all",
    "ipc-2011/temporal-machine-shop-temporal-satisficing": ("kiln0", "pone0", "ptwo0", "pthree0"),
    "ipc-2011/turn-and-open-temporal-satisficing": ("room5", "room6", "door5", "rgripper1",
                                                    "lgripper1", "rgripper2", "lgripper2",
                                                    "ball1"),
    "ipc-2014/map-analyzer-temporal-satisficing": ("junction0-2", "junction0-1", "junction1-2",
                                                   "car0", "car1", "garage0", "garage1",
                                                   "road0", "road1"),
}


@pytest.mark.parametrize("variant", sorted(TEMPORAL))
def test_fitness_matches_the_snap_walk_on_temporal_ipc_domains(variant):
    # required concurrency (a mend during a light, a bake while the kiln is
    # fired, a door opened while its knob is turned) and its broken invariants
    _check_against_oracle(_ground_files(*ipc_extra(variant, 1)), GAConfig(), n=120, active=16,
                          objects=TEMPORAL[variant])


def test_fitness_matches_the_snap_walk_on_up_matchcellar_with_end_conditions(tmp_path):
    # unified-planning's example needs the light at the mend's end too: a mend
    # outlasting its match counts an end fault and an invariant fault
    task = _up_example(tmp_path, "matchcellar")
    _check_against_oracle(task, GAConfig(), n=120, active=16, objects="all")


def test_fitness_matches_the_snap_walk_on_provider_windows():
    # ends whose condition only another action's start provides (a key held,
    # a door hushed or oiled): the provider starts late enough that the end
    # falls inside it, or the end happens first where it cannot
    _check_against_oracle(keys_task(), GAConfig(), n=200, active=10, objects="all")


def test_fitness_matches_the_snap_walk_on_up_temporal_conditional(tmp_path):
    # unified-planning's example: take_ok's conditional end effect needs the
    # giver that set_giver provides from its start to its end
    task = _up_example(tmp_path, "temporal_conditional")
    _check_against_oracle(task, GAConfig(), n=120, active=8, objects="all")


@pytest.mark.parametrize("problem", ["one-auv", "case-study"])
def test_fitness_matches_the_snap_walk_with_commuting_fluents(problem):
    # every task of an AUV draws on its battery, a commuting fluent: its
    # tasks overlap, their events eps apart
    task = _ground_files(ROOT / "domains" / "underwater.pddl",
                         ROOT / "problems" / "underwater" / f"{problem}.pddl")
    _check_against_oracle(task, GAConfig(energy_fluent="battery"), n=100, active=16,
                          objects="all")


def test_agent_type_inference_rule():
    assert infer_agent_type(robots_task()) is None      # 'light' has no robot
    assert infer_agent_type(rover_task()) == "rover"
    assert infer_agent_type(_ground("satellite", 1)) == "satellite"
    assert infer_agent_type(_ground("logistics", 1)) == "vehicle"
    assert infer_agent_type(_ground("gripper", 1)) is None
    assert infer_agent_type(_ground("blocks", 1)) is None


def test_binding_table_binds_the_agent_argument():
    task = robots_task()
    enc = build_encoding(task, "robot")
    assert enc.agents == ("r1", "r2")
    for t in range(enc.n_tasks):
        for ag in range(enc.n_agents):
            a = task.actions[int(enc.bind[t, ag])]
            if a.name == "light":
                assert enc.bind[t, 0] == enc.bind[t, 1]   # agent-free: any agent
            else:
                assert a.args[0] == enc.agents[ag]
    implicit = build_encoding(task)
    assert implicit.implicit_agent and implicit.n_agents == 1
    assert implicit.n_tasks == task.num_actions


def test_mission_level_penalties_and_cost_terms():
    task = rover_task()
    model = prepare(task, GAConfig())
    enc = model.encoding
    plan = genes(task, enc, "u1", "navigate u1 p0 p1", "sample u1 p1",
                  "u2", "sample u2 p2")
    orphan = np.concatenate([genes(task, enc, "sample u1 p1"), plan])
    useless = np.concatenate([plan, genes(task, enc, "u1", "navigate u1 p1 p0")])
    useless[0:3] = 0
    L = 8
    pop = np.zeros((4, L), dtype=np.int32)
    pop[0, :len(plan)] = plan
    pop[1, :len(orphan)] = orphan
    pop[2, :2] = genes(task, enc, "sample u1 p1", "sample u2 p2")  # no agent gene
    pop[3, :5] = genes(task, enc, "u2", "sample u2 p2", "u1", "navigate u1 p0 p2",
                        "navigate u1 p2 p0")
    fit = evaluate(model, pop)
    assert fit.feasible.tolist() == [True, False, False, False]
    # u1 navigates 10 / speed 2 = 5, then samples 3 from 5 on (sample needs
    # (at u1 p1) over all only: an open interval, so it starts at the instant
    # the arrival makes it true); u2 samples 3 in parallel
    assert fit.makespan[0] == pytest.approx(8.0)
    assert fit.sum_agent_time[0] == pytest.approx(8.0 + 3.0)
    assert fit.energy[0] == pytest.approx(10.0)           # the metric: fuel 'used'
    assert fit.count("agents_useful")[0] == 2
    assert fit.count("orphan")[1] == 1
    assert fit.count("no_agent")[2] == 1 and fit.count("orphan")[2] == 2
    # row 3: u1 navigates away and back (12 > 15 - 12? no: second fails on energy)
    assert fit.count("precondition")[3] == 1 and fit.count("goal")[3] == 1
    cfg = model.config
    assert fit.cost[0] == pytest.approx(10.0 / model.energy_scale - cfg.award_feasible
                                        - 2 * cfg.award_agent)
    assert model.objective == "energy"


def test_idle_agent_is_a_soft_penalty():
    task = rover_task()
    model = prepare(task, GAConfig())
    enc = model.encoding
    row = genes(task, enc, "u1", "navigate u1 p0 p1", "sample u1 p1", "u2", "sample u2 p2",
                 "u2", "navigate u2 p2 p0")
    idle = genes(task, enc, "u2", "sample u2 p2", "unload u2 p2", "navigate u2 p2 p1",
                  "sample u2 p1", "u1", "navigate u1 p0 p2")
    pop = np.zeros((2, 8), dtype=np.int32)
    pop[0, :len(row)] = row
    pop[1, :len(idle)] = idle
    fit = evaluate(model, pop)
    assert fit.count("idle_agent").tolist() == [0, 1]
    assert fit.feasible[1]                      # a useless agent does not make it invalid
    s = simulate(task, enc, pop[1])
    assert any(sem.holds(g, s.state) for g in task.goal)


def test_conditional_effects_are_split_before_compiling():
    import dataclasses

    from planner.errors import GroundingError
    from planner.ga.sim.compiled import compile_task
    from planner.grounding.task import ConditionalEffect, Effect
    task = robots_task()
    a = task.actions[0]
    cond = dataclasses.replace(a, start_effect=dataclasses.replace(
        a.start_effect, conditional=(ConditionalEffect((a.start,), Effect()),)))
    bad = dataclasses.replace(task, actions=(cond,) + task.actions[1:])
    with pytest.raises(GroundingError, match="conditional effects"):
        compile_task(bad)
    model = prepare(bad, GAConfig())  # the split task: the condition always fires here
    assert not any(v.start_effect.conditional for v in model.task.actions)


def test_unknown_agent_type_is_a_planner_error():
    from planner.errors import GroundingError
    with pytest.raises(GroundingError, match="no objects"):
        build_encoding(robots_task(), "submarine")


def test_fitness_keeps_fluent_bounds_as_the_oracle_does():
    # "used" grows by each navigate's distance: bounded to 20, the walk must
    # skip the navigate that would pass it (the kernel by its derived
    # conditions, the oracle by the same conditions on its state)
    from planner.grounding.bounds import with_bounds

    plain = rover_task()
    task = with_bounds(plain, {"used": (None, 20.0)})
    assert task.bounds is not None and len(task.bounds) == 1
    assert with_bounds(plain, {"speed-of-light": (0.0, 1.0)}) is plain
    _check_against_oracle(task, GAConfig(), active=10)
    model, model0 = prepare(task, GAConfig()), prepare(plain, GAConfig())
    rng = np.random.default_rng(3)
    pop = init_random(model.encoding, 150, 10, 4, rng=rng, agent_gene_rate=0.2)
    bounded, free = evaluate(model, pop), evaluate(model0, pop)
    assert (bounded.count("applied") < free.count("applied")).any()
    for i in range(len(pop)):
        assert simulate(task, model.encoding, pop[i]).state.values[
            plain.fluents.index(("used", ()))] <= 20.0
