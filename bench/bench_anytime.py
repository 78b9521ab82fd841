"""Anytime reporting and the hard time limit, measured (not a test).

    python bench/bench_anytime.py                  # both parts
    python bench/bench_anytime.py --part cost --seeds 1 2 3
    python bench/bench_anytime.py --part wall --limits 2 5 10 --runs 5 [--cold]

``cost``: what validating the improvements costs. ``api.solve`` on the case
study at the default setting (population 200, 500 generations), plain and
anytime, per seed: wall and CPU time of each, the anytime run's seconds
spent scheduling and validating improvements, how many valid plans it
reported, and when the first came.

``wall``: how far past ``--time-limit S`` the process ends. ``planner solve``
on the case study with a million generations (only the limit ends it), in
a subprocess, each run's whole-process wall and CPU time, the exit status
and the overshoot (wall - S); medians and maxima per limit.  ``--cold``
adds runs with an empty ``NUMBA_CACHE_DIR`` (the wall comes during the
compile).  On a shared machine the figures are noisy: quote medians.
"""

from __future__ import annotations

import argparse
import os
import re
import resource
import signal
import statistics
import subprocess
import sys
import tempfile
import time
from pathlib import Path

ROOT = Path(__file__).resolve().parent.parent
sys.path.insert(0, str(ROOT))
CASE = (ROOT / "domains" / "underwater.pddl", ROOT / "problems" / "underwater" / "case-study.pddl")


def _children_cpu() -> float:
    r = resource.getrusage(resource.RUSAGE_CHILDREN)
    return r.ru_utime + r.ru_stime


def cost(seeds: list[int]) -> None:
    from planner import api
    from planner.ga import GAConfig

    loaded = api.load(*CASE)
    api.solve(loaded, GAConfig(generations=2), seed=0)          # warm: compile, caches
    print("seed  plain wall/cpu   anytime wall/cpu  validating  reported  first")
    rows = []
    for seed in seeds:
        w, c = time.perf_counter(), time.process_time()
        plain = api.solve(loaded, GAConfig(), seed=seed)
        pw, pc = time.perf_counter() - w, time.process_time() - c
        w, c = time.perf_counter(), time.process_time()
        told: list = []
        any_ = api.solve(loaded, GAConfig(), seed=seed, on_plan=told.append)
        aw, ac = time.perf_counter() - w, time.process_time() - c
        assert any_.evolution.cost == plain.evolution.cost, "anytime changed the search"
        rows.append((pw, pc, aw, ac, any_.anytime_seconds))
        print(f"{seed:>4}  {pw:6.2f} / {pc:6.2f}  {aw:6.2f} / {ac:6.2f}  "
              f"{any_.anytime_seconds:8.3f} s  {len(told):>8}  "
              f"{any_.first_plan_seconds:6.2f} s")
    med = [statistics.median(col) for col in zip(*rows)]
    print(f"median: plain {med[0]:.2f} s wall {med[1]:.2f} s cpu; anytime {med[2]:.2f} s wall "
          f"{med[3]:.2f} s cpu; validating improvements {med[4]:.3f} s "
          f"({100 * med[4] / med[2]:.1f} % of the anytime run's wall)")


def _solve(limit: float, env: dict[str, str]) -> tuple[float, float, int, str]:
    with tempfile.TemporaryDirectory() as tmp:
        cmd = [sys.executable, "-m", "planner", "solve", *map(str, CASE), "--seed", "1",
               "--generations", "1000000", "--time-limit", str(limit), "-o",
               str(Path(tmp) / "plan"), "--quiet"]
        c0, t0 = _children_cpu(), time.perf_counter()
        proc = subprocess.run(cmd, cwd=ROOT, env=env, capture_output=True, text=True)
        wall, cpu = time.perf_counter() - t0, _children_cpu() - c0
        left = [p.name for p in Path(tmp).iterdir() if p.name.endswith(".tmp")]
    child = re.search(r"in the background \(process (\d+)", proc.stdout)
    if child:      # a cold run's compile goes on in the background: not here
        try:
            os.killpg(int(child[1]), signal.SIGKILL)
        except ProcessLookupError:
            pass
    if left:
        sys.exit(f"partly written files left: {left}")
    last = (proc.stdout.strip().splitlines() or [""])[0]
    return wall, cpu, proc.returncode, last


def wall(limits: list[float], runs: int, cold: bool) -> None:
    env = dict(os.environ, PYTHONPATH=str(ROOT) + os.pathsep + os.environ.get("PYTHONPATH", ""))
    for limit in limits:
        over = []
        for i in range(runs):
            w, c, code, line = _solve(limit, env)
            over.append(w - limit)
            print(f"--time-limit {limit:g} run {i + 1}: {w:6.2f} s wall {c:6.2f} s cpu, "
                  f"exit {code}, overshoot {w - limit:+.2f} s  {line[:100]}", flush=True)
        print(f"--time-limit {limit:g}: overshoot median {statistics.median(over):+.2f} s, "
              f"max {max(over):+.2f} s over {runs} runs")
    if cold:
        for i in range(runs):
            with tempfile.TemporaryDirectory() as cache:
                w, c, code, line = _solve(limits[0], dict(env, NUMBA_CACHE_DIR=cache))
            print(f"cold cache, --time-limit {limits[0]:g} run {i + 1}: {w:6.2f} s wall "
                  f"{c:6.2f} s cpu, exit {code}, overshoot {w - limits[0]:+.2f} s  {line[:100]}")


def main() -> None:
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("--part", choices=["cost", "wall", "both"], default="both")
    ap.add_argument("--seeds", type=int, nargs="+", default=[1, 2, 3])
    ap.add_argument("--limits", type=float, nargs="+", default=[2, 5, 10])
    ap.add_argument("--runs", type=int, default=3)
    ap.add_argument("--cold", action="store_true", help="also runs on an empty numba cache")
    args = ap.parse_args()
    if args.part in ("cost", "both"):
        cost(args.seeds)
    if args.part in ("wall", "both"):
        wall(args.limits, args.runs, args.cold)


if __name__ == "__main__":
    main()
