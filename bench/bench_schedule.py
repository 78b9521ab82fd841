"""How long :func:`planner.plans.schedule.schedule` takes against the plan
length (issue 10: it runs after every solve, and for every improvement
once the planner reports anytime).

    python bench/bench_schedule.py [--repeat N] [--lengths 16,38,102,186] [--profile]

The plans: the witness plan of generated underwater missions (``planner
generate underwater --agents 10 --tasks 30 --seed 1 --witness``, and 10 x 60
for the lengths above 102), as an action sequence in start order, cut to
the first ``n`` steps; and the same steps with the vehicles' tours
interleaved at random (a seeded shuffle that keeps each vehicle's order,
as a genetic individual orders them).  Each is scheduled ``--repeat`` times
on a loaded task (the first call per task included, so per-task set-up
counts once in the first run); the median wall and CPU seconds are
printed.  ``--profile`` prints a cProfile of the longest case.

Figures, 16 Dec 2026, ``python bench/bench_schedule.py --repeat 3``, on 2
cores shared with five other sessions (CPU time was a third to a seventh of
wall: read the CPU column).  Before: main at 3a46712 (every prefix
re-validated from scratch); after: the incremental ``StepsApply``.  The
schedules are identical (38 generated cases compared, 10 x 60 included).

    plan            order          before wall / cpu  after wall / cpu
    10x30  16 steps start order     1.27 s / 0.37 s    0.14 s / 0.04 s
    10x30  16 steps interleaved     1.59 s / 0.46 s    0.13 s / 0.04 s
    10x30  38 steps start order     5.06 s / 1.49 s    0.35 s / 0.12 s
    10x30  38 steps interleaved     5.61 s / 1.43 s    0.42 s / 0.14 s
    10x30 102 steps start order    28.8 s  / 7.16 s    1.38 s / 0.46 s
    10x30 102 steps interleaved    30.7 s  / 7.81 s    1.89 s / 0.60 s
    10x60 186 steps start order    (not run)           3.13 s / 0.88 s
    10x60 186 steps interleaved    (not run)           6.36 s / 1.57 s
"""

from __future__ import annotations

import argparse
import cProfile
import pstats
import statistics
import sys
import tempfile
import time
from pathlib import Path

import numpy as np

ROOT = Path(__file__).resolve().parents[1]
sys.path.insert(0, str(ROOT))

from planner.api import load  # noqa: E402
from planner.generate import mission_pddl, random_mission, witness_plan  # noqa: E402
from planner.plans.planfile import parse_plan  # noqa: E402
from planner.plans.schedule import schedule  # noqa: E402


def mission(agents: int, tasks: int, seed: int, tmp: Path):
    m = random_mission(agents, tasks, rng=np.random.default_rng(seed), seed=seed)
    prob = tmp / f"uw-{agents}x{tasks}.pddl"
    prob.write_text(mission_pddl(m))
    loaded = load(ROOT / "domains" / "underwater.pddl", prob)
    index = loaded.task.action_index()
    steps = sorted(parse_plan(witness_plan(m)).steps, key=lambda s: s.start)
    seq = [index[(s.name, s.args)][0] for s in steps]
    agent = [s.args[0] for s in steps]
    return loaded.task, seq, agent


def interleave(seq: list[int], agent: list[str], rng: np.random.Generator) -> list[int]:
    """The steps in a random order that keeps each agent's own order."""
    queues: dict[str, list[int]] = {}
    for ai, g in zip(seq, agent):
        queues.setdefault(g, []).append(ai)
    order = rng.permutation([g for g in agent])
    pos = dict.fromkeys(queues, 0)
    out = []
    for g in order:
        out.append(queues[g][pos[g]])
        pos[g] += 1
    return out


def timed(task, seq, repeat: int) -> tuple[float, float, int]:
    walls, cpus = [], []
    for _ in range(repeat):
        w, c = time.perf_counter(), time.process_time()
        plan = schedule(task, seq)
        walls.append(time.perf_counter() - w)
        cpus.append(time.process_time() - c)
    return statistics.median(walls), statistics.median(cpus), len(plan.steps)


def main(argv: list[str] | None = None) -> int:
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("--repeat", type=int, default=5)
    ap.add_argument("--lengths", default="16,38,102,186")
    ap.add_argument("--profile", action="store_true")
    args = ap.parse_args(argv)
    lengths = [int(x) for x in args.lengths.split(",")]
    rows = []
    with tempfile.TemporaryDirectory() as d:
        tmp = Path(d)
        cases = {}
        for n in lengths:
            size = (10, 30) if n <= 102 else (10, 60)
            if size not in cases:
                cases[size] = mission(*size, 1, tmp)
            task, seq, agent = cases[size]
            if n > len(seq):
                print(f"skip {n}: the {size[0]}x{size[1]} witness has {len(seq)} steps")
                continue
            cut, ag = seq[:n], agent[:n]
            mixed = interleave(cut, ag, np.random.default_rng(0))
            for kind, s in (("start order", cut), ("interleaved", mixed)):
                wall, cpu, steps = timed(task, s, args.repeat)
                rows.append((f"{size[0]}x{size[1]}", steps, kind, wall, cpu))
                print(f"{rows[-1][0]:7} {steps:5} {kind:12} wall {wall:8.3f} s  cpu {cpu:8.3f} s",
                      flush=True)
        if args.profile and rows:
            size = (10, 30) if lengths[-1] <= 102 else (10, 60)
            task, seq, _ = cases[size]
            prof = cProfile.Profile()
            prof.runcall(schedule, task, seq[:lengths[-1]])
            pstats.Stats(prof).sort_stats("cumulative").print_stats(20)
    return 0


if __name__ == "__main__":
    raise SystemExit(main())
