"""Depots-like instances for bench/bench_ipc.py (issue 24, interacting goals).

    python bench/bench_depots.py OUT [--seed 0] [--forms strips,time,numeric]
    python bench/bench_ipc.py OUT/strips --instances 1-10 --time-limit 10 --no-lpg

Writes ``OUT/FORM/domain.pddl`` and ``OUT/FORM/instances/instance-N.pddl``
(N = 1-10, the sizes of ``planner.experiments.depots.IPC_LIKE``, problem
seed ``seed * 100 + N``) for each form, the layout bench_ipc.py reads, and
the witness plans beside them (``instance-N.plan``).
"""

from __future__ import annotations

import argparse
import sys
from pathlib import Path

import numpy as np

from planner.experiments import depots as d

ROOT = Path(__file__).resolve().parent.parent
sys.path.insert(0, str(Path(__file__).resolve().parent))
from generated import write_instances  # noqa: E402  (bench/generated.py, beside this script)

COUNTS = ("depots", "distributors", "trucks", "pallets", "hoists", "crates")


def write(out: Path, seed: int, forms: list[str]) -> None:
    """The three folders (see the module's docstring)."""
    for form in forms:
        def make(n: int, size: tuple, s: int, rng: np.random.Generator,
                 form: str = form) -> tuple[str, str]:
            problem = d.random_depots(**dict(zip(COUNTS, size)), form=form, seed=s, rng=rng,
                                      name=f"depots-{form}-{n}")
            return d.depots_pddl(problem), d.witness_plan(problem)

        write_instances(out / form, ROOT / "domains" / d.DOMAIN_FILES[form], d.IPC_LIKE, make,
                        seed)


def main() -> int:
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("out")
    ap.add_argument("--seed", type=int, default=0)
    ap.add_argument("--forms", default="strips,time,numeric")
    args = ap.parse_args()
    write(Path(args.out), args.seed, args.forms.split(","))
    print(f"{args.out}: {args.forms} x 10 instances", file=sys.stderr)
    return 0


if __name__ == "__main__":
    sys.exit(main())
