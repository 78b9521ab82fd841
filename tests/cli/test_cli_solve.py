"""`planner solve` as a user meets it: plans written only when valid, JSON, seeds."""

from __future__ import annotations

import dataclasses
import json
from pathlib import Path

from planner.cli import main
from tests.conftest import ROOT, instance

BW_DOMAIN = str(ROOT / "domains" / "blocksworld.pddl")
BW_P01 = str(ROOT / "problems" / "blocksworld" / "p01.pddl")


def run(capsys, *argv: str) -> tuple[int, str, str]:
    code = main(list(argv))
    out = capsys.readouterr()
    return code, out.out, out.err


def test_solve_writes_a_plan_val_accepts(capsys, tmp_path: Path, val):
    out_plan = tmp_path / "p01.plan"
    code, out, _ = run(capsys, "solve", BW_DOMAIN, BW_P01, "--seed", "1", "-o", str(out_plan))
    assert code == 0 and "solved" in out
    assert val(BW_DOMAIN, BW_P01, out_plan.read_text()).valid


def test_solve_json_reports_every_field(capsys):
    d, p = instance("satellite-time-simple", 1)
    code, out, _ = run(capsys, "solve", str(d), str(p), "--seed", "0", "--json")
    data = json.loads(out)
    assert code == 0 and data["status"] == "solved" and data["valid"] is True
    for key in ("makespan", "energy", "cost", "actions", "agents_used", "generations",
                "evaluations", "seconds", "seed", "stop_reason", "steps"):
        assert key in data
    assert data["actions"] == len(data["steps"]) > 0
    assert data["stop_reason"] == "generations"                 # the machine value, stable
    assert 0 < data["search_seconds"] and 0 <= data["polish_seconds"]
    assert data["search_seconds"] + data["polish_seconds"] <= data["seconds"] + 0.002  # rounded
    first = data["steps"][0]
    assert set(first) == {"agent", "action", "start", "duration"}
    assert data["makespan"] == max(s["start"] + s["duration"] for s in data["steps"])


def test_same_seed_same_plan(capsys):
    d, p = instance("satellite-time-simple", 1)
    args = ("solve", str(d), str(p), "--seed", "7", "--generations", "60", "--population", "60")
    _, first, _ = run(capsys, *args)
    _, second, _ = run(capsys, *args)
    strip = lambda text: [l for l in text.splitlines() if not l.startswith(";")]  # noqa: E731
    assert strip(first) == strip(second) and strip(first)


def test_unsolved_exits_1_names_the_faults_and_writes_nothing(capsys, tmp_path: Path):
    d, p = instance("logistics", 3)
    out_plan = tmp_path / "never.plan"
    code, out, _ = run(capsys, "solve", str(d), str(p), "--generations", "2",
                       "--population", "4", "--operators", "paper", "-o", str(out_plan))
    assert code == 1
    assert "no valid plan found" in out and "goal" in out
    assert not out_plan.exists()


def test_bad_options_and_bad_files_exit_2(capsys, tmp_path: Path):
    code, _, err = run(capsys, "solve", BW_DOMAIN, BW_P01, "--elite", "300")
    assert code == 2 and "elite" in err
    code, _, err = run(capsys, "solve", BW_DOMAIN, str(tmp_path / "missing.pddl"))
    assert code == 2 and "missing.pddl" in err


def test_gantt_command_and_solve_gantt_write_pictures(capsys, tmp_path: Path):
    domain = str(ROOT / "domains" / "underwater.pddl")
    problem = str(ROOT / "problems" / "underwater" / "case-study.pddl")
    plan = str(ROOT / "problems" / "underwater" / "case-study.plan")
    chart = tmp_path / "case.png"
    code, out, _ = run(capsys, "gantt", domain, problem, plan, "-o", str(chart))
    assert code == 0 and chart.read_bytes().startswith(b"\x89PNG")
    d, p = instance("satellite-time-simple", 1)
    chart = tmp_path / "sat.svg"
    code, _, _ = run(capsys, "solve", str(d), str(p), "--generations", "150",
                     "--gantt", str(chart))
    assert code == 0 and b"<svg" in chart.read_bytes()[:400]
    code, _, err = run(capsys, "gantt", domain, problem, plan, "-o", str(tmp_path / "x.gif"))
    assert code == 2 and ".gif" in err


