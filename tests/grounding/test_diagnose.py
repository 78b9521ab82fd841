"""diagnose_instance: why a plan step is not an action of the task."""

from __future__ import annotations

from planner.grounding import diagnose_instance, ground
from planner.pddl import load
from tests.conftest import instance
from tests.grounding.grounding_builders import (AND, action, add, atom, blocks_domain,
                                                blocks_problem, domain, problem)


def blocks():
    d, p = blocks_domain(), blocks_problem()
    return d, p, ground(d, p)


def test_unknown_action_lists_the_known_ones():
    msg = diagnose_instance(*blocks(), "fly", ("a",))
    assert "unknown action 'fly'" in msg and "pick-up, put-down, stack, unstack" in msg


def test_wrong_number_of_arguments():
    msg = diagnose_instance(*blocks(), "STACK", ("a",))
    assert "takes 2 arguments (?x - block ?y - block), the step gives 1" in msg


def test_argument_not_an_object_or_of_the_wrong_type():
    d = domain("t", [action("drive", "?t - truck ?c - city", None, add("at", "?t", "?c"))],
               types=[("truck", "vehicle"), ("city", "place")])
    p = problem("p", "t1 - truck c1 - city", [], AND())
    task = ground(d, p)
    assert "argument 2, 'c9', is not an object" in diagnose_instance(d, p, task, "drive",
                                                                      ("t1", "c9"))
    msg = diagnose_instance(d, p, task, "drive", ("c1", "c1"))
    assert "argument 1, 'c1', is a city but ?t must be a truck" in msg


def test_false_static_precondition_is_named():
    d, p = load(*instance("satellite", 1))
    task = ground(d, p)
    msg = diagnose_instance(d, p, task, "switch_on", ("instrument0", "satellite9"))
    assert "not an object" in msg
    sat_msg = diagnose_instance(d, p, task, "turn_to", ("satellite0", "star0", "star0"))
    assert "the static precondition (not (= star0 star0)) is false" in sat_msg
    msg = diagnose_instance(d, p, task, "switch_on", ("instrument0", "satellite0"))
    assert "is an action of the task" in msg


def test_durative_condition_names_its_time():
    d, p = load(*instance("satellite-time", 1))
    task = ground(d, p)
    (inst,) = [o for o, types in task.objects if "instrument" in types]
    (sat,) = [o for o, types in task.objects if "satellite" in types]
    others = [o for o, types in task.objects if "direction" in types]
    bad = next(x for x in others
               if f"(calibration_target {inst} {x})" not in task.static_facts)
    msg = diagnose_instance(d, p, task, "calibrate", (sat, inst, bad))
    assert f"the static 'over all' condition (calibration_target {inst} {bad}) is false" in msg


def test_unreachable_precondition_fact_is_named():
    d = domain("r", [action("use", "?x", AND(atom("key", "?x"), atom("door", "?x")),
                            add("open", "?x")),
                     action("make", "?x", atom("forge", "?x"), add("key", "?x"))],
               predicates=("key", "door", "open", "forge"))
    p = problem("p", "a b", [atom("door", "a"), atom("door", "b"), atom("forge", "a")],
                atom("open", "b"))
    task = ground(d, p)
    assert [a.label for a in task.actions] == ["(make a)", "(use a)"]
    msg = diagnose_instance(d, p, task, "use", ("b",))
    assert "(key b) can never become true" in msg
    msg = diagnose_instance(d, p, task, "make", ("b",))
    assert "the static precondition (forge b) is false" in msg
