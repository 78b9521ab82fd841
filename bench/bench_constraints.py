"""What the PDDL 3 post-pass of the fitness costs the search (not a test).

Run: ``python bench/bench_constraints.py [--generations 1000] [--seeds 0,1,2]
[--only storage,trucks]``.  For instance 1 of every IPC-2006 variant with
``:constraints`` in ``$PLANNER_IPC_EXTRA`` (default ``../shared/ipc-extra``)
it runs ``api.solve`` in-process for a number of generations (no time
limit: the same work whatever the load) and measures, in processor time,
the whole solve and the post-pass in it (``fitness._with_constraints``:
the loop over the feasible rows and the trajectories it judges,
:mod:`planner.ga.constrained`).  One row per run: processor seconds, the
post-pass's seconds and share, the feasible rows it looked at and the
trajectories it judged (the others were known by their active genes).
A first short solve per variant loads the compiled kernels, untimed.
"""

from __future__ import annotations

import argparse
import os
import statistics
import sys
import time
from pathlib import Path

ROOT = Path(__file__).resolve().parent.parent
EXTRA = Path(os.environ.get("PLANNER_IPC_EXTRA", ROOT.parent / "shared" / "ipc-extra"))
sys.path.insert(0, str(ROOT))

import numpy as np  # noqa: E402

from planner import api  # noqa: E402
from planner.ga import GAConfig, constrained  # noqa: E402
from planner.ga.sim import fitness  # noqa: E402


class Meter:
    """Processor time and counts of the post-pass, wrapped around the
    module functions the fitness calls."""

    def __init__(self) -> None:
        self.seconds = 0.0
        self.rows = 0
        self.judged = 0
        self._pass = fitness._with_constraints
        self._judge = constrained.broken_counts
        fitness._with_constraints = self._timed_pass
        constrained.broken_counts = self._counted_judge

    def reset(self) -> None:
        self.seconds, self.rows, self.judged = 0.0, 0, 0

    def _timed_pass(self, model, pop, fit):
        t = time.process_time()
        try:
            return self._pass(model, pop, fit)
        finally:
            self.seconds += time.process_time() - t
            self.rows += int(np.count_nonzero(fit.feasible))

    def _counted_judge(self, *args, **kwargs):
        self.judged += 1
        return self._judge(*args, **kwargs)


def variants(root: Path) -> list[Path]:
    return sorted(p for p in root.glob("ipc-2006/*") if "constraints" in p.name
                  or p.name.endswith(("-qualitative", "-complex")))


def main() -> int:
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("--generations", type=int, default=1000)
    ap.add_argument("--seeds", default="0,1,2", help="comma-separated seeds (default 0,1,2)")
    ap.add_argument("--only", default="", help="comma-separated parts of variant names")
    args = ap.parse_args()
    only = [o for o in args.only.split(",") if o]
    seeds = [int(x) for x in args.seeds.split(",") if x]
    meter = Meter()
    shares = []
    print(f"{'variant':<42} seed  cpu s  post s  share  rows  judged")
    for folder in variants(EXTRA):
        if only and not any(o in folder.name for o in only):
            continue
        loaded = api.load(folder / "domain.pddl", folder / "instances" / "instance-1.pddl")
        if not constrained.judged(loaded.task):
            continue
        api.solve(loaded, GAConfig(generations=5), seed=0)      # kernels loaded, untimed
        for seed in seeds:
            meter.reset()
            t = time.process_time()
            api.solve(loaded, GAConfig(generations=args.generations), seed=seed)
            total = time.process_time() - t
            share = meter.seconds / total if total else 0.0
            shares.append(share)
            print(f"{folder.name:<42} {seed:>4} {total:>6.2f} {meter.seconds:>7.2f} "
                  f"{share:>6.0%} {meter.rows:>5} {meter.judged:>7}", flush=True)
    if shares:
        print(f"median share of the post-pass: {statistics.median(shares):.0%} "
              f"({len(shares)} runs, {args.generations} generations each)")
    return 0


if __name__ == "__main__":
    raise SystemExit(main())
