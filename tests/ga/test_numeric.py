"""Numeric guidance (issue 24): the constructed start counts how many steps
a numeric condition needs, and the repetition operator closes a numeric gap.

The files are unified-planning's own: ``counters/problem2`` (twelve
counters, each one above the one before: 66 increments), ``tpp_metric``
(38 goods bought from markets that sell 4, 9, 17, 9 and 2, then back to
the depot) and the ``counter_to_50`` example written as PDDL by UP's
writer (a counter raised by one, 50 times).
"""

from __future__ import annotations

import re
from pathlib import Path

import numpy as np
import pytest

from planner.ga import GAConfig, evolve
from planner.ga.heuristics import numeric
from planner.ga.search import achievers, mutation, repetition
from planner.ga.sim import rules
from planner.ga.sim.fitness import evaluate, prepare
from planner.grounding import ground
from planner.pddl import load
from planner.plans.planfile import format_plan
from planner.plans.schedule import plan_of
from planner.plans.validate import validate

up = pytest.importorskip("unified_planning")

UP_PDDL = Path(up.__file__).parent / "test" / "pddl"
COUNTERS = (UP_PDDL / "counters" / "domain.pddl", UP_PDDL / "counters" / "problem2.pddl")
TPP = (UP_PDDL / "tpp_metric" / "domain.pddl", UP_PDDL / "tpp_metric" / "problem.pddl")


def _example_files(tmp_path: Path, name: str) -> tuple[Path, Path]:
    """unified-planning's example ``name`` written as PDDL by UP's writer."""
    import warnings

    from unified_planning.io import PDDLWriter
    from unified_planning.test.examples import get_example_problems
    with warnings.catch_warnings():
        warnings.simplefilter("ignore")
        writer = PDDLWriter(get_example_problems()[name].problem)
    d, p = tmp_path / "domain.pddl", tmp_path / "problem.pddl"
    writer.write_domain(str(d))
    writer.write_problem(str(p))
    return d, p


def _files(case: str, tmp_path: Path) -> tuple[Path, Path]:
    return {"counters": COUNTERS, "tpp": TPP}.get(case) or _example_files(tmp_path, case)


def _for_val(domain: Path) -> Path:
    """``domain`` with ``:precondition (and)`` in each action that has none:
    VAL reports "Problem in domain definition!" for an action without a
    precondition, as UP's writer leaves ``counter_to_50``'s increase (the
    same domain: an empty conjunction holds in every state)."""
    text = re.sub(r"(:parameters \([^)]*\))(\s*)(:effect)", r"\1\2:precondition (and)\2\3",
                  domain.read_text())
    out = domain.with_name("domain-val.pddl")
    out.write_text(text)
    return out


def test_gap_direction_and_repetitions():
    # x - 38 >= 0 at x = 0: 38 short, upwards; lots of 17 need three
    assert numeric.gap(-38.0, rules.OP_GE) == 38.0
    assert numeric.direction(-38.0, rules.OP_GE) == 1.0
    assert numeric.repetitions(38.0, 17.0) == 3
    assert numeric.repetitions(34.0, 17.0) == 2
    # x - 50 = 0 at x = 60: 10 too many, downwards; holding: no gap
    assert numeric.gap(10.0, rules.OP_EQ) == 10.0 and numeric.direction(10.0, rules.OP_EQ) == -1
    assert numeric.gap(0.0, rules.OP_LE) == 0.0
    assert numeric.gap(0.0, rules.OP_LT) > 0.0         # strict: past the bound
    assert numeric.hurts(-1.0, 0.0, rules.OP_GE) and not numeric.hurts(1.0, 0.0, rules.OP_GE)


@pytest.mark.parametrize("case", ["counters", "tpp", "counter_to_50"])
@pytest.mark.parametrize("seed", [1, 2, 3])
def test_the_first_population_holds_a_valid_numeric_plan(case, seed, tmp_path, val):
    """No generation, no polish: a constructed row already meets every
    numeric goal (66 increments in the counters' order, purchases that add
    up to 38 and the drive back, 50 increments), valid for our validator
    and for VAL."""
    d, p = _files(case, tmp_path)
    task = ground(*load(d, p))
    res = evolve(task, GAConfig(generations=0, polish=False), rng=np.random.default_rng(seed))
    assert res.feasible, res.counts
    plan = plan_of(res.task, res.actions, res.step_agents, res.start, res.duration)
    assert validate(task, plan).valid
    verdict = val(_for_val(d), p, format_plan(plan))
    assert verdict.valid, verdict.output
    if case == "counter_to_50":
        assert len(plan.steps) == 50
    if case == "counters":
        assert len(plan.steps) >= 66       # 1 + 2 + ... + 11: no shorter plan exists


