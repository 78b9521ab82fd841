"""Runs that end when a user expects (issue 21), on the real command line:
the final polish bounded and said, ``replan --time-limit`` a wall with
solve's ``--quiet``/``--json``/progress, a slow population announced, and
outputs checked before any work."""

from __future__ import annotations

import json
import os
import subprocess
import sys
from pathlib import Path

import pytest

from tests.cli.shell import assert_bad_input, planner
from tests.conftest import ROOT, run_val

UW = str(ROOT / "domains" / "underwater.pddl")
CASE = ROOT / "problems" / "underwater" / "case-study.pddl"
BW = (str(ROOT / "domains" / "blocksworld.pddl"), str(ROOT / "problems/blocksworld/p01.pddl"))
# the keys of replan --json, finished or answered by the wall
REPLAN_KEYS = ["status", "valid", "at", "finished", "running", "aborted", "remaining",
               "actions", "makespan", "metric", "seconds", "first_plan_seconds", "state",
               "plan", "message", "notes"]


def test_a_short_search_gets_a_short_polish_and_says_so(tmp_path: Path):
    """Few generations: the polish stops at its share of the search's work
    (the same plan for the same seed), and the summary says so."""
    argv = ("solve", UW, str(CASE), "--population", "30", "--generations", "5", "--seed", "2")
    data = json.loads(planner(*argv, "--json").stdout)
    search = data["evaluations"] - data["polish_evaluations"]
    assert data["polish_budget"] == 3 * search
    assert data["polish_budget"] <= data["polish_evaluations"] < 2 * data["polish_budget"]
    assert data["valid"]
    again = planner(*argv, "--quiet", "-o", str(tmp_path / "p.plan"))
    assert again.returncode == 0
    assert (f"polish stopped at its budget of" in again.stdout), again.stdout
    assert run_val(UW, CASE, (tmp_path / "p.plan").read_text()).valid


@pytest.mark.parametrize("argv, option", [
    (("solve", *BW, "-o", "{missing}/p.plan"), "-o"),
    (("solve", *BW, "--gantt", "{missing}/g.png"), "--gantt"),
    (("solve", *BW, "--objective", "pareto", "-o", "{tmp}/p", "--front-plot",
      "{missing}/f.png"), "--front-plot"),
    (("replan", UW, str(CASE), str(CASE.with_suffix(".plan")), "--at", "1000",
      "--state-out", "{missing}/s.pddl"), "--state-out"),
    (("replan", UW, str(CASE), str(CASE.with_suffix(".plan")), "--at", "1000",
      "-o", "{tmp}"), "-o"),
])
def test_outputs_are_checked_before_any_work(tmp_path: Path, argv, option):
    missing = tmp_path / "no-such-folder"
    words = [w.format(missing=missing, tmp=tmp_path) for w in argv]
    proc = planner(*words, "--quiet")
    assert_bad_input(proc, f"cannot write {option} ")
    assert ("does not exist" in proc.stderr) or ("is a folder" in proc.stderr)
    assert "compiling" not in proc.stderr and not proc.stdout
    assert sorted(p.name for p in tmp_path.iterdir()) == []


@pytest.fixture(scope="module")
def mission(tmp_path_factory) -> tuple[Path, Path, Path]:
    """A generated 10 x 30 mission, its witness plan and an AUV lost at half of it."""
    folder = tmp_path_factory.mktemp("mission")
    problem, witness = folder / "m.pddl", folder / "m.plan"
    proc = planner("generate", "underwater", "--agents", "10", "--tasks", "30", "--seed", "1",
                   "-o", str(problem), "--witness", str(witness))
    assert proc.returncode == 0, proc.stderr
    event = folder / "lost.pddl"
    event.write_text("(:event (not (motion-free auv10)) (not (acoustic-free auv10))\n"
                     "  (not (payload-free auv10)) (:remove-goal (at auv10 base)"
                     " (status-reported auv10)))\n")
    return problem, witness, event


def _half(plan: Path) -> float:
    ends = [float(line.split(":")[0]) for line in plan.read_text().splitlines()
            if line and not line.startswith(";")]
    return round(max(ends) / 2)


def test_replan_time_limit_is_a_wall_with_solves_json(mission, tmp_path: Path):
    """replan --time-limit bounds the whole process as solve's does: it
    answers by the wall (a generous bound here: the overshoot is measured by
    bench/bench_wall.py --replan), with the keys of a finished re-plan, and a
    plan written is valid from the state written beside it."""
    problem, witness, event = mission
    at = _half(witness)
    new, state = tmp_path / "new.plan", tmp_path / "state.pddl"
    base = ("replan", UW, str(problem), str(witness), "--at", str(at), "--event", str(event),
            "--seed", "1", "--json")
    proc = planner(*base, "--time-limit", "6", "-o", str(new), "--state-out", str(state))
    data = json.loads(proc.stdout)
    assert list(data) == REPLAN_KEYS
    assert (proc.returncode, data["status"]) in ((0, "solved"), (1, "unsolved"))
    # the state is written when the search starts (a loaded machine may not get there)
    assert (data["state"] == str(state)) == state.is_file()
    assert data["seconds"] <= 6 + 5
    if data["valid"]:
        assert run_val(UW, state, new.read_text()).valid
    finished = planner(*base, "--generations", "3", "--population", "20")
    assert finished.returncode == 0 and list(json.loads(finished.stdout)) == REPLAN_KEYS


def test_replan_takes_quiet_and_shows_no_bar_off_a_terminal(mission, tmp_path: Path):
    problem, witness, event = mission
    proc = planner("replan", UW, str(problem), str(witness), "--at", str(_half(witness)),
                   "--event", str(event), "--quiet", "--population", "20",
                   "--generations", "3", "-o", str(tmp_path / "new.plan"))
    assert proc.returncode == 0, proc.stderr
    assert "re-planned" in proc.stdout and "gen/s" not in proc.stderr


def test_a_population_too_slow_is_announced_before_the_search():
    """A population whose generation would take long is said, with its
    memory and time, before any of it is built (the run is then stopped)."""
    env = {**os.environ, "PYTHONPATH": str(ROOT)}
    proc = subprocess.Popen([sys.executable, "-m", "planner", "solve", UW, str(CASE),
                             "--population", "1000000", "--quiet"], cwd=ROOT, env=env,
                            stdout=subprocess.DEVNULL, stderr=subprocess.PIPE, text=True)
    try:
        lines = []
        for line in proc.stderr:
            lines.append(line)
            if "needs about" in line:
                break
    finally:
        proc.kill()
        proc.wait()
    note = lines[-1]
    assert "population 1000000 needs about" in note and "GB of memory" in note
    assert "a generation" in note and "for 500 generations" in note
