"""The memory estimate of ``planner.ga.memory`` against the measured peak.

    python bench/bench_memory.py [--populations 20000 100000] [--generations 3]

For each population, a fresh process loads the case study, warms the
compiled kernel with a tiny run, then runs ``evolve`` at that population;
the peak RSS it adds (``ru_maxrss`` after minus before) is printed beside
the estimate that ``planner solve`` checks before it starts.
"""

from __future__ import annotations

import argparse
import json
import subprocess
import sys
from pathlib import Path

ROOT = Path(__file__).resolve().parent.parent
CASE_STUDY = (ROOT / "domains" / "underwater.pddl",
              ROOT / "problems" / "underwater" / "case-study.pddl")

CHILD = """
import json, resource, sys
import numpy as np
from planner import api
from planner.ga import GAConfig, evolve
from planner.ga.memory import estimate_bytes, initial_width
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


def main() -> None:
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("--populations", type=int, nargs="+", default=[20000, 100000])
    ap.add_argument("--generations", type=int, default=3)
    args = ap.parse_args()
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