def test_unwritable_output_is_bad_input_and_leaves_no_file(capsys, tmp_path: Path):
    target = tmp_path / "no-such-folder" / "p01.plan"
    code, _, err = run(capsys, "solve", BW_DOMAIN, BW_P01, "--seed", "1", "-o", str(target))
    assert code == 2 and "cannot write" in err and str(target) in err
    assert not target.parent.exists()


def test_progress_bar_shows_the_best_valid_makespan_of_temporal_tasks():
    from planner import api
    from planner.cli import progress_text
    from planner.ga import GAConfig

    d, p = instance("satellite-time-simple", 1)
    seen = []
    api.solve(api.load(d, p), GAConfig(population=20, generations=15, polish=False), seed=0,
              callback=lambda gen, stats: seen.append(stats))
    last = seen[-1]
    assert last.best_makespan > 0                   # a valid plan was found early
    assert f"makespan {last.best_makespan:.2f}" in progress_text(last, durative=True)
    assert "makespan" not in progress_text(last, durative=False)
    none_yet = dataclasses.replace(last, best_makespan=float("nan"))
    assert "makespan" not in progress_text(none_yet, durative=True)


def test_solve_uses_the_time_limit_and_keeps_it(capsys):
    # 3 generations of 10 find no plan here; --time-limit makes the search go
    # on, and the run ends at the limit (generous bound: a loaded machine)
    import time
    d = str(ROOT / "domains" / "underwater.pddl")
    p = str(ROOT / "problems" / "underwater" / "case-study.pddl")
    start = time.perf_counter()
    code, out, _ = run(capsys, "solve", d, p, "--population", "10", "--generations", "3",
                       "--seed", "2", "--time-limit", "8", "--json")
    wall = time.perf_counter() - start
    data = json.loads(out)
    assert data["generations"] > 3 and data["seconds"] <= 8 + 3 and wall <= 8 + 20
    assert (code, data["status"]) in ((0, "solved"), (1, "unsolved"))


def test_a_bad_chart_name_is_refused_before_the_search(capsys, tmp_path: Path, monkeypatch):
    """--gantt x.gif (and the front's --front-plot) fail at once, not after the run."""
    import planner.api

    def no_search(*args, **kwargs):
        raise AssertionError("the search ran before the chart name was checked")

    monkeypatch.setattr(planner.api, "solve", no_search)
    monkeypatch.setattr(planner.api, "replan", no_search)
    out_plan = tmp_path / "p.plan"
    for argv in (("solve", BW_DOMAIN, BW_P01, "-o", str(out_plan), "--gantt", "x.gif"),
                 ("solve", BW_DOMAIN, BW_P01, "--objective", "pareto", "-o", str(out_plan),
                  "--front-plot", "front.jpeg")):
        code, _, err = run(capsys, *argv)
        assert code == 2 and "unknown format" in err, err
    uw = ROOT / "domains" / "underwater.pddl"
    case = ROOT / "problems" / "underwater" / "case-study.pddl"
    code, _, err = run(capsys, "replan", str(uw), str(case), str(case.with_suffix(".plan")),
                       "--at", "100", "-o", str(out_plan), "--gantt", "chart.bmp")
    assert code == 2 and "unknown format" in err, err
    assert not out_plan.exists()


def test_a_python_caller_gets_its_garbage_collector_back(capsys):
    """``main`` called from Python (a notebook, bench/) freezes the heap for
    the run's wall (planner.process) and leaves the interpreter as it found
    it: collecting, nothing frozen."""
    import gc

    assert gc.isenabled()
    assert main(["solve", BW_DOMAIN, BW_P01, "--generations", "2", "--population", "10"]) == 0
    assert gc.isenabled() and gc.get_freeze_count() == 0
    capsys.readouterr()
