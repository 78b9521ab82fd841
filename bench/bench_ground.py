"""Parse + ground speed on the two largest STRIPS benchmarks of the brief.

Run: ``python bench/bench_ground.py [runs]``.  Prints, per instance, the
median seconds of parsing, grounding and both, over ``runs`` runs (default
5), and the size of the grounded task.
"""

from __future__ import annotations

import statistics
import sys
import time
from pathlib import Path

from planner.grounding import ground
from planner.pddl import load

BENCHMARKS = Path(__file__).resolve().parent.parent.parent / "shared" / "benchmarks"
CASES = [("satellite", 20), ("logistics", 20)]


def main(runs: int = 5) -> None:
    for domain, n in CASES:
        d = BENCHMARKS / domain / "domain.pddl"
        p = BENCHMARKS / domain / "instances" / f"instance-{n}.pddl"
        parse_t, ground_t = [], []
        for _ in range(runs):
            t0 = time.perf_counter()
            dom, prob = load(d, p)
            t1 = time.perf_counter()
            task = ground(dom, prob)
            t2 = time.perf_counter()
            parse_t.append(t1 - t0)
            ground_t.append(t2 - t1)
        total = [a + b for a, b in zip(parse_t, ground_t)]
        print(f"{domain} instance-{n}: parse {statistics.median(parse_t):.3f} s, "
              f"ground {statistics.median(ground_t):.3f} s, "
              f"parse+ground {statistics.median(total):.3f} s (median of {runs}); "
              f"objects {len(task.objects)}, facts {task.num_facts}, "
              f"fluents {task.num_fluents}, actions {task.num_actions}")


if __name__ == "__main__":
    main(int(sys.argv[1]) if len(sys.argv) > 1 else 5)
