"""Does the time given help?  Runs with and without a time limit (not a test).

    python bench/bench_continue.py DOMAIN PROBLEM [DOMAIN PROBLEM ...] [--seeds 1]
                                   [--limit 60] [--set FIELD=VALUE ...] [--limited-only]

For each instance and seed: the run without a time limit (its generations
are the bound) and the run with ``--limit`` seconds (the search goes on past
the generations: GAConfig.extend).  The limit is counted in CPU seconds of
this process (``evolve(clock=time.process_time)``), so that a loaded, shared
machine gives the same search as a quiet one.  Prints per run: valid plan,
makespan (the scheduled, validated plan's), generations, the generation of
the first valid plan, CPU seconds.
"""

from __future__ import annotations

import argparse
import sys
import time
from pathlib import Path

import numpy as np

ROOT = Path(__file__).resolve().parent.parent
sys.path.insert(0, str(ROOT))

from planner import api  # noqa: E402
from planner.ga import GAConfig, evolve  # noqa: E402
from planner.plans.schedule import schedule  # noqa: E402


def _value(text: str):
    for conv in (int, float):
        try:
            return conv(text)
        except ValueError:
            pass
    return {"true": True, "false": False, "none": None}.get(text.lower(), text)


def run(loaded, config: GAConfig, seed: int) -> str:
    cpu = time.process_time()
    res = evolve(loaded.task, config, rng=np.random.default_rng(seed), clock=time.process_time)
    cpu = time.process_time() - cpu
    plan = schedule(res.task, res.actions, res.step_agents, epsilon=config.epsilon)
    verdict = loaded.validate(plan)
    first = next((h.generation for h in res.history if h.feasible), None)
    ms = f"{verdict.makespan:.2f}" if verdict.valid else "-"
    return (f"valid {verdict.valid!s:5}  makespan {ms:>9}  generations {res.generations:5d}  "
            f"first plan at {first if first is not None else '-'!s:>5}  "
            f"stop {res.stop_reason:14}  cpu {cpu:6.1f} s")


def main() -> None:
    ap = argparse.ArgumentParser()
    ap.add_argument("files", nargs="+", help="DOMAIN PROBLEM pairs")
    ap.add_argument("--seeds", type=int, default=1)
    ap.add_argument("--limit", type=float, default=60.0)
    ap.add_argument("--set", action="append", default=[], metavar="FIELD=VALUE")
    ap.add_argument("--limited-only", action="store_true", help="skip the run without a limit")
    a = ap.parse_args()
    changes = {k: _value(v) for k, v in (item.split("=", 1) for item in a.set)}
    pairs = list(zip(a.files[::2], a.files[1::2]))
    for domain, problem in pairs:
        loaded = api.load(domain, problem)
        for seed in range(a.seeds):
            base = GAConfig(**changes)
            print(f"{Path(problem).parent.parent.name}/{Path(problem).stem} seed {seed}", flush=True)
            if not a.limited_only:
                print(f"  no limit     {run(loaded, base, seed)}", flush=True)
            print(f"  limit {a.limit:4.0f} s  {run(loaded, base.with_(time_limit=a.limit), seed)}",
                  flush=True)


if __name__ == "__main__":
    main()
