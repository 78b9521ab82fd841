"""The snap walk of durative tasks (planner.ga.sim.simulate), on real files:
actions run during others, a start waits only for what it interferes with,
and an end or a broken over-all condition is counted; VAL checks the timed
plans the walk gives."""

from __future__ import annotations

import warnings
from pathlib import Path

import numpy as np
import pytest

from planner.ga import GAConfig, prepare
from planner.ga.sim.fitness import FitnessModel
from planner.ga.sim.simulate import Simulation, ceil_grid, simulate, snap_parts
from planner.grounding import ground
from planner.pddl import load
from planner.plans.plan import Plan, PlanStep
from planner.plans.planfile import format_plan

from ..conftest import ROOT, instance, ipc_extra, run_val_many
from .tasks import dense_rows, genes, keys_task

EPS = 0.01


def _model(domain: Path, problem: Path) -> FitnessModel:
    return prepare(ground(*load(domain, problem)), GAConfig())


def _walk(model: FitnessModel, *labels: str) -> Simulation:
    chromosome = genes(model.task, model.encoding, *labels)
    return simulate(model.task, model.encoding, chromosome, model.eps)


def _timed(model: FitnessModel, sim: Simulation) -> dict[str, tuple[float, float]]:
    """Each applied step's (start, duration) by its label."""
    acts = model.task.actions
    return {acts[a].label[1:-1]: (t, d) for a, t, d in zip(sim.actions, sim.start, sim.duration)}


def _plan_text(model: FitnessModel, sim: Simulation) -> str:
    """The walk's applied steps at its times, as a plan file."""
    acts = model.task.actions
    steps = tuple(PlanStep(acts[a].name, acts[a].args, start=t,
                           duration=d if acts[a].durative else None)
                  for a, t, d in zip(sim.actions, sim.start, sim.duration))
    return format_plan(Plan(steps, temporal=True))


def _faults(sim: Simulation) -> dict[str, int]:
    return {"precondition": sim.precondition, "postcondition": sim.postcondition,
            "end": sim.end, "invariant": sim.invariant}


NONE = {"precondition": 0, "postcondition": 0, "end": 0, "invariant": 0}


def _up_pddl(name: str) -> Path:
    up = pytest.importorskip("unified_planning")
    folder = Path(up.__file__).parent / "test" / "pddl" / name
    if not (folder / "domain.pddl").is_file():
        pytest.skip(f"unified_planning has no test/pddl/{name}")
    return folder


def _up_example(name: str, tmp_path_factory) -> tuple[Path, Path]:
    """unified-planning's example ``name`` in PDDL by UP's writer."""
    pytest.importorskip("unified_planning")
    from unified_planning.io import PDDLWriter
    from unified_planning.test.examples import get_example_problems
    with warnings.catch_warnings():
        warnings.simplefilter("ignore")
        problem = get_example_problems()[name].problem
    folder = tmp_path_factory.mktemp(name)
    writer = PDDLWriter(problem)
    writer.write_domain(str(folder / "domain.pddl"))
    writer.write_problem(str(folder / "problem.pddl"))
    return folder / "domain.pddl", folder / "problem.pddl"


@pytest.fixture(scope="module")
def up_matchcellar_example(tmp_path_factory) -> tuple[Path, Path]:
    """unified-planning's own ``matchcellar`` example (one light fluent, a
    mend needs it at start, over all and at end)."""
    return _up_example("matchcellar", tmp_path_factory)


@pytest.fixture(scope="module")
def up_temporal_conditional_example(tmp_path_factory) -> tuple[Path, Path]:
    """unified-planning's ``temporal_conditional`` example: take_ok's
    conditional end effect needs the giver set_giver sets from its start to
    its end."""
    return _up_example("temporal_conditional", tmp_path_factory)


def test_ceil_grid_rounds_up_to_the_plan_files_decimals():
    assert ceil_grid(46 / 14) == 3.286
    assert ceil_grid(0.01 + 3.286) == 3.296     # a sum just above a grid point stays on it
    assert ceil_grid(5.0) == 5.0 and ceil_grid(0.0) == 0.0


@pytest.mark.parametrize("where", [("satellite-time", 1), ("underwater", "case-study"),
                                   ("ipc-2011/turn-and-open-temporal-satisficing", 1)])
def test_the_five_item_sets_split_what_each_action_reads_and_writes(where, request):
    # the walk orders happenings by them; together they are the scheduler's
    # and the kernel's reads and writes of the action
    from planner.grounding.interference import reads_writes

    task = ground(*load(*_files(where, request)))
    for a in task.actions:
        p = snap_parts(task, a)
        assert (set(p.sr | p.ir | p.er), set(p.sw | p.ew)) == reads_writes(task, a), a.label


