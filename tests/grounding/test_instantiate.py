"""Quantifiers decided by a static atom visit only the values that make it
true, and give exactly what the full expansion over the type gives."""

from __future__ import annotations

import os
from pathlib import Path

import pytest

from planner.grounding import ground
from planner.grounding.context import build_context
from planner.grounding.instantiate import instantiate
from planner.grounding.normalize import TRUE, AllOf, Lit, nnf
from planner.pddl import load
from planner.pddl.parser import parse_domain, parse_problem

ROOT = Path(__file__).resolve().parents[2]
IPC_EXTRA = Path(os.environ.get("PLANNER_IPC_EXTRA", ROOT.parent / "shared" / "ipc-extra"))
AIRPORT = IPC_EXTRA / "ipc-2004" / "airport-nontemporal-adl"

DOMAIN = """
(define (domain rooms) (:requirements :adl)
  (:types room)
  (:predicates (door ?a ?b - room) (open ?r - room) (lit ?r - room))
  (:action light
    :parameters (?r - room)
    :precondition (forall (?s - room) (imply (door ?r ?s) (open ?s)))
    :effect (forall (?s - room) (when (door ?r ?s) (lit ?s))))
  (:action shut :parameters (?r - room) :effect (not (open ?r))))
"""
PROBLEM = """
(define (problem p) (:domain rooms)
  (:objects r3 r1 r2 r0 - room)
  (:init (door r0 r2) (door r0 r1) (door r1 r3) (open r1) (open r2))
  (:goal (lit r3)))
"""


def test_a_forall_decided_by_a_static_atom_is_the_full_expansion():
    dom = parse_domain(DOMAIN)
    prob = parse_problem(PROBLEM, domain=dom)
    ctx = build_context(dom, prob)
    condition = nnf(dom.actions[0].precondition)
    # the doors of r0 lead to r2 and r1: the rooms in the order of :objects
    assert instantiate(condition, {"?r": "r0"}, ctx) == AllOf((
        Lit(("open", ("r1",)), True), Lit(("open", ("r2",)), True)))
    assert instantiate(condition, {"?r": "r2"}, ctx) is TRUE   # no door
    # the effect: one unconditional add per door, none for the other rooms
    task = ground(dom, prob)
    lit = {a.args[0]: sorted(task.fact_name(i) for i in a.start_effect.add)
           for a in task.actions if a.name == "light"}
    # (light r1) needs (open r3), which never holds: not an action
    assert lit == {"r0": ["(lit r1)", "(lit r2)"], "r2": [], "r3": []}


@pytest.mark.skipif(not AIRPORT.is_dir(), reason=f"{AIRPORT} not found")
def test_airport_moves_block_exactly_the_segments_the_problem_says():
    """IPC 2004 airport: ``move`` blocks ``?s2`` and, through a forall/when on
    the static ``is-blocked``, every segment that ``is-blocked`` lists."""
    dom, prob = load(AIRPORT / "domain.pddl", AIRPORT / "instances" / "instance-1.pddl")
    is_blocked = {tuple(t.name for t in a.args) for a in prob.init
                  if a.predicate == "is-blocked"}
    task = ground(dom, prob)
    moves = [a for a in task.actions if a.name == "move"]
    assert moves
    for a in moves:
        plane, kind, _, _, s2, d2 = a.args
        blocked = {task.facts[i][1] for i in a.start_effect.add
                   if task.facts[i][0] == "blocked"}
        expected = {(s2, plane)} | {(s, plane) for s, t, to, d in is_blocked
                                    if (t, to, d) == (kind, s2, d2)}
        assert blocked == expected, a.label
