"""Incremental grounding (planner/grounding/extend.py): the old task extended
by an event's new objects is the task grounding the new problem gives, field
by field; where that is not sound it answers None."""

from __future__ import annotations

import dataclasses
from textwrap import dedent

import numpy as np
import pytest

from planner import api
from planner.generate import mission_pddl, random_mission, witness_plan
from planner.grounding import ground
from planner.grounding.extend import extend
from planner.pddl.event import apply_event, parse_event, read_event
from planner.pddl.parser import parse_domain, parse_problem
from planner.plans.execute import execute, state_problem
from planner.plans.planfile import parse_plan, read_plan
from tests.conftest import ROOT
from tests.grounding.test_bulk import assert_same as _assert_same

DOMAIN = ROOT / "domains" / "underwater.pddl"
EVENTS = ROOT / "problems" / "underwater" / "events"
NEW_AUV = ("(:event (:objects auv9 - auv) (at auv9 base) (submerged auv9) (motion-free auv9)"
           " (acoustic-free auv9) (payload-free auv9) (= (velocity auv9) 1.5) (= (swath auv9) 60)"
           " (= (energy-rate auv9) 0.1) (= (battery auv9) 2000) (= (modem-rate auv9) 1.0)"
           " (= (monitor-time auv9) 60) (:add-goal (at auv9 base)))")


def assert_same(a, b) -> None:
    """test_bulk's field by field comparison, undefined (NaN) values equal."""
    assert np.array_equal(a.init_values, b.init_values, equal_nan=True)
    zero = np.zeros(0)
    _assert_same(dataclasses.replace(a, init_values=zero),
                 dataclasses.replace(b, init_values=zero))


@pytest.fixture(scope="module")
def case_study():
    return (api.load(DOMAIN, ROOT / "problems" / "underwater" / "case-study.pddl"),
            read_plan(ROOT / "problems" / "underwater" / "case-study.plan"))


@pytest.fixture(scope="module")
def generated(tmp_path_factory):
    mission = random_mission(6, 14, rng=np.random.default_rng(3))
    prob = tmp_path_factory.mktemp("gen") / "gen.pddl"
    prob.write_text(mission_pddl(mission))
    return api.load(DOMAIN, prob), parse_plan(witness_plan(mission), "witness")


def _state(loaded, plan, at, event):
    ex = execute(loaded.task, plan, at)
    return apply_event(loaded.domain, state_problem(loaded.problem, loaded.task, ex.state, at=at),
                       event)


def _check(loaded, problem):
    got = extend(loaded.task, loaded.domain, loaded.problem, problem)
    assert got is not None
    assert_same(got, ground(loaded.domain, problem))
    return got


@pytest.mark.parametrize("at", [0.0, 1000.0, 1419.24, 2000.0])
@pytest.mark.parametrize("event", ["new-target", "new-auv", "two-targets"])
def test_case_study_extension_is_the_grounded_state(case_study, at, event):
    """New image targets (static facts and values of a new object) and a
    new vehicle (new dynamic facts and fluents: the fluents renumbered)."""
    loaded, plan = case_study
    ev = {"new-target": lambda: read_event(EVENTS / "new-target.pddl"),
          "new-auv": lambda: parse_event(NEW_AUV, "auv"),
          "two-targets": lambda: parse_event(
              "(:event (:objects pipe-b pipe-c - poi) (poi-at pipe-b site-b) (poi-at pipe-c site-e)"
              " (= (image-time pipe-b) 100) (= (image-time pipe-c) 50) (= (data-size pipe-b) 160)"
              " (= (data-size pipe-c) 10) (:add-goal (imaged pipe-c) (data-sent pipe-b)))",
              "two")}[event]()
    got = _check(loaded, _state(loaded, plan, at, ev))
    assert any("auv9" in a.args or "pipe-b" in a.args for a in got.actions)


def test_generated_mission_extension_and_its_memo(generated):
    """On a generated mission; a second extension deciding the same actions
    (another time, the same reached facts) shares the first one's actions
    tuple and is still the grounded state."""
    loaded, plan = generated
    ev = parse_event("(:event (:objects poi-new - poi) (poi-at poi-new site2)"
                     " (= (image-time poi-new) 100) (= (data-size poi-new) 160)"
                     " (:add-goal (imaged poi-new) (data-sent poi-new)))", "new")
    makespan = max(s.start + s.duration for s in plan.steps)
    first = _check(loaded, _state(loaded, plan, makespan / 2, ev))
    again = _check(loaded, _state(loaded, plan, makespan / 3, ev))
    assert again.actions is first.actions
    other = _check(loaded, _state(loaded, plan, makespan / 2, parse_event(NEW_AUV, "auv")))
    assert other.actions is not first.actions