def test_mend_fuse_runs_during_light_match_and_val_accepts_it(val):
    folder = _up_pddl("matchcellar")
    d, p = folder / "domain.pddl", folder / "problem.pddl"
    model = _model(d, p)
    sim = _walk(model, "match0", "light_match match0", "mend_fuse fuse0 match0")
    assert _faults(sim) == NONE and sim.goal == 2       # two of the three fuses left
    times = _timed(model, sim)
    light, mend = times["light_match match0"], times["mend_fuse fuse0 match0"]
    # the mend needs the light over all only (an open interval): it starts at
    # the light's instant, and ends before the match goes out
    assert mend[0] == pytest.approx(light[0])
    assert mend[0] + mend[1] < light[0] + light[1]
    verdict = val(d, p, _plan_text(model, sim))
    assert "Plan executed successfully" in verdict.output   # only the goal is unmet
    assert "Goal not satisfied" in verdict.output


def test_mend_fuse_before_any_light_fails_its_over_all_condition():
    folder = _up_pddl("matchcellar")
    model = _model(folder / "domain.pddl", folder / "problem.pddl")
    sim = _walk(model, "match0", "mend_fuse fuse0 match0", "light_match match0")
    assert _faults(sim) == {**NONE, "postcondition": 1}  # (light match0) over all
    assert [model.task.actions[a].name for a in sim.actions] == ["light_match"]


def test_a_second_mend_waits_for_the_hand_and_stays_within_the_match(val):
    d, p = ipc_extra("ipc-2011/match-cellar-temporal-satisficing", 1)
    model = _model(d, p)
    sim = _walk(model, "match0", "light_match match0", "mend_fuse fuse0 match0",
                "mend_fuse fuse1 match0")
    assert _faults(sim) == NONE and sim.goal == 4
    times = _timed(model, sim)
    first, second = times["mend_fuse fuse0 match0"], times["mend_fuse fuse1 match0"]
    # the hand is free at the first mend's end: the second starts eps later
    assert second[0] == pytest.approx(first[0] + first[1] + EPS)
    assert sim.makespan == pytest.approx(max(5.0, second[0] + second[1]))
    verdict = val(d, p, _plan_text(model, sim))
    assert "Plan executed successfully" in verdict.output


def test_up_matchcellar_example_is_solved_by_its_obvious_chromosome(val, up_matchcellar_example):
    d, p = up_matchcellar_example
    model = _model(d, p)
    assert model.encoding.implicit_agent          # one cellar worker does it all
    labels = [model.encoding.agents[0]]
    for k in (1, 2, 3):
        labels += [f"light_match m{k}", f"mend_fuse f{k}"]
    sim = _walk(model, *labels)
    assert _faults(sim) == NONE and sim.goal == 0
    times = _timed(model, sim)
    # each match is lit after the last one went out (one light fluent), the
    # mend eps after it
    assert times["light_match m2"][0] == pytest.approx(6.0 + EPS)
    assert times["mend_fuse f2"][0] == pytest.approx(6.0 + 2 * EPS)
    verdict = val(d, p, _plan_text(model, sim))
    assert verdict.valid, verdict.output
    assert sim.makespan == pytest.approx(times["light_match m3"][0] + 6.0)


def test_a_mend_outlasting_the_match_breaks_its_invariant_and_its_end(up_matchcellar_example):
    # the second mend waits for the hand (5.01) and would end at 10.02, after
    # the match goes out at 6: its over-all (light) breaks there, and its end
    # finds no light
    model = _model(*up_matchcellar_example)
    first = model.encoding.agents[0]
    sim = _walk(model, first, "light_match m1", "mend_fuse f1", "mend_fuse f2")
    assert _faults(sim) == {**NONE, "end": 1, "invariant": 1}
    assert len(sim.actions) == 3       # the starts applied; the faults came later


