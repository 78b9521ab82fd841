"""planner benchmark on a Dask cluster: the same rows as a local sweep, each
run still killed at its limit on its worker, and a sweep that survives a lost
worker and resumes after a lost scheduler."""

from __future__ import annotations

import csv
import os
import shutil
import signal
import socket
import subprocess
import sys
import time
from pathlib import Path

import pytest

from planner.compare import benchmark as bm
from planner.compare.runners import run_planner
from tests.conftest import ROOT, instance

distributed = pytest.importorskip("distributed")

PLANNERS = ["genetic", "tests.compare.fakes:napper"]
#: stops at its generations, whatever the load: seeded, repeatable
GA = {"population": 20, "generations": 20, "extend": "none"}
#: the GA above takes well under a second; the limit is wide for a loaded machine,
#: where a child's start alone can take seconds (the runner kills at limit + 10 s)
LIMIT = 20.0
#: what a run gives whichever machine runs it (not its times)
SAME = ("domain", "instance", "planner", "status", "valid", "val_valid", "actions",
        "makespan", "metric", "note", "reader")


def _folder(root: Path) -> Path:
    """blocks 1-2 and gripper 1, laid out like the shared benchmarks."""
    for domain, numbers in (("blocks", (1, 2)), ("gripper", (1,))):
        for n in numbers:
            d, p = instance(domain, n)
            (root / domain / "instances").mkdir(parents=True, exist_ok=True)
            shutil.copy(d, root / domain / "domain.pddl")
            shutil.copy(p, root / domain / "instances" / p.name)
    return root


def _rows(out: Path) -> list[dict[str, str]]:
    with open(out / "runs.csv", newline="") as fh:
        return list(csv.DictReader(fh))


def _same(rows: list[dict[str, str]]) -> list[tuple[str, ...]]:
    return sorted(tuple(r[c] for c in SAME) for r in rows)


@pytest.fixture(scope="module")
def local(tmp_path_factory):
    """The sweep run here, one run after the other: what the cluster must give."""
    root = _folder(tmp_path_factory.mktemp("bench"))
    d, p = instance("blocks", 1)
    with pytest.MonkeyPatch.context() as mp:
        mp.chdir(ROOT)   # module:function planners are imported from here
        # a cold numba cache compiles the kernel in the first genetic run: let
        # it finish here, so that no run of the sweeps spends its limit compiling
        run_planner("genetic", d, p, time_limit=600,
                    ga_options={"population": 10, "generations": 2, "extend": "plan"})
        out = tmp_path_factory.mktemp("local")
        bm.run_benchmark(root, PLANNERS, out, time_limit=LIMIT, ga_options=GA)
    rows = _rows(out)
    assert len(rows) == 6 and all(r["status"] == "solved" for r in rows
                                  if r["planner"] == "genetic")
    return root, rows


def test_a_local_cluster_gives_the_rows_of_a_local_sweep(local, tmp_path, monkeypatch):
    monkeypatch.chdir(ROOT)
    root, expected = local
    seen = []
    with distributed.LocalCluster(n_workers=2, processes=False, threads_per_worker=1,
                                  protocol="tcp", host="127.0.0.1",
                                  dashboard_address=None) as cluster:
        runs = bm.run_benchmark(root, PLANNERS, tmp_path, time_limit=LIMIT, ga_options=GA,
                                scheduler=cluster.scheduler_address,
                                progress=lambda run, skipped: seen.append(skipped))
    assert seen == [False] * 6
    # both planners take a seed (a module:function planner is handed one): --seed 0
    assert [r.key for r in runs] == [(d, n, p, 0) for d, n in (("blocks", 1), ("blocks", 2),
                                                               ("gripper", 1)) for p in PLANNERS]
    assert _same(_rows(tmp_path)) == _same(expected)


