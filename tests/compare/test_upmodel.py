"""Every file the project reads reaches the UP engines: the UP problem built
from the project's parsed model when unified-planning's reader refuses them."""

from __future__ import annotations

import warnings
from textwrap import dedent

import pytest

pytest.importorskip("unified_planning")

from unified_planning.io import PDDLReader  # noqa: E402

from planner.compare.rows import Judge  # noqa: E402
from planner.compare.runners import _run_engine, missing_requirement, run_planner  # noqa: E402
from planner.compare.upmodel import problem_from_files  # noqa: E402
from planner.plans.plan import Plan, PlanStep  # noqa: E402
from tests.conftest import ROOT, instance, ipc_extra  # noqa: E402


def _engine(*names: str) -> str:
    for n in names:
        if missing_requirement(n) is None:
            return n
    pytest.skip(f"none of {', '.join(names)} is installed")


def _up_reads(d, p) -> bool:
    with warnings.catch_warnings():
        warnings.simplefilter("ignore")
        try:
            PDDLReader().parse_problem(str(d), str(p))
        except Exception:  # noqa: BLE001 - UP's reader raises builtin errors
            return False
    return True


# the files of issue 25 (a predicate named twice ?obj; an either type) and a
# type and a function of one name; schedule needs conditional effects
@pytest.mark.parametrize("variant, n, engines", [
    ("ipc-2000/logistics-strips-untyped", 2, ("pyperplan", "fast-downward")),
    ("ipc-2006/storage-propositional", 3, ("pyperplan", "fast-downward")),
    ("ipc-2000/schedule-adl-typed", 1, ("fast-downward",)),
])
def test_files_ups_reader_refuses_are_solved_on_the_projects_reading(variant, n, engines, val):
    engine = _engine(*engines)
    d, p = ipc_extra(variant, n)
    assert not _up_reads(d, p)
    row = Judge(d, p).row(run_planner(engine, d, p, time_limit=60))
    # the plan, mapped back to the files' names, passes both validators on the ORIGINAL files
    assert (row.status, row.reader, row.valid, row.val_valid) == ("solved", "planner", True, True), row


@pytest.mark.parametrize("folder, n", [
    ("benchmarks/gripper", 1), ("benchmarks/satellite-numeric", 1),
    ("benchmarks/satellite-time-simple", 1),
    ("ipc-extra/ipc-2006/trucks-time-constraints-timed-initial-literals", 1),
    ("ipc-extra/ipc-2004/airport-nontemporal-adl", 1),
])
def test_the_built_problem_is_the_one_ups_reader_reads(folder, n):
    kind, _, rest = folder.partition("/")
    d, p = instance(rest, n) if kind == "benchmarks" else ipc_extra(rest, n)
    theirs = PDDLReader().parse_problem(str(d), str(p))
    ours = problem_from_files(d, p).problem
    assert set(ours.kind.features) == set(theirs.kind.features)
    names = lambda items: sorted(x.name.lower() for x in items)  # noqa: E731
    for what in ("actions", "all_objects", "fluents", "user_types"):
        assert names(getattr(ours, what)) == names(getattr(theirs, what)), what
    assert len(ours.goals) == len(theirs.goals) or ours.goals[0].is_and()
    assert len(ours.timed_effects) == len(theirs.timed_effects)


_CLASH_DOMAIN = dedent("""\
    (define (domain clash)
      (:requirements :strips :typing)
      (:types block)
      (:predicates (on ?b - block) (clear ?b - block))
      (:action on :parameters (?b - block)
        :precondition (clear ?b) :effect (on ?b)))
    """)
_CLASH_PROBLEM = dedent("""\
    (define (problem p) (:domain clash)
      (:objects block other - block)
      (:init (clear block))
      (:goal (on block)))
    """)


def test_names_that_clash_in_up_are_renamed_and_plans_come_back_in_ours(tmp_path, val):
    # PDDL lets an object share a type's name and an action a predicate's; UP does not
    d, p = tmp_path / "domain.pddl", tmp_path / "p.pddl"
    d.write_text(_CLASH_DOMAIN)
    p.write_text(_CLASH_PROBLEM)
    built = problem_from_files(d, p)
    assert {a.name for a in built.problem.actions} == {"on_1"}
    assert built.names == {"on_1": "on", "block_1": "block", "other": "other"}
    back = built.plan_names(Plan((PlanStep("on_1", ("block_1",)),), temporal=False))
    assert back.steps == (PlanStep("on", ("block",)),)
    engine = _engine("pyperplan", "fast-downward")
    assert not _up_reads(d, p)
    row = Judge(d, p).row(run_planner(engine, d, p, time_limit=30))
    assert (row.status, row.reader, row.valid, row.val_valid) == ("solved", "planner", True, True)


def test_what_up_has_no_form_for_is_refused_with_both_readers_reasons(tmp_path):
    _engine("pyperplan")
    d, p = tmp_path / "domain.pddl", tmp_path / "p.pddl"
    d.write_text(_CLASH_DOMAIN.replace("(:types block)", "(:types block cube)")
                 .replace("(?b - block)\n", "(?b - (either block cube))\n"))
    p.write_text(_CLASH_PROBLEM)
    report = _run_engine("pyperplan", str(d), str(p), 10.0)
    assert report["status"] == "unsupported"
    assert report["reason"].startswith("unified-planning cannot read the files (")
    assert "'?b' has an (either ...) type" in report["reason"]


def test_a_metric_with_total_time_and_fluents_is_left_out_with_a_remark():
    d, p = ipc_extra("ipc-2004/satellite-complex-time-windows-compiled-strips")
    built = problem_from_files(d, p)
    assert not built.problem.quality_metrics
    assert any("(total-time)" in r for r in built.remarks)


def test_the_plain_table_is_followed_by_every_note_in_full(monkeypatch, capsys):
    from planner.cli import main

    monkeypatch.chdir(ROOT)
    d, p = ipc_extra("ipc-2006/storage-propositional", 3)
    code = main(["compare", str(d), str(p), "--planners", "tests.compare.fakes:rambler",
                 "--time-limit", "5"])
    assert code == 0
    out = capsys.readouterr().out
    table, _, notes = out.partition("\nnotes in full:\n")
    assert "..." in table and notes == "tests.compare.fakes:rambler: " + "why " * 39 + "why\n"
