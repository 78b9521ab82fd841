"""Issue 10 items 1 and 4 as a user meets them: `planner solve` reports each
better valid plan (written to -o at once, in --json), a killed run leaves
its best plan on disk, and --time-limit bounds the whole process."""

from __future__ import annotations

import json
import os
import re
import signal
import subprocess
import sys
import time
from pathlib import Path

import pytest

from planner.cli import main
from tests.cli.shell import planner
from tests.conftest import ROOT, instance

CASE = (str(ROOT / "domains" / "underwater.pddl"),
        str(ROOT / "problems" / "underwater" / "case-study.pddl"))
FOREVER = ("--generations", "1000000")   # a run that only a limit or a signal ends


def _leftovers(folder: Path) -> list[str]:
    return sorted(p.name for p in folder.iterdir() if p.name.endswith(".tmp"))


def test_json_reports_the_first_plan_and_each_improvement(capsys):
    d, p = instance("satellite-time-simple", 3)
    code = main(["solve", str(d), str(p), "--seed", "1", "--json"])
    data = json.loads(capsys.readouterr().out)
    assert code == 0 and data["valid"]
    imps = data["improvements"]
    assert imps and data["first_plan_seconds"] == imps[0]["seconds"] > 0
    for a, b in zip(imps, imps[1:]):         # each better than the one before, later
        assert b["seconds"] >= a["seconds"] and b["generation"] >= a["generation"]
        assert b["cost"] < a["cost"] or b["makespan"] < a["makespan"]
    assert set(imps[0]) == {"seconds", "generation", "makespan", "metric", "cost"}
    assert imps[-1]["makespan"] == data["makespan"]   # the answer is the last one
    assert imps[-1]["generation"] <= data["generations"]
    assert imps[0]["seconds"] <= data["seconds"] + 1.0


def test_a_killed_run_leaves_its_best_plan_on_disk_and_val_accepts_it(tmp_path, val):
    d, p = instance("satellite-time-simple", 3)
    out = tmp_path / "best.plan"
    env = {**os.environ, "PYTHONPATH": str(ROOT)}
    proc = subprocess.Popen([sys.executable, "-m", "planner", "solve", str(d), str(p),
                             "--seed", "1", "-o", str(out), *FOREVER], cwd=ROOT, env=env,
                            stdout=subprocess.DEVNULL, stderr=subprocess.DEVNULL)
    try:
        t0 = time.monotonic()
        while not out.exists() and proc.poll() is None and time.monotonic() - t0 < 240:
            time.sleep(0.1)
        assert out.exists(), "no plan written within 240 s"
        time.sleep(1.0)                      # let it write a few improvements more
        assert proc.poll() is None, "the run should still be searching"
    finally:
        proc.send_signal(signal.SIGKILL)
        proc.wait()
    verdict = val(d, p, out.read_text())
    assert verdict.valid, verdict.output


def test_time_limit_bounds_the_whole_process(tmp_path, val):
    out = tmp_path / "case.plan"
    t0 = time.monotonic()
    proc = planner("solve", *CASE, "--seed", "1", "-o", str(out), "--time-limit", "2",
                   "--json", *FOREVER, timeout=120)
    wall = time.monotonic() - t0
    assert wall < 2 + 3, wall                # the S + 1 s, generously for a loaded machine
    assert "Traceback" not in proc.stderr
    data = json.loads(proc.stdout)
    assert data["stop_reason"] == "time limit"
    assert _leftovers(tmp_path) == []
    if proc.returncode == 0:                 # a plan in time: on disk, valid
        assert data["valid"] and val(*CASE, out.read_text()).valid
    else:                                    # none: exit 1, and nothing on disk
        assert proc.returncode == 1 and not data["valid"] and not out.exists()
        assert data["faults"]