def test_turn_to_starts_right_after_calibrate_starts(val):
    # calibrate reads (pointing satellite1 star0) at start only, so the turn
    # away may start eps after calibrate starts, not after it ends
    d, p = instance("satellite-time-simple", 3)
    model = _model(d, p)
    s1 = ["satellite1", "switch_on instrument3 satellite1",
          "calibrate satellite1 instrument3 star0",
          "turn_to satellite1 star3 star0", "take_image satellite1 star3 instrument3 infrared0",
          "turn_to satellite1 star4 star3",
          "take_image satellite1 star4 instrument3 spectrograph2",
          "turn_to satellite1 phenomenon5 star4",
          "take_image satellite1 phenomenon5 instrument3 spectrograph2",
          "turn_to satellite1 phenomenon7 phenomenon5",
          "take_image satellite1 phenomenon7 instrument3 spectrograph2"]
    s0 = ["satellite0", "turn_to satellite0 phenomenon5 star4"]
    sim = _walk(model, *s1, *s0)
    assert _faults(sim) == NONE and sim.goal == 0
    times = _timed(model, sim)
    switch = times["switch_on instrument3 satellite1"]
    calibrate = times["calibrate satellite1 instrument3 star0"]
    turn = times["turn_to satellite1 star3 star0"]
    assert calibrate[0] == pytest.approx(switch[0] + switch[1])  # needs power over all only
    assert turn[0] == pytest.approx(calibrate[0] + EPS)
    assert turn[0] < calibrate[0] + calibrate[1]
    # the other satellite is not held up by the first one's steps
    assert times["turn_to satellite0 phenomenon5 star4"][0] == 0.0
    verdict = val(d, p, _plan_text(model, sim))
    assert verdict.valid, verdict.output
    assert verdict.value == pytest.approx(sim.makespan)


def test_an_end_that_breaks_a_running_over_all_condition_counts_as_invariant(val):
    # bake-ceramic1 (15) needs its kiln ready over all; fire-kiln1 (8) makes
    # it ready at start and not at end, fire-kiln2 (20) outlasts the bake
    d, p = ipc_extra("ipc-2011/temporal-machine-shop-temporal-satisficing", 1)
    model = _model(d, p)
    agent = model.encoding.agents[0]
    short = _walk(model, agent, "fire-kiln1 kiln0", "bake-ceramic1 pone0 kiln0")
    assert _faults(short) == {**NONE, "invariant": 1}
    assert _timed(model, short)["bake-ceramic1 pone0 kiln0"][0] == pytest.approx(0.0)
    assert not val(d, p, _plan_text(model, short)).valid
    long = _walk(model, agent, "fire-kiln2 kiln0", "bake-ceramic1 pone0 kiln0")
    assert _faults(long) == NONE and long.makespan == pytest.approx(20.0)
    assert "Plan executed successfully" in val(d, p, _plan_text(model, long)).output


def test_an_end_that_makes_what_a_start_needs_over_all_is_not_stretched(val):
    # ptwo0 is baked at 10 (the first make-structure needs it); the second
    # needs pthree0 treated over all, which treat-ceramic1's end makes true:
    # that end happens first.  It used to be stretched to end with the
    # make-structure (treat-ceramic1 at 8-11, after pthree0's bake ended at 5),
    # its over-all (baking pthree0) broken and uncounted: on temporal-machine-
    # shop 2014-1 the search's "valid" plans, which VAL rejected
    d, p = ipc_extra("ipc-2011/temporal-machine-shop-temporal-satisficing", 1)
    model = _model(d, p)
    sim = _walk(model, model.encoding.agents[0], "fire-kiln2 kiln0",
                "bake-ceramic2 ptwo0 kiln0", "treat-ceramic2 ptwo0",
                "make-structure ptwo0 ptwo0", "bake-ceramic3 pthree0 kiln0",
                "treat-ceramic1 pthree0", "make-structure ptwo0 pthree0")
    assert _faults(sim) == NONE
    times = _timed(model, sim)
    assert times["treat-ceramic1 pthree0"][0] == pytest.approx(0.0)
    assert times["make-structure ptwo0 pthree0"][0] == pytest.approx(10.0)
    assert "Plan executed successfully" in val(d, p, _plan_text(model, sim)).output


def test_an_end_condition_that_fails_when_the_end_happens_counts_as_end(val):
    # car0 leaves the garage junction for junction0-1 and comes back; car1
    # started from the garage meanwhile and left junction0-2 not clear, which
    # the move back needs at its end (map-analyzer, IPC 2014)
    d, p = ipc_extra("ipc-2014/map-analyzer-temporal-satisficing", 1)
    model = _model(d, p)
    agent = model.encoding.agents[0]
    out = ["vehicle_start junction0-2 car0 garage0", "build_road junction0-2 junction0-1 road0",
           "move_vehicle_road junction0-2 junction0-1 car0 road0"]
    back = "move_vehicle_road junction0-1 junction0-2 car0 road0"
    sim = _walk(model, agent, *out, "vehicle_start junction0-2 car1 garage1", back)
    assert _faults(sim) == {**NONE, "end": 1}
    times = _timed(model, sim)
    there = times["move_vehicle_road junction0-2 junction0-1 car0 road0"]
    # the move back writes what the move there reads and writes at its end:
    # that end happens first, and the move back starts eps after it
    assert times[back][0] == pytest.approx(ceil_grid(there[0] + there[1]) + EPS)
    assert not val(d, p, _plan_text(model, sim)).valid
    alone = _walk(model, agent, *out, back)    # without car1 the junction stays clear
    assert _faults(alone) == NONE
    assert "Plan executed successfully" in val(d, p, _plan_text(model, alone)).output


