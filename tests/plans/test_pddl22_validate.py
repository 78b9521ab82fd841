"""The validator on constructed PDDL 2.2 cases, with VAL's verdicts.

tests/fixtures/pddl22/window-*: a fact (open) that a timed literal adds at
10 and deletes at 20, and actions that need it at start, over all or at
end, placed on and around the literals' times (within and beyond
tolerance/10 = 0.001); lights-*: derived predicates with stratified
negation (powered through links unless broken, dark = not powered).  The
expected verdicts are VAL's (``Validate``, default tolerance), and each is
checked against VAL again where it is installed.
"""

from __future__ import annotations

from functools import lru_cache
from pathlib import Path

import pytest

from planner.compare.val import find_val
from planner.grounding import ground
from planner.pddl import load
from planner.plans import FailureReason, explain, parse_plan, validate
from tests.conftest import run_val

FIX = Path(__file__).resolve().parent.parent / "fixtures" / "pddl22"

# (plan, VAL's verdict)
WINDOW = [
    ("10: (work-start) [2]", False),        # the literal at 10 is in the same happening
    ("10.0005: (work-start) [2]", False),
    ("10.001: (work-start) [2]", False),
    ("10.0011: (work-start) [2]", True),
    ("19.99: (work-start) [2]", True),
    ("19.9991: (work-start) [2]", False),   # mutex with the delete at 20
    ("20: (work-start) [2]", False),
    ("10: (work-all) [2]", True),
    ("18: (work-all) [2]", True),           # ends when the window closes
    ("18.001: (work-all) [2]", True),
    ("18.0011: (work-all) [2]", False),
    ("9.999: (work-all) [2]", True),        # starts with the literal that opens it
    ("9.9989: (work-all) [2]", False),
    ("17.99: (work-end) [2]", True),
    ("17.999: (work-end) [2]", False),      # its end tests (open) as the literal deletes it
    ("17.9989: (work-end) [2]", True),
    ("8.001: (work-end) [2]", False),
    ("8.0011: (work-end) [2]", True),
    ("14: (del-open) [1]\n16: (work-start) [2]", False),
    ("9: (set-flag) [1]\n11: (work-start) [2]", True),
    ("1: (set-flag) [1]", False),
]

LIGHTS = [
    ("(switch-off c)\n(repair b)\n(switch-on b)", False),       # c is powered again
    ("(repair b)\n(switch-on b)\n(switch-off c)", False),
    ("(switch-off c)\n(switch-on b)", False),
    ("(switch-off c)\n(repair b)\n(switch-on b)\n(break a)", True),
    ("(break a)\n(switch-off c)\n(repair b)\n(switch-on b)", False),
    ("(switch-off c)\n(break s)\n(repair b)\n(switch-on b)", False),
    ("(switch-off a)", False),
]


@lru_cache(maxsize=None)
def _task(name: str, problem: str):
    d, p = FIX / f"{name}-domain.pddl", FIX / f"{name}-{problem}.pddl"
    return d, p, ground(*load(d, p))


def _check(name: str, problem: str, text: str, expected: bool):
    d, p, task = _task(name, problem)
    ours = validate(task, parse_plan(text))
    assert ours.valid == expected, ours.message
    if find_val() is not None:
        assert run_val(d, p, text).valid == expected
    return ours


@pytest.mark.parametrize("text, expected", WINDOW, ids=[t.replace("\n", " | ") for t, _ in WINDOW])
def test_timed_literals_as_val_runs_them(text, expected):
    _check("window", "p01", text, expected)


@pytest.mark.parametrize("text, expected", LIGHTS, ids=[t.replace("\n", " | ") for t, _ in LIGHTS])
def test_derived_facts_recomputed_after_every_step(text, expected):
    _check("lights", "p01", text, expected)


def test_two_literals_that_contradict_are_a_mutex():
    ours = _check("window", "p02-contradiction", "10.5: (work-all) [2]", False)
    assert ours.reason is FailureReason.MUTEX and ours.step is None
    assert "(at 10 (open)) and the timed initial literal (at 10 (not (open)))" in ours.message


def test_the_goal_is_checked_after_the_last_literal():
    ours = _check("window", "p03-goal-after", "15: (work-start) [2]", False)
    assert ours.reason is FailureReason.GOAL and "(open) is false" in ours.message
    assert "after the plan and its last timed literal (time 20.000)" in ours.message
    ours = _check("window", "p01", "15: (work-start) [2]", True)
    assert ours.makespan == 17.0   # total-time ends with the plan, not the literal at 20


def test_messages_name_the_literal_and_hint():
    ours = _check("window", "p01", "10: (work-start) [2]", False)
    assert ours.reason is FailureReason.PRECONDITION and ours.step == 0
    assert "Hint: the timed initial literal (at 10 (open)) makes (open) true in the same " \
           "happening" in ours.message
    ours = _check("window", "p01", "17.999: (work-end) [2]", False)
    assert ours.reason is FailureReason.MUTEX and ours.step == 0
    assert "the timed initial literal (at 20 (not (open)))" in ours.message


@pytest.mark.parametrize("text, expected", [("(prep)\n(work)", True), ("(work)", False),
                                            ("0: (prep)\n1: (work)", True)])
def test_a_sequential_plan_runs_step_k_at_time_k_plus_1(text, expected):
    # (open) comes at 0.5: VAL runs (prep) at 1 and (work) at 2
    ours = _check("seq", "p01", text, expected)
    if not expected:
        assert "at time 1.000" in ours.message and "(ready) is false" in ours.message


def test_explain_shows_timed_happenings():
    _, _, task = _task("window", "p01")
    plan = parse_plan("15: (work-start) [2]")
    text = explain(task, plan)
    assert "happening 1 at time 10.000\nt=10.000 timed literal: (at 10 (open))\n" \
           "  adds     (open)" in text
    assert "t=20.000 timed literal: (at 20 (not (open)))\n  adds     -\n  deletes  (open)" in text
    assert text.index("time 15.000") < text.index("time 20.000")


def test_explain_says_why_a_derived_fact_is_false_or_true():
    _, _, task = _task("lights", "p01")
    text = explain(task, parse_plan("(switch-off c)\n(switch-on b)"))
    flat = " ".join(text.split())
    # the rule from a source (line 6) cannot hold for b; the one over links (line 7) misses
    assert "derived (powered b) is false: the rule for (powered b) at " in flat
    assert "lights-domain.pddl:7 misses (not (broken b))" in flat
    text = explain(task, parse_plan("(switch-off c)\n(repair b)\n(switch-on b)"))
    # the goal (dark c) fails: (powered c) holds through b again
    assert "goal     (dark c) MISSING, (on b) ok, (not (on c)) ok" in text
    flat = " ".join(text.split())
    assert "(dark c) is false: the rule for (dark c) at" in flat
    assert "lights-domain.pddl:8 misses (not (powered c))" in flat
