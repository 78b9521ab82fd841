"""The bulk form (bindings as arrays) grounds the same task as the templates
applied binding by binding: same actions in the same order, same fact
numbers, same arrays."""

from __future__ import annotations

from textwrap import dedent

import numpy as np
import pytest

from planner.errors import GroundingError
from planner.grounding import GroundingLimits, bulk, ground, grounder
from planner.pddl import load
from planner.pddl.parser import parse_domain, parse_problem
from tests.conftest import instance, ipc_extra


def assert_same(a, b, where: str = "task") -> None:
    """Every field of two tasks equal, arrays by dtype and content."""
    if isinstance(a, np.ndarray):
        assert isinstance(b, np.ndarray) and a.dtype == b.dtype, where
        assert np.array_equal(a, b), where
        assert len(a) == 0 or not a.flags.writeable, where
    elif isinstance(a, (tuple, list)):
        assert type(a) is type(b) and len(a) == len(b), where
        for i, (x, y) in enumerate(zip(a, b)):
            assert_same(x, y, f"{where}[{i}]")
    elif hasattr(a, "__dataclass_fields__"):
        assert type(a) is type(b), where
        for f in a.__dataclass_fields__:
            assert_same(getattr(a, f), getattr(b, f), f"{where}.{f}")
    elif isinstance(a, float) and a != a:
        assert isinstance(b, float) and b != b, where    # NaN: undefined
    else:
        assert a == b, f"{where}: {a!r} != {b!r}"


def one_by_one(monkeypatch, dom, prob):
    """The task grounded with the bulk form switched off."""
    with monkeypatch.context() as m:
        m.setattr(grounder, "bulk_form", lambda s, ranks: None)
        return ground(dom, prob)


def used_bulk(monkeypatch, dom, prob) -> set[str]:
    """The schemas grounded in bulk."""
    names: set[str] = set()
    real = bulk.Block.__init__

    def record(self, form, ranks):
        names.add(form.schema.name)
        real(self, form, ranks)
    with monkeypatch.context() as m:
        m.setattr(bulk.Block, "__init__", record)
        ground(dom, prob)
    return names


@pytest.mark.parametrize("files", [
    lambda: instance("blocks", 3),
    lambda: instance("satellite-numeric", 2),      # numeric effects per binding
    lambda: instance("satellite-time", 2),         # durative
    lambda: ipc_extra("ipc-2008/scanalyzer-3d-sequential-satisficing-strips", 1),
    lambda: ipc_extra("ipc-2006/storage-propositional", 3),
    lambda: ipc_extra("ipc-2004/airport-nontemporal-adl", 2),  # bulk and one by one mixed
], ids=["blocks", "satellite-numeric", "satellite-time", "scanalyzer", "storage", "airport"])
def test_real_files_ground_the_same_in_bulk(files, monkeypatch):
    dom, prob = load(*files())
    assert used_bulk(monkeypatch, dom, prob)
    assert_same(ground(dom, prob), one_by_one(monkeypatch, dom, prob))


EDGES = dedent("""\
    (define (domain edges)
      (:requirements :strips :typing :negative-preconditions :numeric-fluents)
      (:types thing)
      (:constants home - thing)
      (:predicates (at ?x ?y - thing) (free ?x - thing) (seen ?x - thing) (never ?x - thing)
                   (link ?x ?y - thing) (flag))
      (:functions (cost) (weight ?x - thing) (load ?x - thing))
      (:action go :parameters (?x ?y - thing)
        :precondition (and (at ?x ?y) (free ?y) (not (at ?y ?x)) (link ?x ?y))
        :effect (and (not (at ?x ?y)) (at ?y ?x) (not (never ?x)) (seen home)
                     (increase (cost) (weight ?y)) (increase (load ?x) 1)))
      (:action same :parameters (?x ?y - thing)
        :precondition (and (free ?x) (free ?y) (not (seen ?y)))
        :effect (and (seen ?x) (seen ?x) (not (free ?x))))
      (:action twice :parameters (?x - thing)
        :precondition (and (at ?x ?x) (at ?x ?x))
        :effect (and (free ?x) (not (free ?x))))
      (:action blocked :parameters (?x - thing)
        :precondition (and (free ?x) (not (free ?x)))
        :effect (flag))
      (:action start :parameters ()
        :precondition (and)
        :effect (and (free home) (not (flag)))))
    """)

EDGES_PROBLEM = dedent("""\
    (define (problem p) (:domain edges)
      (:objects a b c - thing)
      (:init (at a b) (at b a) (at c c) (free b) (link a b) (link b a) (link c a)
             (= (cost) 0) (= (weight a) 2) (= (weight b) 3) (= (weight c) 5)
             (= (load a) 0) (= (load b) 0) (= (load c) 0))
      (:goal (and (seen a) (at b c))))
    """)


def test_edge_cases_ground_the_same_in_bulk(monkeypatch):
    """Constants, a negative literal equal to a positive one (no action), a
    literal written twice, deletes of facts never reached, a schema without
    parameters, numeric effects that depend on a parameter."""
    dom = parse_domain(EDGES)
    prob = parse_problem(EDGES_PROBLEM, domain=dom)
    assert used_bulk(monkeypatch, dom, prob) == {"go", "same", "twice", "blocked", "start"}
    task = ground(dom, prob)
    assert_same(task, one_by_one(monkeypatch, dom, prob))
    names = [a.label for a in task.actions]
    assert "(blocked b)" not in names and "(start)" in names
    go = task.actions[names.index("(go a b)")]
    assert [task.fact_name(int(i)) for i in go.start_effect.delete] == ["(at a b)"]
    assert [e.text for e in go.start_effect.numeric] == ["(increase (cost) 3)",
                                                         "(increase (load a) 1)"]


def test_the_action_limit_counts_bulk_candidates_one_by_one(monkeypatch):
    dom, prob = load(*ipc_extra("ipc-2008/scanalyzer-3d-sequential-satisficing-strips", 1))
    messages = []
    for off in (False, True):
        with monkeypatch.context() as m:
            if off:
                m.setattr(grounder, "bulk_form", lambda s, ranks: None)
            with pytest.raises(GroundingError) as err:
                ground(dom, prob, GroundingLimits(max_actions=50))
            messages.append(str(err.value))
    assert messages[0] == messages[1]
    assert "more than 50 actions" in messages[0]


def test_the_bulk_constructors_fill_every_field_of_their_classes():
    import dataclasses
    import inspect

    from planner.grounding import task as T

    for make, cls in ((T.bulk_condition, T.Condition), (T.bulk_effect, T.Effect),
                      (T.bulk_action, T.GroundAction)):
        names = [f.name for f in dataclasses.fields(cls)]
        assert list(inspect.signature(make).parameters) == names
        assert not hasattr(cls, "__post_init__")
        values = [object() for _ in names]
        built, real = make(*values), cls(*values)
        assert type(built) is cls
        assert [getattr(built, n) for n in names] == [getattr(real, n) for n in names]
        with pytest.raises(dataclasses.FrozenInstanceError):
            setattr(built, names[0], None)