def test_take_ok_ends_inside_set_giver_and_val_accepts_it(val, up_temporal_conditional_example):
    # set_giver provides the giver take_ok's end needs and takes it away at
    # its own end: it starts late enough that take_ok ends inside it (the
    # provider window), not after take_ok's end as every other interference
    d, p = up_temporal_conditional_example
    model = _model(d, p)
    sim = _walk(model, model.encoding.agents[0], "take_ok o1 o2", "set_giver o2")
    assert _faults(sim) == NONE and sim.goal == 0
    take, giver = (_timed(model, sim)[k] for k in ("take_ok o1 o2", "set_giver o2"))
    assert giver[0] == pytest.approx(take[0] + take[1] + EPS - giver[1])
    assert take[0] < giver[0] < take[0] + take[1] < giver[0] + giver[1]
    verdict = val(d, p, _plan_text(model, sim))
    assert verdict.valid, verdict.output


def test_a_provider_window_holds_the_end_inside_it_or_lets_it_happen_first():
    model = prepare(keys_task(), GAConfig())
    agent = model.encoding.agents[0]
    # k1's hold outlasts the use from the start; k2's starts late enough
    for key, start in (("k1", 0.0), ("k2", 2.0 + EPS - 1.5)):
        sim = _walk(model, agent, f"use {key} d2", f"hold {key}")
        assert _faults(sim) == NONE
        assert _timed(model, sim)[f"hold {key}"][0] == pytest.approx(start)
    # a noisy door hushed while the use ends, or oiled for good
    for quiet in ("hush d1", "oil d1"):
        sim = _walk(model, agent, "use k1 d1", "hold k1", quiet)
        assert _faults(sim) == NONE and sim.goal == 1
    # k3's hold is too short to hold an end inside it: the use ends first
    sim = _walk(model, agent, "use k3 d2", "hold k3")
    assert _faults(sim) == {**NONE, "end": 1}
    assert _timed(model, sim)["hold k3"][0] == pytest.approx(2.0 + EPS)


#: real durative tasks, with the objects whose tasks the random rows use
WALKED = {
    "match-cellar": (("ipc-2011/match-cellar-temporal-satisficing", 1), "all"),
    "machine-shop": (("ipc-2011/temporal-machine-shop-temporal-satisficing", 1),
                     ("kiln0", "pone0", "ptwo0", "pthree0")),
    "map-analyzer": (("ipc-2014/map-analyzer-temporal-satisficing", 1),
                     ("junction0-2", "junction0-1", "junction1-2", "car0", "car1", "garage0",
                      "garage1", "road0", "road1")),
    "satellite-time": (("satellite-time", 1), "all"),
    "underwater": (("underwater", "case-study"), "all"),
    "up-matchcellar": (("up", "matchcellar"), "all"),
}


def _files(where: tuple, request) -> tuple[Path, Path]:
    name, n = where
    if name == "up":
        return request.getfixturevalue(f"up_{n}_example")
    if name == "underwater":
        return ROOT / "domains" / "underwater.pddl", ROOT / "problems" / "underwater" / f"{n}.pddl"
    return ipc_extra(name, n) if "/" in name else instance(name, n)


@pytest.mark.parametrize("case", sorted(WALKED))
def test_val_executes_the_walks_plan_exactly_when_no_end_or_invariant_failed(case, request):
    # the plan of a random chromosome's applied steps at the walk's times:
    # VAL runs it through (the goal aside) when the walk counted no end and
    # no invariant fault, and rejects it when it counted one
    where, objects = WALKED[case]
    d, p = _files(where, request)
    model = _model(d, p)
    pop = dense_rows(model.encoding, objects, 60, 16, rng=np.random.default_rng(1))
    sims = [simulate(model.task, model.encoding, row, model.eps) for row in pop]
    sims = [s for s in sims if s.actions]
    verdicts = run_val_many(d, p, [_plan_text(model, s) for s in sims])
    ran = ["Plan executed successfully" in v.output for v in verdicts]
    assert ran == [s.end + s.invariant == 0 for s in sims]
    assert len(sims) >= 20
