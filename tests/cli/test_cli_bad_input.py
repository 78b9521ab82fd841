"""Mistyped options and unusable files on the real command line: exit 2, a
message that names the allowed range or the file, never a traceback."""

from __future__ import annotations

import shutil
from pathlib import Path

import pytest

from planner import __version__
from tests.cli.shell import assert_bad_input, planner
from tests.conftest import ROOT

BW = str(ROOT / "domains" / "blocksworld.pddl")
BW_P01 = str(ROOT / "problems" / "blocksworld" / "p01.pddl")
BW_PLAN = str(ROOT / "problems" / "blocksworld" / "p01.plan")

ZERO_DOMAIN = """(define (domain zero)
  (:requirements :strips)
  (:predicates (p) (q) (r))
  (:action a :parameters () :precondition (p) :effect (q)))
"""


@pytest.mark.parametrize("argv, message", [
    (("solve", BW, BW_P01, "--seed", "-1"),
     "argument --seed: -1 is out of range: expected a whole number >= 0"),
    (("solve", BW, BW_P01, "--time-limit", "-1"),
     "argument --time-limit: -1 is out of range: expected a number > 0"),
    (("solve", BW, BW_P01, "--time-limit", "0"),
     "argument --time-limit: 0 is out of range: expected a number > 0"),
    (("solve", BW, BW_P01, "--w-time", "nan"),
     "argument --w-time: nan is out of range: expected a number >= 0"),
    (("solve", BW, BW_P01, "--population", "1"),
     "argument --population: 1 is out of range: expected a whole number >= 2"),
    (("solve", BW, BW_P01, "--generations", "ten"),
     "argument --generations: 'ten' is not a whole number >= 0"),
    (("generate", "underwater", "--agents", "100000", "--tasks", "5"),
     "argument --agents: 100000 is out of range: expected a whole number from 1 to 100"),
    (("experiment", "population", "--runs", "0"),
     "argument --runs: 0 is out of range: expected a whole number >= 1"),
    (("experiment", "population", "--values", "0,10"),
     "argument --values: 0 is out of range: expected whole numbers >= 1"),
    (("compare", BW, BW_P01, "--time-limit", "inf"),
     "argument --time-limit: inf is out of range: expected a number > 0"),
])
def test_out_of_range_options_are_refused_with_the_range(argv, message):
    assert_bad_input(planner(*argv), message)


def test_a_population_too_large_for_memory_is_refused_with_the_figure():
    proc = planner("solve", BW, BW_P01, "--population", "1000000000")
    assert_bad_input(proc, "population 1000000000 needs at least", "B of memory",
                     "is available", "hint: use --population")
    assert proc.stdout == ""


def test_unknown_planner_is_refused_before_any_run(tmp_path: Path):
    proc = planner("compare", BW, BW_P01, "--planners", "genetic,foo")
    assert_bad_input(proc, "--planners: unknown planner 'foo'", "known planners: genetic")
    assert proc.stdout == ""          # no table: the genetic planner did not run


def test_benchmark_selecting_no_instance_and_experiment_without_runs(tmp_path: Path):
    folder = tmp_path / "blocks"
    (folder / "instances").mkdir(parents=True)
    shutil.copy(BW, folder / "domain.pddl")
    shutil.copy(BW_P01, folder / "instances" / "instance-1.pddl")
    proc = planner("benchmark", str(folder), "--instances", "99", "--planners", "genetic",
                   "--out", str(tmp_path / "out"))
    assert_bad_input(proc, "is selected by --instances 99", "the folder holds instances 1-1")
    assert not (tmp_path / "out").exists()


def test_version():
    proc = planner("--version")
    assert proc.returncode == 0 and proc.stdout.strip() == f"planner {__version__}"


@pytest.mark.parametrize("command", ["ground", "validate", "explain", "solve", "gantt",
                                     "compare"])
def test_a_missing_file_has_one_wording_in_every_command(command, tmp_path: Path):
    missing = tmp_path / "missing.pddl"
    argv = [command, BW, str(missing)]
    if command in ("validate", "explain", "gantt"):
        argv.append(BW_PLAN)
    if command == "gantt":
        argv += ["-o", str(tmp_path / "chart.png")]
    assert_bad_input(planner(*argv), f"file not found: {missing}")


def test_a_missing_plan_a_binary_file_and_a_folder_read_alike(tmp_path: Path):
    missing = tmp_path / "missing.plan"
    assert_bad_input(planner("validate", BW, BW_P01, str(missing)),
                     f"file not found: {missing}")
    binary = tmp_path / "image.bin"
    binary.write_bytes(b"\x89PNG\r\n\x1a\n\x00\x00\xff\xfe")
    for argv in (("ground", BW, str(binary)), ("validate", BW, BW_P01, str(binary))):
        assert_bad_input(planner(*argv), f"{binary} is not a text file (it contains NUL bytes)")
    assert_bad_input(planner("ground", BW, str(tmp_path)),
                     f"{tmp_path} is a directory, not a PDDL file")
    assert_bad_input(planner("validate", BW, BW_P01, str(tmp_path)),
                     f"{tmp_path} is a directory, not a plan file")


def test_a_negative_time_in_a_plan_is_bad_input_at_its_position(tmp_path: Path):
    plan = tmp_path / "neg.plan"
    plan.write_text("0.000: (unstack c a) [1.000]\n  -1.000: (put-down c) [1.000]\n")
    proc = planner("validate", BW, BW_P01, str(plan))
    assert_bad_input(proc, f"{plan}:2:3: negative time -1.000: a plan starts at time 0")


def test_a_task_without_actions_is_answered_without_a_search(tmp_path: Path):
    domain = tmp_path / "zero.pddl"
    domain.write_text(ZERO_DOMAIN)
    holds = tmp_path / "holds.pddl"
    holds.write_text("(define (problem holds) (:domain zero) (:init (r)) (:goal (r)))\n")
    never = tmp_path / "never.pddl"
    never.write_text("(define (problem never) (:domain zero) (:init (r)) (:goal (q)))\n")
    out = tmp_path / "empty.plan"
    proc = planner("solve", str(domain), str(holds), "-o", str(out))
    assert proc.returncode == 0 and "Traceback" not in proc.stderr, proc.stderr
    assert "solved: 0 actions" in proc.stdout and out.read_text() == ""
    proc = planner("solve", str(domain), str(never))
    assert proc.returncode == 1 and "Traceback" not in proc.stderr, proc.stderr
    assert "unsolvable: the goal atom (q) is unreachable" in proc.stdout
    # the Python API answers without a search too, and says why
    from planner import api

    outcome = api.solve(api.load(domain, never))
    assert not outcome.solved and outcome.evolution.generations == 0
    assert "the task grounds to no action" in outcome.validation.message
