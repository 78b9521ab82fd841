"""The constructor's speed and output (not a test).

    python bench/bench_construct.py              # every case, median of 3
    python bench/bench_construct.py --runs 5 sts20

For each case, the CPU seconds of :func:`planner.ga.heuristics.construct.constructed`
(``--rows`` rows, seed 0; the median of ``--runs``), and a digest of the rows
it returns: a change that should leave the construction as it was (a rule
moved, a module split) shows the same digests before and after.  Grounding,
``prepare`` and a first untimed call (numba's compile or cache load) are
excluded.

Cases: satellite-time-simple 12 and 20 (temporal, STRIPS conditions), the
underwater case study (numeric batteries), satellite-numeric 5, settlers 2
(numeric goals: the producers) and two PDDL 2.2 tasks whose construction
falls back to the best-first search (psr-small 2, promela 1).
"""

from __future__ import annotations

import argparse
import hashlib
import os
import statistics
import sys
import time
from pathlib import Path

import numpy as np

ROOT = Path(__file__).resolve().parent.parent
sys.path.insert(0, str(ROOT))

from planner.ga import GAConfig  # noqa: E402
from planner.ga.heuristics.construct import constructed  # noqa: E402
from planner.ga.sim.fitness import prepare  # noqa: E402
from planner.grounding import ground  # noqa: E402
from planner.pddl import load  # noqa: E402

BENCH = Path(os.environ.get("PLANNER_BENCHMARKS", "/work/shared/benchmarks"))
EXTRA = Path(os.environ.get("PLANNER_IPC_EXTRA", "/work/shared/ipc-extra"))


def _bench(domain: str, n: int) -> tuple[Path, Path]:
    return BENCH / domain / "domain.pddl", BENCH / domain / "instances" / f"instance-{n}.pddl"


def _extra(variant: str, n: int) -> tuple[Path, Path]:
    d = EXTRA / variant / "domain.pddl"
    if not d.is_file():
        d = EXTRA / variant / "domains" / f"domain-{n}.pddl"
    return d, EXTRA / variant / "instances" / f"instance-{n}.pddl"


CASES = {
    "sts12": _bench("satellite-time-simple", 12),
    "sts20": _bench("satellite-time-simple", 20),
    "case-study": (ROOT / "domains" / "underwater.pddl",
                   ROOT / "problems" / "underwater" / "case-study.pddl"),
    "satnum5": _bench("satellite-numeric", 5),
    "settlers2": _extra("ipc-2002/settlers-numeric-automatic", 2),
    "psr2": _extra("ipc-2004/psr-small-strips", 2),
    "promela1": _extra("ipc-2004/promela-optical-telegraph-derived-predicates-strips", 1),
}


def _run(name: str, rows: int, runs: int) -> tuple[float, str]:
    d, p = CASES[name]
    task = ground(*load(d, p))
    model = prepare(task, GAConfig())
    ext = model.task if model.ext is not None else None

    def once() -> list[np.ndarray]:
        return constructed(model.compiled, model.encoding, model.task.goal[0].pos, rows,
                           rng=np.random.default_rng(0), task=ext, snap=model.task,
                           eps=model.eps)

    once()
    times, digest = [], ""
    for _ in range(runs):
        t0 = time.process_time()
        out = once()
        times.append(time.process_time() - t0)
        h = hashlib.sha256()
        for r in out:
            h.update(np.asarray(r, dtype=np.int32).tobytes() + b"|")
        digest = h.hexdigest()[:12]
    return statistics.median(times), digest


def main() -> None:
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("cases", nargs="*", metavar="CASE", help=", ".join(CASES))
    ap.add_argument("--rows", type=int, default=4)
    ap.add_argument("--runs", type=int, default=3)
    args = ap.parse_args()
    unknown = sorted(set(args.cases) - set(CASES))
    if unknown:
        ap.error(f"unknown case {unknown[0]!r} (cases: {', '.join(CASES)})")
    for name in args.cases or list(CASES):
        if not all(f.is_file() for f in CASES[name]):
            print(f"{name:12s} skipped (files not found)")
            continue
        cpu, digest = _run(name, args.rows, args.runs)
        print(f"{name:12s} {cpu:8.3f} s CPU  rows {digest}", flush=True)


if __name__ == "__main__":
    main()
