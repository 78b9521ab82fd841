"""How long the paper's experiments take here, and how big generated missions get.

    python bench/bench_experiments.py                  # sample 1 run per setting, estimate
    python bench/bench_experiments.py --runs 2         # a larger sample
    python bench/bench_experiments.py --from experiments/population experiments/generations
    python bench/bench_experiments.py --generator      # generated missions: sizes, grounding

The estimate of a full table (30 runs per setting) is the sum over settings
of the mean run time, times 30, divided by the workers: runs are
independent, so the pool keeps every worker busy until the last few runs.
A sample run by this script is stored under a temporary folder.
"""

from __future__ import annotations

import argparse
import os
import sys
import tempfile
import time
from pathlib import Path

import numpy as np

ROOT = Path(__file__).resolve().parent.parent
sys.path.insert(0, str(ROOT))

from planner.experiments import runner, tables  # noqa: E402
from planner.experiments.cli import CASE_STUDY  # noqa: E402


def estimate(results, workers: int, runs: int = runner.RUNS) -> tuple[float, list[str]]:
    """Seconds of a full table from sampled runs, and one line per setting."""
    rows = tables.summarize(results)
    lines = [f"  pop {r.population:>4} gen {r.generations:>5}: {r.seconds:6.1f} s/run "
             f"({r.runs} sampled, {r.feasible} feasible)" for r in rows]
    return sum(r.seconds for r in rows) * runs / workers, lines


def report(name: str, results, workers: int) -> None:
    total, lines = estimate(results, workers)
    print(f"{name}: {len(results)} runs")
    print("\n".join(lines))
    print(f"  full table (30 runs per setting) on {workers} workers: "
          f"{total / 60:.1f} min (issue's target for Table II: 15 min)")


def bench_generator() -> None:
    from planner import api
    from planner.generate import mission_pddl, random_mission

    for agents, tasks in ((5, 6), (10, 30), (20, 60)):
        mission = random_mission(agents, tasks, rng=np.random.default_rng(0))
        with tempfile.TemporaryDirectory() as tmp:
            path = Path(tmp) / "m.pddl"
            path.write_text(mission_pddl(mission))
            t0 = time.perf_counter()
            loaded = api.load(CASE_STUDY[0], path)
            seconds = time.perf_counter() - t0
        t = loaded.task
        print(f"generated {agents}x{tasks}: {len(mission.sites) - 1} sites, {t.num_actions} "
              f"actions, {t.num_facts} facts, {t.num_fluents} fluents; parse+ground "
              f"{seconds:.2f} s")


def main() -> None:
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("--from", dest="folders", nargs="+", help="experiment folders to read")
    ap.add_argument("--runs", type=int, default=1, help="sampled runs per setting")
    ap.add_argument("--workers", type=int, default=os.cpu_count() or 1)
    ap.add_argument("--generator", action="store_true", help="only the generator figures")
    args = ap.parse_args()
    if args.generator:
        bench_generator()
        return
    if args.folders:
        for folder in args.folders:
            report(Path(folder).name, list(runner.read_runs(folder).values()), args.workers)
        return
    job = runner.Job.from_files(*CASE_STUDY)
    for exp in (runner.population_experiment(runs=args.runs),
                runner.generations_experiment(runs=args.runs)):
        with tempfile.TemporaryDirectory() as tmp:
            t0 = time.perf_counter()
            outcome = runner.run_experiment(exp, job, tmp, workers=args.workers)
            wall = time.perf_counter() - t0
        report(f"{exp.name} (sample, {wall:.0f} s wall)", list(outcome.results), args.workers)


if __name__ == "__main__":
    main()
