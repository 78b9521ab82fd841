"""A folder of generated instances in the layout bench_ipc.py and
bench_goals.py read: the shared part of ``bench_depots.py`` and
``bench_rovers.py``.

``DEST/domain.pddl`` (a copy of the domain file), and for N = 1-10 (one
per size) ``DEST/instances/instance-N.pddl`` with its witness plan
``instance-N.plan`` beside it; instance N of set ``seed`` is drawn from
``numpy.random.default_rng(seed * 100 + N)``, so a set is the same on
every machine and no two instances share a stream.
"""

from __future__ import annotations

import shutil
from pathlib import Path
from typing import Callable, Sequence

import numpy as np


def write_instances(dest: Path, domain: Path, sizes: Sequence,
                    make: Callable[[int, tuple, int, np.random.Generator], tuple[str, str]],
                    seed: int) -> None:
    """The folder of the module docstring; ``make(n, size, s, rng)`` gives
    instance ``n``'s (problem text, witness plan text) for its size and
    problem seed ``s``."""
    folder = dest / "instances"
    folder.mkdir(parents=True, exist_ok=True)
    shutil.copy(domain, dest / "domain.pddl")
    for n, size in enumerate(sizes, 1):
        s = seed * 100 + n
        problem, plan = make(n, size, s, np.random.default_rng(s))
        (folder / f"instance-{n}.pddl").write_text(problem)
        (folder / f"instance-{n}.plan").write_text(plan)
