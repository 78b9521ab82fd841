"""Rovers-like numeric instances for bench/bench_goals.py (issue 24, energy
built up over several recharges).

    python bench/bench_rovers.py OUT [--seed 0]
    python bench/bench_goals.py OUT --forms rovers --cpu 10 --seed 1

Writes ``OUT/rovers/domain.pddl`` (``domains/rovers-like.pddl``) and
``OUT/rovers/instances/instance-N.pddl`` (N = 1-10, the sizes of
``planner.experiments.rovers.IPC_LIKE``, problem seed ``seed * 100 + N``),
the witness plans beside them (``instance-N.plan``).
"""

from __future__ import annotations

import argparse
import sys
from pathlib import Path

import numpy as np

from planner.experiments import rovers as rv

ROOT = Path(__file__).resolve().parent.parent
sys.path.insert(0, str(Path(__file__).resolve().parent))
from generated import write_instances  # noqa: E402  (bench/generated.py, beside this script)

COUNTS = ("rovers", "waypoints", "cameras", "objectives")


def write(out: Path, seed: int) -> None:
    """The folder (see the module's docstring)."""
    def make(n: int, size: tuple, s: int, rng: np.random.Generator) -> tuple[str, str]:
        problem = rv.random_rovers(**dict(zip(COUNTS, size)), seed=s, rng=rng,
                                   name=f"rovers-{n}")
        return rv.rovers_pddl(problem), rv.witness_plan(problem)

    write_instances(out / "rovers", ROOT / "domains" / "rovers-like.pddl", rv.IPC_LIKE, make,
                    seed)


def main() -> int:
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("out")
    ap.add_argument("--seed", type=int, default=0)
    args = ap.parse_args()
    write(Path(args.out), args.seed)
    print(f"{args.out}/rovers: 10 instances", file=sys.stderr)
    return 0


if __name__ == "__main__":
    sys.exit(main())