def test_time_limit_gives_the_best_plan_so_far_with_exit_0(tmp_path, val):
    out = tmp_path / "p01.plan"
    bw = (str(ROOT / "domains" / "blocksworld.pddl"),
          str(ROOT / "problems" / "blocksworld" / "p01.pddl"))
    # how long this machine, now, takes to a first plan (from the process start)
    first = json.loads(planner("solve", *bw, "--seed", "1", "--json", "--generations", "20",
                               timeout=300).stdout)["first_plan_seconds"]
    limit = round(max(5.0, 3 * first + 3))
    t0 = time.monotonic()
    proc = planner("solve", *bw, "--seed", "1", "-o", str(out), "--time-limit", str(limit),
                   *FOREVER, timeout=limit + 120)
    wall = time.monotonic() - t0
    assert wall < limit + 3, (wall, limit)
    assert proc.returncode == 0, (limit, proc.stdout + proc.stderr)
    assert "stopped: time limit" in proc.stdout and "plan written to" in proc.stdout
    assert val(*bw, out.read_text()).valid


def test_time_limit_during_the_first_compile_exits_1_and_the_compile_goes_on(tmp_path):
    """A cold numba cache (a fresh install): the compile takes about a minute
    and cannot be interrupted, so the wall comes while it runs; it runs in a
    child that outlives the run, so that the next run finds it cached."""
    out = tmp_path / "never.plan"
    env = {**os.environ, "PYTHONPATH": str(ROOT), "NUMBA_CACHE_DIR": str(tmp_path / "cache")}
    t0 = time.monotonic()
    proc = subprocess.run([sys.executable, "-m", "planner", "solve", *CASE, "-o", str(out),
                           "--time-limit", "3"], capture_output=True, text=True, cwd=ROOT,
                          env=env, timeout=120)
    wall = time.monotonic() - t0
    child = re.search(r"in the background \(process (\d+)", proc.stdout)
    if child:
        pid = int(child[1])
        try:
            assert "--generations 1 " in _cmdline(pid)       # our compile, still going
        finally:
            os.killpg(pid, signal.SIGKILL)      # not to load the machine further
    assert wall < 3 + 3, wall
    assert proc.returncode == 1, proc.stdout + proc.stderr
    assert "Traceback" not in proc.stderr
    assert "time limit of 3 s" in proc.stdout
    if "while compiling the search kernel" in proc.stdout:    # (unless loading took 3 s)
        assert child, proc.stdout
    assert not out.exists() and _leftovers(tmp_path) == []


def _cmdline(pid: int) -> str:
    return Path(f"/proc/{pid}/cmdline").read_bytes().replace(b"\0", b" ").decode()


def test_the_answer_at_the_wall_has_the_fields_of_the_usual_answer(capsys, tmp_path):
    """What the timer prints (it then ends the process, so it is called here
    without that): the same JSON keys as a finished run, the best plan."""
    from planner import api
    from planner.cli import PHASE_SEARCHING, SolveRun, build_parser
    from planner.ga import GAConfig

    d, p = instance("satellite-time-simple", 1)
    argv = ["solve", str(d), str(p), "--seed", "1", "--json", "--generations", "40"]
    assert main(argv) == 0
    usual = json.loads(capsys.readouterr().out)
    args = build_parser().parse_args(argv + ["--time-limit", "600"])
    run = SolveRun(args, time.monotonic())
    loaded = api.load(d, p)
    outcome = api.solve(loaded, GAConfig(generations=40), seed=1, on_plan=run.on_plan,
                        callback=run.on_generation)
    run.phase = PHASE_SEARCHING
    assert run._answer_at_the_wall() == 0
    wall = json.loads(capsys.readouterr().out)
    assert set(wall) == set(usual)
    assert wall["valid"] and wall["stop_reason"] == "time limit"
    assert wall["makespan"] == outcome.improvements[-1].makespan
    assert wall["actions"] == len(wall["steps"]) > 0
    run.cancel()


