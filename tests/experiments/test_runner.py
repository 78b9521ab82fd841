"""Experiments: seeded runs independent of the workers, resumable storage,
a Dask cluster on loopback, Ctrl-C keeping finished runs, tables and plots."""

from __future__ import annotations

import math
import signal
import subprocess
import sys
import time
from dataclasses import replace
from pathlib import Path

import numpy as np
import pytest

from planner.errors import PlannerError
from planner.experiments import plots, runner, tables
from planner.experiments.runner import Experiment, Job, RunResult, Setting
from planner.ga import GAConfig

ROOT = Path(__file__).resolve().parents[2]
DOMAIN = ROOT / "domains" / "underwater.pddl"
PROBLEM = ROOT / "problems" / "underwater" / "case-study.pddl"
TINY = Experiment("population", "population", (Setting(10, 6), Setting(12, 6)), runs=2, seed=5)


@pytest.fixture(scope="module")
def job() -> Job:
    return Job.from_files(DOMAIN, PROBLEM, GAConfig())


@pytest.fixture(scope="module")
def local_two(job, tmp_path_factory):
    """TINY run on two local worker processes."""
    folder = tmp_path_factory.mktemp("two")
    return runner.run_experiment(TINY, job, folder, workers=2)


def _costs(outcome) -> dict:
    return {r.key: (r.cost, r.feasible, r.best) for r in outcome.results}


def test_run_seeds_depend_only_on_seed_setting_and_run():
    small = runner.population_experiment(runs=2, seed=1, populations=(10, 200))
    big = runner.population_experiment(runs=30, seed=1)
    seeds = {(s.population, s.run): s.seed for s in big.specs()}
    assert all(seeds[(s.population, s.run)] == s.seed for s in small.specs())
    assert len(set(seeds.values())) == len(seeds)  # all different
    other = runner.population_experiment(runs=2, seed=2, populations=(10,))
    assert other.specs()[0].seed != small.specs()[0].seed


def test_results_do_not_depend_on_the_number_of_workers(job, local_two, tmp_path):
    one = runner.run_experiment(TINY, job, tmp_path, workers=1)
    assert one.complete and local_two.complete and one.new_runs == 4
    assert _costs(one) == _costs(local_two)
    assert all(len(r.best) == 7 and len(r.best_so_far) == 7 for r in one.results)


def test_stored_runs_read_back_and_resume_skips_them(job, local_two):
    folder = local_two.folder
    lines = (folder / runner.RUNS_CSV).read_text().splitlines()
    assert len(lines) == 1 + 4  # header + one row per run
    back = runner.read_runs(folder)
    assert {k: (v.cost, v.feasible, v.best) for k, v in back.items()} == _costs(local_two)
    again = runner.run_experiment(TINY, job, folder, workers=2)
    assert again.new_runs == 0 and again.complete
    more = runner.run_experiment(replace(TINY, runs=3), job, folder, workers=2)
    assert more.new_runs == 2 and len(more.results) == 6  # only run 2 of each setting
    assert len((folder / runner.RUNS_CSV).read_text().splitlines()) == 1 + 6


def test_a_half_written_last_row_is_dropped_and_redone(job, tmp_path):
    exp = replace(TINY, settings=(Setting(10, 6),), runs=1)
    first = runner.run_experiment(exp, job, tmp_path, workers=1)
    csv = tmp_path / runner.RUNS_CSV
    text = csv.read_text()
    csv.write_text(text[:-9])  # killed while writing the row
    again = runner.run_experiment(exp, job, tmp_path, workers=1)
    assert again.new_runs == 1
    assert len(csv.read_text().splitlines()) == 2  # header + the redone row, nothing glued
    assert _costs(again) == _costs(first)


def test_a_folder_of_another_experiment_is_refused(job, local_two):
    with pytest.raises(PlannerError, match="another experiment.*seed"):
        runner.run_experiment(replace(TINY, seed=6), job, local_two.folder, workers=1)
    other = Job(job.domain_text, job.problem_text, "d", "p", GAConfig(elite=3))
    with pytest.raises(PlannerError, match="config"):
        runner.run_experiment(TINY, other, local_two.folder, workers=1)


def test_a_population_too_large_for_the_workers_is_refused_before_they_start(
        job, tmp_path, monkeypatch):
    from planner.ga.search import memory

    monkeypatch.setattr(memory, "available_bytes", lambda: 8 * 2**20)
    big = Experiment("population", "population", (Setting(10, 6), Setting(20_000, 6)),
                     runs=2, seed=5)
    with pytest.raises(PlannerError, match=r"population 20000 needs at least .* of memory "
                                           r"\(2 runs at once\)") as err:
        runner.run_experiment(big, job, tmp_path / "out", workers=2)
    assert "fewer workers" in err.value.hint
    assert not (tmp_path / "out").exists()


def test_bad_problem_is_reported_before_any_worker_starts(tmp_path):
    bad = tmp_path / "bad.pddl"
    bad.write_text("(define (problem x) (:domain underwater) (:objects a - nothing))")
    with pytest.raises(PlannerError):
        runner.run_experiment(TINY, Job.from_files(DOMAIN, bad), tmp_path / "out")