def test_a_run_is_killed_at_its_limit_on_its_worker(tmp_path, monkeypatch):
    monkeypatch.chdir(ROOT)
    root = tmp_path / "bench"
    d, p = instance("blocks", 1)
    (root / "blocks" / "instances").mkdir(parents=True)
    shutil.copy(d, root / "blocks" / "domain.pddl")
    shutil.copy(p, root / "blocks" / "instances" / p.name)
    with distributed.LocalCluster(n_workers=1, processes=False, threads_per_worker=1,
                                  protocol="tcp", host="127.0.0.1",
                                  dashboard_address=None) as cluster:
        [run] = bm.run_benchmark(root, ["tests.compare.fakes:sleeper"], tmp_path / "out",
                                 time_limit=1, scheduler=cluster.scheduler_address)
    assert run.row.status == "timeout" and "(time limit 1 s)" in run.row.note


def _free_port() -> int:
    with socket.socket() as s:
        s.bind(("127.0.0.1", 0))
        return s.getsockname()[1]


class _Cluster:
    """A scheduler and workers on 127.0.0.1, each a process of its own (no
    nanny: killing a worker's process is losing the worker)."""

    def __init__(self, workers: int) -> None:
        self.address = f"tcp://127.0.0.1:{_free_port()}"
        port = self.address.rsplit(":", 1)[1]
        quiet = {"stdout": subprocess.DEVNULL, "stderr": subprocess.DEVNULL, "cwd": ROOT}
        self.scheduler = subprocess.Popen(
            [sys.executable, "-m", "distributed.cli.dask_scheduler", "--host", "127.0.0.1",
             "--port", port, "--no-dashboard"], **quiet)
        self.workers = [subprocess.Popen(
            [sys.executable, "-m", "distributed.cli.dask_worker", self.address, "--nthreads",
             "1", "--no-nanny", "--no-dashboard", "--host", "127.0.0.1"], **quiet)
            for _ in range(workers)]
        with distributed.Client(self.address, timeout=60) as client:
            client.wait_for_workers(workers, timeout=120)

    def kill(self, proc: subprocess.Popen) -> None:
        proc.send_signal(signal.SIGKILL)
        proc.wait()

    def close(self) -> None:
        for p in self.workers + [self.scheduler]:
            if p.poll() is None:
                self.kill(p)


def _wait_rows(out: Path, n: int, proc: subprocess.Popen, timeout: float = 120) -> None:
    deadline = time.monotonic() + timeout
    while time.monotonic() < deadline and proc.poll() is None:
        if (out / "runs.csv").is_file() and len(_rows(out)) >= n:
            return
        time.sleep(0.05)
    pytest.fail(f"{n} runs did not come back in time (exit {proc.poll()})")


def test_a_sweep_survives_a_lost_worker_and_resumes_after_a_lost_scheduler(local, tmp_path):
    root, expected = local
    out = tmp_path / "out"
    env = dict(os.environ, DASK_DISTRIBUTED__COMM__TIMEOUTS__CONNECT="3s")  # give up soon

    def sweep(address: str) -> subprocess.Popen:
        return subprocess.Popen(
            [sys.executable, "-m", "planner", "benchmark", str(root), "--planners",
             ",".join(PLANNERS), "--time-limit", str(LIMIT), "--population", "20",
             "--generations", "20", "--extend", "none", "--out", str(out), "--scheduler",
             address, "--no-plots", "--quiet"], cwd=ROOT, env=env, stdout=subprocess.PIPE, stderr=subprocess.PIPE,
            text=True)

    first = _Cluster(workers=2)
    try:
        proc = sweep(first.address)
        _wait_rows(out, 1, proc)
        first.kill(first.workers[0])     # its run goes back to the other worker
        _wait_rows(out, 3, proc)
        first.kill(first.scheduler)
        _, err = proc.communicate(timeout=120)
    finally:
        first.close()
    assert proc.returncode == 2, err
    assert "lost the Dask scheduler" in err and "run the same command again" in err
    kept = (out / "runs.csv").read_text()
    assert 3 <= len(_rows(out)) < 6

    second = _Cluster(workers=2)
    try:
        proc = sweep(second.address)
        _, err = proc.communicate(timeout=300)
    finally:
        second.close()
    assert proc.returncode == 0, err
    assert (out / "runs.csv").read_text().startswith(kept)   # finished runs never rerun
    rows = _rows(out)
    assert len({(r["domain"], r["instance"], r["planner"]) for r in rows}) == len(rows) == 6
    assert _same(rows) == _same(expected)
