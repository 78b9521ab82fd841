"""Cold-compile time of the README's first command (not a test).

    python bench/bench_compile.py            # 3 cold runs + 1 warm run
    python bench/bench_compile.py --runs 5

Runs ``planner solve domains/blocksworld.pddl problems/blocksworld/p01.pddl
--seed 1`` in a subprocess, each cold run with a fresh empty
``NUMBA_CACHE_DIR`` (what a fresh install sees: numba compiles the search
kernel), then once more on the cache the last cold run left (warm).  Prints
each whole-process wall time and CPU time (user + system, less sensitive to
a shared machine's load than wall time), the cold medians and the warm run.
On a shared machine the figures are noisy: quote the medians.
"""

from __future__ import annotations

import argparse
import os
import resource
import statistics
import subprocess
import sys
import tempfile
import time
from pathlib import Path

ROOT = Path(__file__).resolve().parent.parent
COMMAND = ["-m", "planner", "solve", "domains/blocksworld.pddl",
           "problems/blocksworld/p01.pddl", "--seed", "1"]


def _children_cpu() -> float:
    r = resource.getrusage(resource.RUSAGE_CHILDREN)
    return r.ru_utime + r.ru_stime


def run(cache_dir: str) -> tuple[float, float, str]:
    """Wall and CPU time of one solve with numba's cache in ``cache_dir``,
    and its stderr."""
    env = dict(os.environ, NUMBA_CACHE_DIR=cache_dir,
               PYTHONPATH=str(ROOT) + os.pathsep + os.environ.get("PYTHONPATH", ""))
    c0, t0 = _children_cpu(), time.perf_counter()
    proc = subprocess.run([sys.executable, *COMMAND], cwd=ROOT, env=env,
                          capture_output=True, text=True)
    wall, cpu = time.perf_counter() - t0, _children_cpu() - c0
    if proc.returncode not in (0, 1):
        sys.exit(f"planner solve failed ({proc.returncode}):\n{proc.stderr}")
    return wall, cpu, proc.stderr


def main() -> None:
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("--runs", type=int, default=3, help="cold runs (default 3)")
    args = ap.parse_args()
    cold, cold_cpu = [], []
    with tempfile.TemporaryDirectory() as keep:
        for i in range(args.runs):
            with tempfile.TemporaryDirectory() as cache:
                wall, cpu, err = run(cache)
                if i == args.runs - 1:
                    os.rename(cache, os.path.join(keep, "cache"))
                    os.mkdir(cache)
            cold.append(wall)
            cold_cpu.append(cpu)
            print(f"cold run {i + 1}: {wall:6.1f} s wall {cpu:6.1f} s cpu   "
                  f"stderr: {err.strip()[:90]!r}", flush=True)
        warm, warm_cpu, err = run(os.path.join(keep, "cache"))
    print(f"warm run  : {warm:6.1f} s wall {warm_cpu:6.1f} s cpu   stderr: {err.strip()[:90]!r}")
    print(f"cold median of {len(cold)}: {statistics.median(cold):.1f} s wall, "
          f"{statistics.median(cold_cpu):.1f} s cpu; warm {warm:.1f} s wall, {warm_cpu:.1f} s cpu")
    print("command: planner " + " ".join(COMMAND[2:]))


if __name__ == "__main__":
    main()
