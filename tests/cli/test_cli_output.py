"""What the commands print is true: no makespan for a plan that does not
run, the energy when it was minimised, charts titled and labelled, and an
experiment that says what it runs."""

from __future__ import annotations

from pathlib import Path

import pytest

from planner.cli import main
from tests.cli.shell import planner
from tests.conftest import ROOT

BW = str(ROOT / "domains" / "blocksworld.pddl")
BW_P01 = str(ROOT / "problems" / "blocksworld" / "p01.pddl")
UW = str(ROOT / "domains" / "underwater.pddl")
CASE = str(ROOT / "problems" / "underwater" / "case-study.pddl")
CASE_PLAN = str(ROOT / "problems" / "underwater" / "case-study.plan")


def run(capsys, *argv: str) -> tuple[int, str, str]:
    code = main(list(argv))
    out = capsys.readouterr()
    return code, out.out, out.err


def test_explain_of_an_unknown_action_prints_no_makespan(tmp_path: Path):
    plan = tmp_path / "fly.plan"
    plan.write_text("(unstack c a)\n(fly c b)\n")
    proc = planner("explain", BW, BW_P01, str(plan))
    assert proc.returncode == 1 and "Traceback" not in proc.stderr
    assert "unknown action 'fly'" in proc.stdout
    assert "makespan" not in proc.stdout
    proc = planner("explain", BW, BW_P01, str(ROOT / "problems" / "blocksworld" / "p01.plan"))
    assert proc.returncode == 0 and proc.stdout.rstrip().endswith("makespan 6")


@pytest.mark.parametrize("objective, shown", [("energy", True), ("weighted", True),
                                              ("makespan", False)])
def test_solve_summary_shows_the_energy_when_it_is_minimised(capsys, objective, shown):
    code, out, _ = run(capsys, "solve", UW, CASE, "--objective", objective, "--population", "20",
                       "--generations", "3", "--quiet")
    summary = out.splitlines()[0]
    assert summary.startswith("; ") and code in (0, 1)
    assert (", energy " in summary) is shown


def test_gantt_is_titled_with_the_problem_like_solve_gantt(tmp_path: Path):
    chart = tmp_path / "chart.svg"
    proc = planner("gantt", UW, CASE, CASE_PLAN, "-o", str(chart))
    assert proc.returncode == 0, proc.stderr
    svg = chart.read_text()
    assert "underwater-case-study: case-study.plan" in svg   # the problem's name
    assert "end level " in svg


def test_experiment_quick_says_what_it_runs(tmp_path: Path):
    proc = planner("experiment", "generations", "--quick", "--runs", "1", "--workers", "1",
                   "--no-plots", "--quiet", "--out", str(tmp_path / "quick"))
    assert proc.returncode == 0, proc.stderr
    first = proc.stderr.splitlines()[0]
    assert first.startswith("generations --quick, a smoke test, not the paper's table: "
                            "10, 20, 40 generations at population 20, 1 run each (3 runs)")
