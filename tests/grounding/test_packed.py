"""Packed candidates (grounding/packed.py) give the same task as whole ones.

The store keeps most candidates as arrays of provisional fact numbers and
rebuilds their actions at numbering; a candidate kept whole goes through
``Numbering.action``.  Grounding with every candidate kept whole must give
the same task, array for array, on numeric durative schemas (the generated
mission) and on a domain with negative preconditions and deletes of facts
never reached.
"""

from __future__ import annotations

import hashlib
from pathlib import Path

import numpy as np
import pytest

from planner import api
from planner.generate import mission_pddl, random_mission
from planner.grounding import packed
from tests.grounding.test_generated_pin import _feed

ROOT = Path(__file__).resolve().parents[2]


def _digest(domain: Path, problem: Path) -> str:
    h = hashlib.sha256()
    _feed(api.load(domain, problem).task, h)
    return h.hexdigest()


# a numeric precondition keeps the schema out of the bulk form; (ghost ?x) is
# only ever deleted, so it is never reached: its negative precondition and its
# delete are left out of the actions
GHOST_DOMAIN = """(define (domain ghost)
  (:requirements :strips :negative-preconditions :numeric-fluents)
  (:predicates (at ?x) (ghost ?x) (done ?x))
  (:functions (fuel))
  (:action go :parameters (?x)
    :precondition (and (at ?x) (not (ghost ?x)) (>= (fuel) 1))
    :effect (and (done ?x) (not (ghost ?x)) (not (at ?x)) (decrease (fuel) 1))))"""
GHOST_PROBLEM = """(define (problem ghost-1) (:domain ghost)
  (:objects a b c)
  (:init (at a) (at b) (= (fuel) 5))
  (:goal (and (done a) (done b))))"""


def _cases(tmp_path: Path) -> list[tuple[Path, Path]]:
    mission = random_mission(6, 12, rng=np.random.default_rng(3), seed=3)
    generated = tmp_path / "m6.pddl"
    generated.write_text(mission_pddl(mission))
    underwater = ROOT / "domains" / "underwater.pddl"
    (tmp_path / "ghost-domain.pddl").write_text(GHOST_DOMAIN)
    (tmp_path / "ghost-problem.pddl").write_text(GHOST_PROBLEM)
    return [(underwater, generated),
            (underwater, ROOT / "problems" / "underwater" / "case-study.pddl"),
            (tmp_path / "ghost-domain.pddl", tmp_path / "ghost-problem.pddl")]


def test_facts_never_reached_are_left_out_of_packed_actions(tmp_path):
    d, p = _cases(tmp_path)[2]
    task = api.load(d, p).task
    assert [a.label for a in task.actions] == ["(go a)", "(go b)"]
    for a in task.actions:
        assert len(a.start.neg) == 0 and len(a.start_effect.delete) == 1
        assert len(a.start.numeric) == 1


def test_packed_candidates_build_the_same_task_as_whole_ones(tmp_path, monkeypatch):
    cases = _cases(tmp_path)
    packed_digests = [_digest(d, p) for d, p in cases]
    add = packed.CandStore.add
    counted = []

    def whole_add(self, c, whole=False):
        counted.append(c)
        return add(self, c, whole=True)
    monkeypatch.setattr(packed.CandStore, "add", whole_add)
    assert [_digest(d, p) for d, p in cases] == packed_digests
    assert counted      # the whole path did run


def test_the_store_packs_plain_candidates_and_keeps_conditional_ones_whole():
    from planner.grounding.effects import NO_EFFECT, Eff
    from planner.grounding.normalize import EMPTY, Conj
    from planner.grounding.schemas import Cand

    store = packed.CandStore()
    plain = Cand(0, "a", ("x",), Conj(frozenset({("p", ("x",))})), EMPTY, EMPTY,
                 Eff({("q", ("x",)): None}), NO_EFFECT, ())
    cond = Cand(0, "a", ("y",), EMPTY, EMPTY, EMPTY,
                Eff(conditional={(EMPTY,): Eff({("q", ("y",)): None})}), NO_EFFECT, ())
    assert store.add(plain) == 0 and store.add(cond) == 1
    assert store.whole(0) is None and store.whole(1) is cond
    assert list(store.fluents(0)) == []
    with pytest.raises(IndexError):
        store.whole(2)
