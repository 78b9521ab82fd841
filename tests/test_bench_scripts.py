"""The measuring scripts of issue 10 (bench/bench_ipc.py, bench/bench_scale.py).

What the team relies on when it reads their tables: LPG-td's plans are read
and judged correctly (else every comparison is wrong), and a run's row says
what the run did (a plan it calls solved is VAL-valid, the measured fields
are there).  Timing figures are never asserted here.
"""

from __future__ import annotations

import importlib.util
import json
import sys
from pathlib import Path

import pytest

from tests.conftest import ROOT, instance, run_val

BENCH = ROOT / "bench"


def _module(name: str):
    sys.path.insert(0, str(BENCH))
    spec = importlib.util.spec_from_file_location(name, BENCH / f"{name}.py")
    mod = importlib.util.module_from_spec(spec)
    spec.loader.exec_module(mod)
    return mod


bench_ipc = _module("bench_ipc")
bench_scale = _module("bench_scale")


def _lpg() -> str:
    exe = bench_ipc.find_lpg()
    if exe is None:
        pytest.skip("LPG-td (up-lpg) is not installed")
    return exe


@pytest.mark.parametrize("domain, n", [("satellite-time-simple", 1), ("blocks", 3)])
def test_lpg_plans_are_read_as_lpg_meant_them(domain, n):
    """LPG-td writes ``t: (ACT) [d])`` and numbers STRIPS steps by layer; the
    converted plan of its best solution is valid for our validator and for
    VAL at LPG's separation, with the makespan it states."""
    d, p = instance(domain, n)
    run = bench_ipc.run_lpg(_lpg(), d, p, n=1, cputime=5, seed=1)
    assert run["status"] == "solved" and run["solutions"] == 1
    judge = bench_ipc.Judge(d, p)
    text = bench_ipc.lpg_plan_text(run["sol"], judge.durative)
    quality, verdict = judge.quality(text, tolerance=bench_ipc.LPG_TOLERANCE)
    assert verdict == "valid"
    assert run_val(d, p, text, tolerance=bench_ipc.LPG_TOLERANCE).valid
    stated = [ln for ln in run["sol"].splitlines() if ln.startswith(("; MakeSpan", "; NrActions"))]
    assert stated and quality == pytest.approx(float(stated[0].split()[-1]), abs=0.01)


def test_lpg_reads_files_named_relative_to_the_callers_folder(monkeypatch):
    """``bench_ipc.py ../shared/benchmarks/...`` names the files relative to
    where it runs; LPG-td runs in a temporary folder and still reads them."""
    d, p = instance("satellite-time-simple", 1)
    monkeypatch.chdir(d.parent.parent)
    rel = Path(d.parent.name)
    run = bench_ipc.run_lpg(_lpg(), rel / "domain.pddl", rel / "instances" / p.name, n=1,
                            cputime=5, seed=1)
    assert run["status"] == "solved", run["note"]


def test_lpg_cache_is_reused(tmp_path):
    d, p = instance("satellite-time-simple", 1)
    cache = bench_ipc.LpgCache(tmp_path / "lpg.json")
    first = cache.get(_lpg(), d, p, n=1, cputime=5, seed=1)
    data = json.loads((tmp_path / "lpg.json").read_text())
    assert len(data) == 1
    again = bench_ipc.LpgCache(tmp_path / "lpg.json").get("/nonexistent/lpg", d, p, n=1,
                                                          cputime=5, seed=1)
    assert again == first   # read from the file: the missing binary is never run


def test_a_maximised_metric_turns_the_ratio():
    judge = object.__new__(bench_ipc.Judge)
    judge.maximize = False
    assert judge.ratio(50.0, 40.0) == 1.25
    judge.maximize = True
    assert judge.ratio(50.0, 40.0) == 0.8


@pytest.mark.slow
def test_smallest_scale_run_writes_a_row_per_seed(tmp_path):
    """5 x 6, one seed, 2 s: the row has the witness, memory and, when the
    planner says solved, VAL's agreement; the plot is written."""
    out, png = tmp_path / "scale.json", tmp_path / "scale.png"
    assert bench_scale.main(["--sizes", "5x6", "--seeds", "1", "--time-limit", "2",
                             "--no-warm-up", "--json", str(out), "--plot", str(png)]) == 0
    data = json.loads(out.read_text())
    (row,) = data["runs"]
    assert row["status"] in ("solved", "unsolved")
    assert row["witness_makespan"] > 0 and row["rss_mb"] > 0 and row["cpu_s"] > 0
    if row["status"] == "solved":
        assert row["val"] == "valid" and row["ratio"] > 0
    assert png.stat().st_size > 0
    assert data["summary"][0]["runs"] == 1


@pytest.mark.slow
def test_smallest_ipc_run_judges_both_planners(tmp_path):
    """Instance 1, one seed, 2 s: LPG-td's plan passes both validators, ours
    too when the row says solved, and the summary names every target."""
    d, _ = instance("satellite-time-simple", 1)
    _lpg()
    out = tmp_path / "ipc.json"
    assert bench_ipc.main([str(d.parent), "--instances", "1", "--time-limit", "2",
                           "--lpg-cputime", "1", "--no-warm-up", "--lpg-cache",
                           str(tmp_path / "lpg.json"), "--json", str(out)]) == 0
    data = json.loads(out.read_text())
    (row,) = data["rows"]
    assert row["lpg_solved"] and row["lpg_val"] == "valid"
    (run,) = row["runs"]
    if run["status"] == "solved":
        assert run["val"] == "valid" and run["ours_check"] == "valid"
    assert any("first plan on 1-10" in t for t in data["summary"]["targets"])