def test_the_replan_answer_at_the_wall_has_the_keys_of_the_usual_one(capsys, tmp_path):
    """As for solve: ``planner replan``'s timer answers with the same JSON
    keys as a finished re-plan, for the best plan reported."""
    from planner import api
    from planner.cli import ReplanRun, build_parser
    from planner.ga import GAConfig
    from planner.pddl.event import read_event
    from planner.plans.planfile import read_plan

    d, p = CASE
    plan = str(ROOT / "problems" / "underwater" / "case-study.plan")
    event = str(ROOT / "problems" / "underwater" / "events" / "new-target.pddl")
    argv = ["replan", d, p, plan, "--at", "1000", "--event", event, "--seed", "2",
            "--generations", "10", "--population", "30", "--json",
            "--state-out", str(tmp_path / "state.pddl")]
    assert main(argv) == 0
    usual = json.loads(capsys.readouterr().out)
    run = ReplanRun(build_parser().parse_args(argv + ["--time-limit", "600"]), time.monotonic())
    loaded = api.load(d, p)

    def before_search(execution, state, text):
        run.execution = execution

    api.replan(loaded, read_plan(plan), 1000.0, event=read_event(event), seed=2,
               config=GAConfig(generations=10, population=30), on_plan=run.on_plan,
               callback=run.on_generation, before_search=before_search)
    assert run._answer_at_the_wall() == 0
    wall = json.loads(capsys.readouterr().out)
    assert set(wall) == set(usual)
    assert wall["valid"] and wall["message"].startswith("stopped: the time limit of 600 s")
    assert wall["finished"] == usual["finished"] and wall["actions"] > 0
    run.cancel()


@pytest.mark.parametrize("flag", ["--json", None])
def test_no_plan_at_the_wall_is_exit_1_with_the_phase(capsys, flag):
    from planner.cli import PHASE_LOADING, SolveRun, build_parser

    d, p = CASE
    args = build_parser().parse_args(["solve", d, p, "--time-limit", "600"]
                                     + ([flag] if flag else []))
    run = SolveRun(args, time.monotonic())
    run.phase = PHASE_LOADING
    assert run._answer_at_the_wall() == 1
    out = capsys.readouterr().out
    text = json.loads(out)["faults"][0] if flag else out
    assert "no valid plan found" in text and "while starting (imports, parsing, grounding)" in text
    run.cancel()


def test_the_wall_is_armed_from_the_words_before_the_parser_is_built():
    from planner.cli import early_wall

    now = time.monotonic()
    for words in (["solve", "d", "p", "--time-limit", "3"], ["solve", "d", "p", "--time-limit=3"]):
        run = early_wall(words, now)
        try:
            assert run is not None and run.deadline == now + 3 and not run.args.json
        finally:
            run.close()
    for words in (["solve", "d", "p"], ["compare", "d", "p", "--time-limit", "3"],
                  ["solve", "d", "p", "--time-limit", "0"], ["solve", "--time-limit", "x"]):
        assert early_wall(words, now) is None     # (the parser refuses the bad ones)


def test_a_metric_task_answers_and_writes_its_best_plan_by_metric(tmp_path, val):
    """umts-temporal 3 (issue 21): with a time limit the search's later plans
    can be cheaper by the fitness and longer; the answer, the file and the
    JSON are the validated plan of least makespan (the problem's metric)."""
    from tests.conftest import ipc_extra

    d, p = ipc_extra("ipc-2004/umts-temporal-strips", 3)
    out = tmp_path / "plan.txt"
    proc = planner("solve", str(d), str(p), "--seed", "1", "--time-limit", "6", "--json",
                   "--quiet", "-o", str(out))
    assert proc.returncode == 0, proc.stderr
    data = json.loads(proc.stdout)
    metrics = [r["metric"] for r in data["improvements"]]
    assert data["metric"] == min(metrics) == metrics[-1]
    assert data["cost"] == data["improvements"][-1]["cost"]
    assert val(d, p, out.read_text()).valid
    from planner import api

    assert abs(api.validate_files(d, p, out).metric - data["metric"]) < 1e-6