def test_dask_local_cluster_on_loopback_gives_the_same_runs(job, local_two, tmp_path):
    distributed = pytest.importorskip("distributed")
    with distributed.LocalCluster(n_workers=1, processes=False, threads_per_worker=1,
                                  protocol="tcp", host="127.0.0.1", dashboard_address=None) as cluster:
        assert cluster.scheduler_address.startswith("tcp://127.0.0.1:")
        seen = []
        outcome = runner.run_experiment(TINY, job, tmp_path, scheduler=cluster.scheduler_address,
                                        on_result=seen.append)
    assert outcome.complete and len(seen) == 4
    assert _costs(outcome) == _costs(local_two)


def test_ctrl_c_keeps_finished_runs_and_a_restart_resumes(tmp_path):
    out = tmp_path / "gen"
    base = [sys.executable, "-m", "planner.experiments.cli", "experiment", "generations",
            "--population", "10", "--runs", "2", "--workers", "1", "--out", str(out),
            "--no-plots", "--quiet"]
    # two quick runs (5 generations), then two that take far longer than the test waits
    # a shell's background job (a CI runner's) ignores SIGINT, and so would the child:
    # give it the default disposition, so that Python turns SIGINT into Ctrl-C
    proc = subprocess.Popen(base + ["--values", "5,200000"], cwd=ROOT, stdout=subprocess.PIPE,
                            stderr=subprocess.PIPE, text=True,
                            preexec_fn=lambda: signal.signal(signal.SIGINT, signal.SIG_DFL))
    csv = out / runner.RUNS_CSV
    deadline = time.monotonic() + 90  # generous: numba may compile on a loaded machine
    while time.monotonic() < deadline:
        if csv.is_file() and len(csv.read_text().splitlines()) >= 3:
            break
        time.sleep(0.1)
    else:
        proc.kill()
        pytest.fail("the quick runs did not finish in time")
    time.sleep(0.5)  # the slow run is under way
    proc.send_signal(signal.SIGINT)
    _, err = proc.communicate(timeout=60)
    assert proc.returncode == 130, err
    assert "2 of 4 runs kept" in err
    kept = runner.read_runs(out)
    assert sorted((k[1], k[2]) for k in kept) == [(5, 0), (5, 1)]
    # resume with the slow setting swapped for another quick one: only its runs are done
    done = subprocess.run(base + ["--values", "5,6"], cwd=ROOT, capture_output=True, text=True,
                          timeout=180)
    assert done.returncode == 0, done.stderr
    assert "2 new runs, 4 in all" in done.stdout
    after = runner.read_runs(out)
    assert {k: v.cost for k, v in after.items() if k in kept} == {k: v.cost for k, v in kept.items()}
    assert len(csv.read_text().splitlines()) == 1 + 4


def _result(pop, run, cost, feasible, makespan=math.nan, seconds=1.0):
    return RunResult(pop, 50, run, run, cost, feasible, feasible, makespan, 0.0, seconds, 50, 3,
                     "generations", best=(cost + 2, cost), best_so_far=(cost + 1, cost),
                     mean=(cost + 5, cost + 3))


def test_summary_statistics_per_setting(tmp_path):
    results = [_result(10, 0, 1.0, True, 100.0, 2.0), _result(10, 1, 3.0, True, 120.0, 4.0),
               _result(10, 2, 8.0, False), _result(20, 0, -5.0, True, 90.0)]
    rows = tables.summarize(results)
    assert [r.population for r in rows] == [10, 20]
    r = rows[0]
    assert (r.runs, r.mean, r.median, r.min, r.max) == (3, 4.0, 3.0, 1.0, 8.0)
    assert r.std == pytest.approx(math.sqrt(13.0))  # sample std
    assert (r.feasible, r.valid, r.makespan_median, r.makespan_best) == (2, 2, 110.0, 100.0)
    assert r.seconds == pytest.approx(7.0 / 3)
    assert rows[1].std == 0.0
    tables.write_summary(tmp_path / "s.csv", rows)
    lines = (tmp_path / "s.csv").read_text().splitlines()
    assert lines[0].startswith("population,generations,runs,mean,std") and len(lines) == 3
    text = tables.format_table(rows, "population")
    assert "2/3" in text and "Pop." in text


def test_figures_are_written(tmp_path, local_two):
    rows = tables.summarize(local_two.results)
    plots.plot_mean_cost(local_two.results, "population", tmp_path / "fig5.png")
    plots.plot_spread(rows, "population", tmp_path / "fig6.svg")
    setting = plots.convergence_setting(TINY.settings, "population")
    assert setting == Setting(12, 6)
    plots.plot_convergence(local_two.results, setting, tmp_path / "fig8.png")
    for name in ("fig5.png", "fig8.png"):
        assert (tmp_path / name).read_bytes()[:4] == b"\x89PNG"
    assert b"<svg" in (tmp_path / "fig6.svg").read_bytes()[:400]
    assert sorted(p.name for p in tmp_path.iterdir()) == ["fig5.png", "fig6.svg", "fig8.png"]


def test_the_zoom_panel_zooms_on_the_final_costs():
    curves = [np.linspace(800.0, 10.0, 31), np.r_[np.linspace(850.0, 373.0, 29), 373.0, 373.0]]
    fig, ax = plots._figure()
    ax.plot(curves[0])
    ax.plot(curves[1])
    full = ax.get_ylim()
    x0, x1, y0, y1 = plots._zoom(ax, curves)
    assert ax.get_ylim() == (y0, y1) and ax.get_xlim() == (x0, x1)
    assert y0 < 10.0 and 373.0 < y1 < 500.0 < full[1]     # the band of the finals
    assert 0 < x0 < 30 == x1                                # the last generations only