@pytest.mark.parametrize("n", [1, 2])
def test_a_step_whose_effect_is_its_conditions_quantity_is_a_mover(n, val):
    """tpp-preferences-complex: ``unload`` adds ``(loaded ?g ?t)`` to
    ``(stored ?g)`` and asks ``(> (loaded ?g ?t) 0)``, ``load`` likewise with
    what was bought: at the initial values both move nothing, so the
    constructor built empty rows; read at the values their conditions
    reach, they are movers, and the first population (no generation) holds
    a plan every good's request is stored by, valid for VAL with the
    project's metric."""
    from tests.conftest import ipc_extra

    d, p = ipc_extra("ipc-2006/tpp-preferences-complex", n)
    task = ground(*load(d, p))
    res = evolve(task, GAConfig(generations=0, polish=False), rng=np.random.default_rng(1))
    assert res.feasible, res.counts
    plan = plan_of(res.task, res.actions, res.step_agents, res.start, res.duration)
    mine = validate(task, plan)
    verdict = val(d, p, format_plan(plan))
    assert mine.valid and verdict.valid, verdict.output
    assert verdict.value == pytest.approx(mine.metric, abs=1e-6)


def test_repetition_closes_a_numeric_goals_gap(tmp_path):
    """A row of 3 increments of the counter to 50: the repetition repeats
    the increment 47 times; the result meets the goal."""
    d, p = _example_files(tmp_path, "counter_to_50")
    task = ground(*load(d, p))
    model = prepare(task, GAConfig())
    enc = model.encoding
    inc = enc.n_agents + 1            # the one task gene
    row = np.array([[1, inc, inc, inc, 0, 0]], dtype=np.int32)
    fit = evaluate(model, row)
    assert not fit.feasible[0] and fit.fail[0, 0] < 0       # every step applies, goal unmet
    ach = achievers.build_achievers(model.compiled, model.task.goal)
    out = mutation.mut_repeat(row, rng=np.random.default_rng(0), enc=enc, rate=1.0,
                              found=achievers.Findings.of(fit), achievers=ach,
                              compiled=model.compiled)
    assert int((out[0] == inc).sum()) == 50
    assert evaluate(model, out).feasible[0]
    assert (row == [[1, inc, inc, inc, 0, 0]]).all()        # the input untouched


def test_repetition_leaves_a_row_short_of_nothing_unchanged(tmp_path):
    d, p = _example_files(tmp_path, "counter_to_50")
    task = ground(*load(d, p))
    model = prepare(task, GAConfig())
    inc = model.encoding.n_agents + 1
    row = np.zeros((1, 52), dtype=np.int32)
    row[0, 0], row[0, 1:51] = 1, inc
    fit = evaluate(model, row)
    assert fit.feasible[0]
    ach = achievers.build_achievers(model.compiled, model.task.goal)
    out = mutation.mut_repeat(row, rng=np.random.default_rng(0), enc=model.encoding, rate=1.0,
                              found=achievers.Findings.of(fit), achievers=ach,
                              compiled=model.compiled)
    assert np.array_equal(out, row)


@pytest.mark.parametrize("bad", [-0.1, 1.5])
def test_repeat_rate_is_a_rate(bad):
    with pytest.raises(ValueError, match="repeat_rate"):
        GAConfig(repeat_rate=bad)
    assert GAConfig().repeat_rate == repetition.REPEAT_RATE


REFUEL_DOMAIN = """(define (domain trip)
  (:requirements :strips :numeric-fluents)
  (:predicates (there))
  (:functions (fuel))
  (:action go :parameters ()
    :precondition (and (>= (fuel) 30))
    :effect (and (there) (decrease (fuel) 30)))
  (:action refuel :parameters ()
    :precondition (and (<= (fuel) 90))
    :effect (and (increase (fuel) 10))))
"""
REFUEL_PROBLEM = """(define (problem trip-1) (:domain trip)
  (:init (= (fuel) 5))
  (:goal (and (there))))
"""


def test_repetition_refuels_before_a_move_short_of_fuel(tmp_path):
    """A move that needs 30 of a fuel at 5 fails on its numeric condition:
    the repetition inserts, before it, the three refuels of 10 it is short
    of, and the row becomes valid."""
    d, p = tmp_path / "domain.pddl", tmp_path / "problem.pddl"
    d.write_text(REFUEL_DOMAIN)
    p.write_text(REFUEL_PROBLEM)
    task = ground(*load(d, p))
    model = prepare(task, GAConfig())
    enc = model.encoding
    labels = [t.strip("()").split()[0] for t in enc.task_labels]
    go, refuel = (enc.n_agents + 1 + labels.index(name) for name in ("go", "refuel"))
    row = np.array([[1, go, 0, 0, 0, 0]], dtype=np.int32)
    fit = evaluate(model, row)
    assert fit.fail[0, 0] == 1 and fit.fail[0, 1] == rules.F_NUMERIC
    ach = achievers.build_achievers(model.compiled, model.task.goal)
    out = mutation.mut_repeat(row, rng=np.random.default_rng(0), enc=enc, rate=1.0,
                              found=achievers.Findings.of(fit), achievers=ach,
                              compiled=model.compiled)
    assert out[0][out[0] > 0].tolist() == [1, refuel, refuel, refuel, go]
    assert evaluate(model, out).feasible[0]
