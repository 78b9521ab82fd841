"""The case study at the paper's setting, whole process (issue 10, item 5).

    python bench/bench_case_study.py [--seeds 1-5] [--threads N] [--repeat R]

Runs ``planner solve domains/underwater.pddl problems/underwater/case-study.pddl
--population 200 --generations 500 --seed S --json`` as a user does, one
process at a time, and prints per run the wall time from the process's
start to its exit, its CPU time (all threads), the makespan and the time of
the first valid plan; then the medians and whether the target (at most 2 s
whole process, median over the seeds) is met.  ``--threads`` passes
``--threads N`` (default: the planner's own, the usable cores).  One
discarded run first, so that no measured run loads a cold numba cache.
Quote it from a quiet machine: on a loaded one the wall time says how busy
the machine was.
"""

from __future__ import annotations

import argparse
import json
import os
import statistics
import subprocess
import sys
import time
from pathlib import Path

ROOT = Path(__file__).resolve().parent.parent
sys.path.insert(0, str(ROOT))

from bench.measure import parse_range  # noqa: E402

TARGET_S = 2.0


def run(seed: int, threads: int | None) -> dict:
    """One whole ``planner solve`` of the case study: wall, CPU, answer."""
    cmd = [sys.executable, "-m", "planner", "solve", "domains/underwater.pddl",
           "problems/underwater/case-study.pddl", "--population", "200", "--generations",
           "500", "--seed", str(seed), "--json"]
    if threads is not None:
        cmd += ["--threads", str(threads)]
    env = dict(os.environ, PYTHONPATH=str(ROOT))
    t0 = time.perf_counter()
    proc = subprocess.Popen(cmd, cwd=ROOT, env=env, stdout=subprocess.PIPE,
                            stderr=subprocess.DEVNULL, text=True)
    out = proc.stdout.read() if proc.stdout else ""
    _, status, usage = os.wait4(proc.pid, 0)
    wall = time.perf_counter() - t0
    data = json.loads(out) if out.strip() else {}
    return {"seed": seed, "wall_s": round(wall, 3),
            "cpu_s": round(usage.ru_utime + usage.ru_stime, 3),
            "exit": os.waitstatus_to_exitcode(status), "makespan": data.get("makespan"),
            "first_plan_s": data.get("first_plan_seconds"),
            "search_s": data.get("search_seconds")}


def main(argv: list[str] | None = None) -> int:
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("--seeds", default="1-5", help="seeds, e.g. 1-5 (default)")
    ap.add_argument("--threads", type=int, help="--threads N for the planner (default: its own)")
    ap.add_argument("--repeat", type=int, default=1, help="runs per seed (default 1)")
    args = ap.parse_args(argv)
    run(0, args.threads)     # warm the numba cache
    rows = []
    for seed in parse_range(args.seeds):
        for _ in range(args.repeat):
            r = run(seed, args.threads)
            rows.append(r)
            print(f"seed {seed}: wall {r['wall_s']:.2f} s, cpu {r['cpu_s']:.2f} s, "
                  f"makespan {r['makespan']}, first plan {r['first_plan_s']} s, "
                  f"exit {r['exit']}", flush=True)
    wall = statistics.median(r["wall_s"] for r in rows)
    cpu = statistics.median(r["cpu_s"] for r in rows)
    load = os.getloadavg()[0]
    print(f"median wall {wall:.2f} s, median cpu {cpu:.2f} s over {len(rows)} runs "
          f"(load average {load:.1f})")
    ok = wall <= TARGET_S and all(r["exit"] == 0 for r in rows)
    print(f"{'met' if ok else 'NOT met'}: median whole process at most {TARGET_S:g} s, "
          "every run solved")
    return 0


if __name__ == "__main__":
    sys.exit(main())
