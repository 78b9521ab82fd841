"""Which plan a run with a ``:metric`` answers with, measured (not a test).

    python bench/bench_metric_answer.py                      # seeds 0-3, --time-limit 10
    python bench/bench_metric_answer.py --seeds 1 --time-limit 5
    python bench/bench_metric_answer.py --root /tmp/old-checkout   # another version's planner

``planner solve --json -o FILE`` on umts-temporal 1-3 (IPC 2004, in
../shared/ipc-extra) and satellite-time-simple 1-3 (../shared/benchmarks),
both ``(:metric minimize (total-time))``, one process per run: the metric of
the plan written (the answer), the metrics of the valid plans the run
reported (``improvements``, in order) and whether the answer is the least
of them.  Issue 21: the answer had been the search's last plan, cheaper by
the fitness and longer (umts-temporal 2, seed 3: 558.07 -> 610.08 -> 662.09
-> 714.1, 714.1 written).  ``--root``: run ``python -m planner`` from that
folder (a checkout of another commit), to compare versions.
"""

from __future__ import annotations

import argparse
import json
import subprocess
import sys
import tempfile
from pathlib import Path

ROOT = Path(__file__).resolve().parent.parent
SHARED = ROOT.parent / "shared"
TASKS = ([(f"umts-{n}", SHARED / "ipc-extra/ipc-2004/umts-temporal-strips",
           f"instance-{n}.pddl") for n in (1, 2, 3)]
         + [(f"satellite-time-simple-{n}", SHARED / "benchmarks/satellite-time-simple",
             f"instance-{n}.pddl") for n in (1, 2, 3)])


def run(root: Path, folder: Path, instance: str, seed: int, limit: float) -> dict:
    """One ``planner solve --json`` run; its JSON answer."""
    with tempfile.TemporaryDirectory() as tmp:
        proc = subprocess.run(
            [sys.executable, "-m", "planner", "solve", str(folder / "domain.pddl"),
             str(folder / "instances" / instance), "--seed", str(seed), "--time-limit",
             str(limit), "--json", "--quiet", "-o", str(Path(tmp) / "plan")],
            capture_output=True, text=True, cwd=root)
    return json.loads(proc.stdout)


def main(argv: list[str] | None = None) -> None:
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("--seeds", type=int, nargs="+", default=[0, 1, 2, 3])
    ap.add_argument("--time-limit", type=float, default=10.0)
    ap.add_argument("--root", type=Path, default=ROOT)
    args = ap.parse_args(argv)
    print(f"{'task':<26}{'seed':>5}{'written':>10}  best?  improvements (metric)")
    for name, folder, instance in TASKS:
        if not (folder / "instances" / instance).is_file():
            print(f"{name:<26}  (not found under {folder})")
            continue
        for seed in args.seeds:
            d = run(args.root, folder, instance, seed, args.time_limit)
            seen = [round(r["metric"], 2) for r in d["improvements"]]
            written = round(d["metric"], 2) if d["metric"] is not None else None
            best = written is not None and seen and written <= min(seen)
            print(f"{name:<26}{seed:>5}{written!s:>10}  {'yes' if best else 'NO ':<5}  "
                  f"{' -> '.join(map(str, seen))}", flush=True)


if __name__ == "__main__":
    main()