@pytest.mark.parametrize("text", [
    "(:event (:objects pipe-b - poi) (poi-at pipe-b site-b) (= (image-time wreck-a) 1))",
    "(:event (:objects pipe-b - poi) (poi-at pipe-b site-b) (not (poi-at rock-d site-d)))",
    "(:event (not (motion-free auv2)))",                 # no new object: restate's case
])
def test_a_changed_old_static_or_no_new_object_is_not_extended(case_study, text):
    loaded, plan = case_study
    assert extend(loaded.task, loaded.domain, loaded.problem,
                  _state(loaded, plan, 1000.0, parse_event(text, "ev"))) is None


ROADS = dedent("""\
    (define (domain roads)
      (:requirements :strips)
      (:predicates (at ?x) (link ?x ?y) (seen ?x) (broken ?x) (hammer))
      (:action move :parameters (?from ?to)
        :precondition (and (at ?from) (link ?from ?to) (not (seen ?to)) (not (broken ?to)))
        :effect (and (at ?to) (not (at ?from))))
      (:action look :parameters (?x) :precondition (at ?x)
        :effect (and (seen ?x) (not (hammer))))
      (:action break :parameters (?x) :precondition (and (at ?x) (hammer))
        :effect (and (broken ?x) (not (hammer)))))""")


def _roads(objects: str, init: str):
    d = parse_domain(ROADS, "roads.pddl")
    p = parse_problem(f"(define (problem r) (:domain roads) (:objects {objects}) "
                      f"(:init {init}) (:goal (at c)))", "r.pddl", domain=d)
    return d, p


def test_new_objects_that_reach_old_facts():
    """A new place linking old ones: its moves reach old facts that the
    old actions reach no more from the new state (the fixpoint goes round
    again); one that reaches an old fact the old grounding never reached
    is left to the grounder."""
    d, old = _roads("a b c", "(at a) (link a b) (link b c)")
    loaded = api.load_models(d, old)
    _, new = _roads("a b c d", "(at c) (link a b) (link b c) (link c d) (link d a)")
    got = extend(loaded.task, d, old, new)
    assert got is not None and ("move", ("d", "a")) in {(a.name, a.args) for a in got.actions}
    assert ("move", ("a", "b")) in {(a.name, a.args) for a in got.actions}
    assert_same(got, ground(d, new))
    d, old = _roads("a b c", "(at a) (link a b) (link c b)")
    loaded = api.load_models(d, old)
    _, new = _roads("a b c d", "(at a) (link a b) (link c b) (link a d) (link d c)")
    assert extend(loaded.task, d, old, new) is None           # (at c): never reached before
    assert ground(d, new).facts != loaded.task.facts


def test_facts_no_longer_reached_are_folded():
    """The hammer is gone in the new state: nothing can be broken any more,
    and the old moves' conditions (not (broken ?to)) are folded away, as
    grounding the new problem folds them."""
    d, old = _roads("a b c", "(at a) (hammer) (link a b) (link b c)")
    loaded = api.load_models(d, old)
    assert ("broken", ("b",)) in loaded.task.facts
    _, new = _roads("a b c d", "(at a) (link a b) (link b c) (link a d)")
    got = extend(loaded.task, d, old, new)
    assert got is not None and ("broken", ("b",)) not in got.facts
    assert_same(got, ground(d, new))


def test_conditional_effects_are_not_extended():
    """The grounder reaches a dropped conditional effect's adds: left to it."""
    loaded = api.load(ROOT / "domains" / "briefcase.pddl",
                      ROOT / "problems" / "briefcase" / "p01.pddl")
    p = loaded.problem
    kind = p.objects[-1]
    new = dataclasses.replace(p, objects=p.objects + (dataclasses.replace(kind, name="extra-x"),))
    assert extend(loaded.task, loaded.domain, p, new) is None


FUEL = dedent("""\
    (define (domain fuel)
      (:requirements :strips :numeric-fluents)
      (:predicates (at ?x) (link ?x ?y))
      (:functions (fuel ?x))
      (:action move :parameters (?from ?to)
        :precondition (and (at ?from) (link ?from ?to) (>= (fuel ?from) 1))
        :effect (and (at ?to) (not (at ?from)) (decrease (fuel ?from) 1))))""")


def test_fluents_without_a_value_are_the_kept_actions():
    """A fluent with no initial value is in the task when a kept action
    reads it (the old actions' fluents collected, the fluents renumbered)."""
    d = parse_domain(FUEL, "fuel.pddl")

    def problem(objects: str, init: str):
        return parse_problem(f"(define (problem f) (:domain fuel) (:objects {objects}) "
                             f"(:init {init}) (:goal (at c)))", "f.pddl", domain=d)

    old = problem("a b c", "(at a) (link a b) (link b c) (= (fuel a) 5)")
    loaded = api.load_models(d, old)
    assert ("fuel", ("b",)) in loaded.task.fluents
    new = problem("a b c d", "(at a) (link a b) (link b c) (link a d) (= (fuel a) 5) "
                             "(= (fuel d) 2)")
    got = extend(loaded.task, d, old, new)
    assert got is not None and got.fluents == (("fuel", ("a",)), ("fuel", ("b",)),
                                               ("fuel", ("d",)))
    assert_same(got, ground(d, new))
