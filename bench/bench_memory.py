"""The memory estimate of ``planner.ga.search.memory`` against the measured peak,
and the peak memory of grounding generated missions.

    python bench/bench_memory.py [--populations 20000 100000] [--generations 3]
    python bench/bench_memory.py --ground-only [--sizes 10x30 20x60 40x120] [--tracemalloc]
    python bench/bench_memory.py --solve 40x120 [--time-limit 60]

For each population, a fresh process loads the case study, warms the
compiled kernel with a tiny run, then runs ``evolve`` at that population;
the peak RSS it adds (``ru_maxrss`` after minus before) is printed beside
the estimate that ``planner solve`` checks before it starts.

``--ground-only``: per size (AUVs x tasks, ``planner generate underwater
--seed 1``), a fresh process parses and grounds the mission; printed are its
peak RSS, the RSS left after loading, CPU time, and with ``--tracemalloc``
the Python heap's peak and what is still held (tracing slows it ~3x).
``--solve``: the whole ``planner solve`` as a child process, its peak RSS
and CPU time (user + sys).
"""

from __future__ import annotations

import argparse
import json
import os
import resource
import subprocess
import sys
import tempfile
import time
from pathlib import Path

ROOT = Path(__file__).resolve().parent.parent
CASE_STUDY = (ROOT / "domains" / "underwater.pddl",
              ROOT / "problems" / "underwater" / "case-study.pddl")

CHILD = """
import json, resource, sys
import numpy as np
from planner import api
from planner.ga import GAConfig, evolve
from planner.ga.search.memory import estimate_bytes, initial_width
population, generations = int(sys.argv[1]), int(sys.argv[2])
loaded = api.load(sys.argv[3], sys.argv[4])
evolve(loaded.task, GAConfig(population=10, generations=1), rng=np.random.default_rng(0))
before = resource.getrusage(resource.RUSAGE_SELF).ru_maxrss * 1024
config = GAConfig(population=population, generations=generations)
width, agents = initial_width(loaded.task, config)
evolve(loaded.task, config, rng=np.random.default_rng(0))
after = resource.getrusage(resource.RUSAGE_SELF).ru_maxrss * 1024
print(json.dumps({"estimate": estimate_bytes(population, width, loaded.task.num_facts, agents),
                  "measured": after - before, "width": width}))
"""


GROUND_CHILD = """
import json, resource, sys, time, tracemalloc
from planner import api
traced = sys.argv[3] == "1"
if traced:
    tracemalloc.start()
cpu = time.process_time()
loaded = api.load(sys.argv[1], sys.argv[2])
cpu = time.process_time() - cpu
rss = int(open("/proc/self/statm").read().split()[1]) * resource.getpagesize()
out = {"actions": len(loaded.task.actions), "facts": loaded.task.num_facts, "cpu": cpu,
       "maxrss": resource.getrusage(resource.RUSAGE_SELF).ru_maxrss * 1024, "rss": rss}
if traced:
    out["held"], out["peak"] = tracemalloc.get_traced_memory()
print(json.dumps(out))
"""

MB = 2 ** 20


def _mission(size: str, folder: Path) -> Path:
    """The generated underwater mission of ``size`` ("40x120"), seed 1."""
    agents, tasks = size.split("x")
    path = folder / f"underwater-{size}.pddl"
    subprocess.run([sys.executable, "-m", "planner", "generate", "underwater", "--agents",
                    agents, "--tasks", tasks, "--seed", "1", "-o", str(path)],
                   check=True, cwd=ROOT, capture_output=True)
    return path


def ground_only(sizes: list[str], traced: bool) -> None:
    with tempfile.TemporaryDirectory() as tmp:
        for size in sizes:
            problem = _mission(size, Path(tmp))
            out = subprocess.run([sys.executable, "-c", GROUND_CHILD, str(CASE_STUDY[0]),
                                  str(problem), "1" if traced else "0"],
                                 capture_output=True, text=True, check=True, cwd=ROOT)
            r = json.loads(out.stdout.strip().splitlines()[-1])
            line = (f"{size}: {r['actions']} actions, {r['facts']} facts; parse+ground "
                    f"peak RSS {r['maxrss'] / MB:.0f} MB, RSS after {r['rss'] / MB:.0f} MB, "
                    f"CPU {r['cpu']:.1f} s")
            if traced:
                line += f"; tracemalloc peak {r['peak'] / MB:.0f} MB, held {r['held'] / MB:.0f} MB"
            print(line, flush=True)


def solve(size: str, time_limit: float) -> None:
    with tempfile.TemporaryDirectory() as tmp:
        problem = _mission(size, Path(tmp))
        before = resource.getrusage(resource.RUSAGE_CHILDREN)
        wall = time.perf_counter()
        proc = subprocess.run([sys.executable, "-m", "planner", "solve", str(CASE_STUDY[0]),
                               str(problem), "--time-limit", str(time_limit),
                               "-o", os.path.join(tmp, "plan.txt")],
                              capture_output=True, text=True, cwd=ROOT)
        wall = time.perf_counter() - wall
        after = resource.getrusage(resource.RUSAGE_CHILDREN)
        cpu = (after.ru_utime + after.ru_stime) - (before.ru_utime + before.ru_stime)
        print(f"solve {size} --time-limit {time_limit:g}: exit {proc.returncode}, peak RSS "
              f"{after.ru_maxrss / 1024:.0f} MB, CPU {cpu:.1f} s, wall {wall:.1f} s")
        if proc.returncode:
            print((proc.stdout + proc.stderr).strip()[-2000:])


def main() -> None:
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("--populations", type=int, nargs="+", default=[20000, 100000])
    ap.add_argument("--generations", type=int, default=3)
    ap.add_argument("--ground-only", action="store_true",
                    help="peak memory of parse + ground of generated missions")
    ap.add_argument("--sizes", nargs="+", default=["10x30", "20x60", "40x120"])
    ap.add_argument("--tracemalloc", action="store_true")
    ap.add_argument("--solve", metavar="SIZE", help="peak RSS of a whole planner solve")
    ap.add_argument("--time-limit", type=float, default=60)
    args = ap.parse_args()
    if args.ground_only:
        ground_only(args.sizes, args.tracemalloc)
        return
    if args.solve:
        solve(args.solve, args.time_limit)
        return
    for p in args.populations:
        out = subprocess.run([sys.executable, "-c", CHILD, str(p), str(args.generations),
                              *map(str, CASE_STUDY)], capture_output=True, text=True,
                             check=True, cwd=ROOT)
        r = json.loads(out.stdout.strip().splitlines()[-1])
        print(f"population {p}: width {r['width']}, estimate {r['estimate'] / 2**20:.0f} MB, "
              f"measured peak {r['measured'] / 2**20:.0f} MB "
              f"(estimate / measured {r['estimate'] / max(r['measured'], 1):.2f})")


if __name__ == "__main__":
    main()
