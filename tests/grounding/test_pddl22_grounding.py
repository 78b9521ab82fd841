"""Grounding PDDL 2.2: timed literals as timed facts, derived rules as arrays."""

from __future__ import annotations

import numpy as np
import pytest

from planner.grounding import ground
from planner.grounding.derived import close
from planner.grounding.diagnose import unsolvable_reason
from planner.grounding.semantics import State
from planner.pddl import parse_domain, parse_problem
from tests.conftest import ipc_extra
from tests.pddl.test_pddl22 import DOMAIN, PROBLEM
from planner.pddl import load

TIMED_DOMAIN = """
(define (domain w) (:requirements :strips :timed-initial-literals)
  (:predicates (open) (done) (ready) (late))
  (:action work :parameters () :precondition (and (open) (ready)) :effect (done))
  (:action never :parameters () :precondition (late) :effect (done)))
"""
TIMED_PROBLEM = """
(define (problem p) (:domain w)
  (:init (ready) (at 10 (open)) (at 5 (not (ready))) (at 20 (not (open))) (at 3 (not (late))))
  (:goal (done)))
"""


def _task(dom: str, prob: str):
    d = parse_domain(dom)
    return ground(d, parse_problem(prob, domain=d))


def test_timed_literals_are_sorted_events_and_their_adds_reachable():
    task = _task(TIMED_DOMAIN, TIMED_PROBLEM)
    tl = task.timed
    assert tl.time.tolist() == [5.0, 10.0, 20.0]   # (late) never holds: its delete is dropped
    assert [task.fact_name(f) for f in tl.fact] == ["(ready)", "(open)", "(open)"]
    assert tl.add.tolist() == [False, True, False]
    assert tl.text == ("(at 5 (not (ready)))", "(at 10 (open))", "(at 20 (not (open)))")
    # (open) only ever comes from a timed literal: 'work' is still grounded
    assert [a.name for a in task.actions] == ["work"]
    assert not task.init[task.facts.index(("open", ()))]
    assert unsolvable_reason(task) is None
    assert not tl.time.flags.writeable


def test_a_timed_predicate_no_action_changes_is_not_folded_as_static():
    task = _task(TIMED_DOMAIN, TIMED_PROBLEM)
    work = task.actions[0]
    assert sorted(task.fact_name(i) for i in work.start.pos) == ["(open)", "(ready)"]


def test_derived_rules_ground_stratified_into_csr_arrays():
    task = _task(DOMAIN, PROBLEM)
    dr = task.derived
    names = [task.fact_name(r.head) for r in dr.rules]
    # stratum 0: reach (direct links, then transitive); stratum 1: cut
    assert dr.strata.tolist()[0] == 0 and dr.strata[-1] == len(dr.rules)
    assert len(dr.strata) == 3
    strata = [r.stratum for r in dr.rules]
    assert strata == sorted(strata)
    assert {n for n, s in zip(names, strata) if s == 1} == {
        f"(cut {a} {b})" for a in "abc" for b in "abc"}
    for k, r in enumerate(dr.rules):
        assert dr.head[k] == r.head
        assert dr.pos[dr.pos_start[k]:dr.pos_start[k + 1]].tolist() == r.body.pos.tolist()
        assert dr.neg[dr.neg_start[k]:dr.neg_start[k + 1]].tolist() == r.body.neg.tolist()
    assert dr.sources[dr.rules[0].source].startswith("<domain>:")
    assert dr.derived.sum() == len({r.head for r in dr.rules})


def test_the_initial_state_holds_the_derived_fixpoint():
    task = _task(DOMAIN, PROBLEM)
    true = {task.fact_name(i) for i in np.flatnonzero(task.init)}
    assert {"(reach a b)", "(reach b c)", "(reach a c)"} <= true   # transitive, stratum 0
    assert "(reach c a)" not in true
    assert "(cut c a)" in true and "(cut a c)" not in true         # negation, stratum 1


def test_close_recomputes_derived_facts_after_a_change():
    task = _task(DOMAIN, PROBLEM)
    facts = task.init.copy()
    facts[task.facts.index(("up", ("b",)))] = False   # node b fails
    after = close(task.derived, State(facts, task.init_values)).facts
    true = {task.fact_name(i) for i in np.flatnonzero(after)}
    assert "(reach a c)" not in true and "(cut a c)" in true
    assert close(task.derived, State(after, task.init_values)).facts.tolist() == after.tolist()


def test_no_action_changes_a_derived_fact():
    task = _task(DOMAIN, PROBLEM)
    for a in task.actions:
        for eff in (a.start_effect, a.end_effect):
            assert not task.derived.derived[eff.add].any()
            assert not task.derived.derived[eff.delete].any()


@pytest.mark.parametrize("variant, rules, derived_true", [
    ("ipc-2004/psr-middle-derived-predicates-strips", 503, 153),
    ("ipc-2004/promela-optical-telegraph-derived-predicates-strips", 160, 0),
])
def test_ipc_derived_files_ground(variant, rules, derived_true):
    task = ground(*load(*ipc_extra(variant)))
    assert len(task.derived) == rules
    assert int(task.init[task.derived.derived].sum()) == derived_true
    assert unsolvable_reason(task) is None   # the goal's derived facts are reachable


@pytest.mark.parametrize("variant, literals", [
    ("ipc-2004/airport-temporal-time-windows-strips", 28),
    ("ipc-2004/satellite-complex-time-windows-strips", 2),
    ("ipc-2004/umts-temporal-time-windows-strips", 4),
    ("ipc-2004/pipesworld-no-tankage-temporal-deadlines-strips", 2),
])
def test_ipc_timed_files_ground(variant, literals):
    task = ground(*load(*ipc_extra(variant)))
    assert len(task.timed) == literals
    assert np.all(np.diff(task.timed.time) >= 0)
    assert task.derived is None


def test_files_without_pddl22_features_have_neither():
    task = ground(*load(*ipc_extra("ipc-2004/satellite-complex-time-windows-compiled-strips")))
    assert task.timed is None and task.derived is None
