"""The polish's speed on fixed starts (not a test).

    python bench/bench_polish.py                 # both cases, median of 3
    python bench/bench_polish.py --runs 5 sts12

For each case, three starts (the best of ``evolve`` with 20 generations x
60 and no polish, seeds 1-3) are each polished once as the final polish of
the best individual (``local.STRUCTURAL``, ``local.LONG``) and three times as
a memetic polish (``local.STANDARD``, ``local.SHORT``), all on one model: the
CPU seconds of those 12 polishes (median of ``--runs``, a fresh model each,
as a run's, after one untimed polish that compiles the kernels) and the
final polishes' costs (a change that should leave the polish as it was
shows the same costs).
"""

from __future__ import annotations

import argparse
import statistics
import sys
import time
from pathlib import Path

import numpy as np

ROOT = Path(__file__).resolve().parent.parent
sys.path.insert(0, str(ROOT))

from planner.ga import GAConfig, evolve  # noqa: E402
from planner.ga.search import local  # noqa: E402
from planner.ga.sim.fitness import prepare  # noqa: E402
from planner.grounding import ground  # noqa: E402
from planner.pddl import load  # noqa: E402

BENCH = ROOT.parent / "shared" / "benchmarks"
CASES = {
    "case-study": (ROOT / "domains" / "underwater.pddl",
                   ROOT / "problems" / "underwater" / "case-study.pddl"),
    "sts12": (BENCH / "satellite-time-simple" / "domain.pddl",
              BENCH / "satellite-time-simple" / "instances" / "instance-12.pddl"),
}


def _run(name: str, runs: int) -> tuple[float, list[float]]:
    task = ground(*load(*CASES[name]))
    starts = [evolve(task, GAConfig(generations=20, population=60, polish=False),
                     rng=np.random.default_rng(s)) for s in (1, 2, 3)]
    searched = starts[0].task
    local.polish(prepare(searched, GAConfig()), starts[0].chromosome)
    times, costs = [], []
    for _ in range(runs):
        model = prepare(searched, GAConfig())
        t0 = time.process_time()
        costs = []
        for res in starts:
            _, fy, _ = local.polish(model, res.chromosome, moves=local.STRUCTURAL,
                                    budget=local.LONG, rng=np.random.default_rng(0))
            costs.append(round(float(fy.cost[0]), 6))
            for _ in range(3):
                local.polish(model, res.chromosome, rng=np.random.default_rng(0))
        times.append(time.process_time() - t0)
    return statistics.median(times), costs


def main() -> None:
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("cases", nargs="*", metavar="CASE", help=", ".join(CASES))
    ap.add_argument("--runs", type=int, default=3)
    args = ap.parse_args()
    unknown = sorted(set(args.cases) - set(CASES))
    if unknown:
        ap.error(f"unknown case {unknown[0]!r} (cases: {', '.join(CASES)})")
    for name in args.cases or list(CASES):
        if not all(f.is_file() for f in CASES[name]):
            print(f"{name:12s} skipped (files not found)")
            continue
        cpu, costs = _run(name, args.runs)
        print(f"{name:12s} {cpu:7.2f} s CPU  final polishes' costs {costs}", flush=True)


if __name__ == "__main__":
    main()
