"""What grounding shows about a model: dead schemas, goals no action reaches.

``ground`` warns with positions; ``solve`` says "unsolvable: ..." and exits 1
without searching when a goal atom is unreachable even ignoring deletes.
"""

from __future__ import annotations

from pathlib import Path
from textwrap import dedent

import pytest

from planner import api
from planner.cli import main
from tests.conftest import ipc_extra

DOMAIN = dedent("""\
    (define (domain doors)
      (:requirements :strips :typing :negative-preconditions)
      (:types robot room)
      (:predicates (in ?r - robot ?x - room) (done ?r - robot) (key ?x - room)
                   (open ?x - room))
      (:action finish :parameters (?r - robot ?x - room)
        :precondition (and (in ?r ?x) (key ?x))
        :effect (done ?r))
      (:action unlock :parameters (?x - room)
        :precondition (not (open ?x)) :effect (open ?x)))
    """)

PROBLEM = dedent("""\
    (define (problem p) (:domain doors)
      (:objects r - robot hall - room)
      (:init (in r hall))
      (:goal (and (open hall) (done r))))
    """)


@pytest.fixture
def files(tmp_path: Path) -> tuple[str, str]:
    d, p = tmp_path / "domain.pddl", tmp_path / "problem.pddl"
    d.write_text(DOMAIN)
    p.write_text(PROBLEM)
    return str(d), str(p)


def test_dead_schema_and_unreachable_goal_are_warned_with_positions(files):
    loaded = api.load(*files)
    texts = [str(w) for w in loaded.warnings]
    assert any(t.startswith(f"{files[0]}:7:35: warning: action 'finish' grounds to no action: "
                            "its precondition (key ?x) matches no fact") for t in texts), texts
    assert any(t.startswith(f"{files[1]}:4:27: warning: the goal atom (done r) is unreachable "
                            "even ignoring deletes") for t in texts), texts
    assert loaded.unsolvable == ("unsolvable: the goal atom (done r) is unreachable even "
                                 "ignoring deletes")


def test_ground_warns_and_solve_stops_at_once(files, capsys):
    assert main(["ground", *files]) == 0
    captured = capsys.readouterr()
    assert "finish: 0" in captured.out
    assert "warning: the goal atom (done r) is unreachable" in captured.err
    assert main(["solve", *files, "--quiet"]) == 1
    captured = capsys.readouterr()
    assert captured.out == ("unsolvable: the goal atom (done r) is unreachable even ignoring "
                            "deletes\n")
    assert "generations" not in captured.out + captured.err


def test_a_reachable_goal_is_not_called_unsolvable(files, tmp_path):
    p = tmp_path / "easy.pddl"
    p.write_text(PROBLEM.replace("(done r)", "(in r hall)"))
    loaded = api.load(files[0], p)
    assert loaded.unsolvable is None
    assert not any("goal" in w.message for w in loaded.warnings)


def test_a_negative_goal_that_nothing_deletes(files, tmp_path):
    p = tmp_path / "neg.pddl"
    p.write_text(PROBLEM.replace("(in r hall))", "(in r hall) (open hall))")
                 .replace("(and (open hall) (done r))", "(not (open hall))"))
    assert api.load(files[0], p).unsolvable == (
        "unsolvable: the goal (not (open hall)) cannot hold: (open hall) is true initially "
        "and no action deletes it")
    p.write_text(PROBLEM.replace("(and (open hall) (done r))", "(not (in r hall))"))
    assert api.load(files[0], p).unsolvable == (  # (in ...) is static
        "unsolvable: the static goal (not (in r hall)) is false (static facts are fixed "
        "by :init and no action changes them)")


def test_a_false_static_goal_atom_is_named(files, tmp_path, capsys):
    p = tmp_path / "static.pddl"
    p.write_text(PROBLEM.replace("(and (open hall) (done r))", "(and (open hall) (key hall))"))
    assert main(["solve", files[0], str(p), "--quiet"]) == 1
    assert capsys.readouterr().out == (
        "unsolvable: the static goal (key hall) is false (static facts are fixed by :init "
        "and no action changes them)\n")
    # an alternative without a false static atom: not called unsolvable for that
    p.write_text(PROBLEM.replace("(and (open hall) (done r))", "(or (open hall) (key hall))"))
    assert api.load(files[0], p).unsolvable is None


def test_swapped_arguments_are_refused_where_they_are(files, tmp_path, capsys):
    d = tmp_path / "swapped.pddl"
    d.write_text(DOMAIN.replace("(and (in ?r ?x) (key ?x))", "(and (in ?x ?r) (key ?x))"))
    assert main(["ground", str(d), files[1]]) == 2
    err = capsys.readouterr().err
    assert err.startswith(f"{d}:7:28: '?x' of type 'room' cannot be argument 1 of 'in', "
                          "which takes 'robot'")
    assert "are the arguments in the right order?" in err


def test_real_dead_schemas_are_named():
    d, p = ipc_extra("ipc-2008/crew-planning-temporal-satisficing-strips")
    texts = [w.message for w in api.load(d, p).warnings]
    assert ("durative action 'conduct_payload_activity' grounds to no action: no object of "
            "the problem is of type 'payloadact' (parameter ?pa)") in texts
    d, p = ipc_extra("ipc-2004/airport-nontemporal-adl")
    pushback = [w for w in api.load(d, p).warnings if "'pushback'" in w.message]
    assert len(pushback) == 1 and "(is-pushing ?a)" in pushback[0].message
    assert pushback[0].span.line == 83
