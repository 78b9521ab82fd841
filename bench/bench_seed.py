"""Time to the first valid plan, coverage and final makespan (not a test).

    python bench/bench_seed.py sts1-10 --seeds 1 2 3            # first plan only
    python bench/bench_seed.py gen10 --full --time-limit 30     # whole runs
    python bench/bench_seed.py ipc --seeds 1 --seeding 0        # the random start

Case sets: ``sts1-10``, ``sts11-20`` (satellite-time-simple), ``gen10``
(generated underwater missions 10 x 30, seeds 1-5), ``gen20`` (20 x 60,
seeds 1-3), ``ipc`` (instances 1-5 of STRIPS, numeric and temporal IPC
domains the tests never use, from ../shared/benchmarks and ../shared/ipc-extra),
or ``DOMAIN PROBLEM`` paths.  ``--seeding F`` sets ``GAConfig.seed_fraction``
(0 = the random start of before).

Without ``--full`` a run stops at its first valid plan (``stop_when_feasible``,
no polish) or at ``--time-limit``; the figures are the seconds from the start of
:func:`planner.ga.evolve` (prepare, initial population, generations) to the
first generation with a valid individual, wall and CPU (the CPU time of the
whole process: on a loaded machine the honest one), and that plan's makespan.  With ``--full`` the
run is the default one (``api.solve``, the given time limit) and the final
plan's makespan (VAL-equivalent validation of the project) is reported too;
generated missions also print their witness plan's makespan.  Grounding and
the one-time kernel compilation are excluded (a warm-up solve runs first).
"""

from __future__ import annotations

import argparse
import os
import statistics
import subprocess
import sys
import time
from pathlib import Path

import numpy as np

ROOT = Path(__file__).resolve().parent.parent
sys.path.insert(0, str(ROOT))

from planner import api  # noqa: E402
from planner.ga import GAConfig, evolve  # noqa: E402
from planner.plans.planfile import read_plan  # noqa: E402

BENCH = Path(os.environ.get("PLANNER_BENCHMARKS", "/work/shared/benchmarks"))
EXTRA = Path(os.environ.get("PLANNER_IPC_EXTRA", "/work/shared/ipc-extra"))
GEN = Path("/tmp/bench_seed_missions")

# domains beyond the pinned instances (STRIPS, numeric, temporal): benchmarks
# folders (instances the regression net does not pin) and ipc-extra variants
IPC = (("blocks", (4, 6, 8)), ("gripper", (2, 4)), ("logistics", (4, 6, 8)),
       ("satellite", (2, 4, 6)), ("satellite-numeric", (3, 5, 7)),
       ("satellite-time", (2, 4, 6)),
       ("ipc-2006/storage-propositional", (2, 4)), ("ipc-2006/tpp-metric-time", (2, 4)),
       ("ipc-2004/psr-small-strips", (2, 4)),
       ("ipc-2004/satellite-complex-time-windows-compiled-strips", (1, 2)))


def _mission(agents: int, tasks: int, seed: int) -> tuple[Path, Path, Path]:
    GEN.mkdir(exist_ok=True)
    p = GEN / f"u{agents}x{tasks}-s{seed}.pddl"
    w = p.with_suffix(".plan")
    if not p.exists():
        subprocess.run([sys.executable, "-m", "planner", "generate", "underwater", "--agents",
                        str(agents), "--tasks", str(tasks), "--seed", str(seed), "-o", str(p),
                        "--witness", str(w)], check=True, cwd=ROOT, capture_output=True)
    return ROOT / "domains" / "underwater.pddl", p, w


def cases(name: str) -> list[tuple[str, Path, Path, Path | None]]:
    sts = BENCH / "satellite-time-simple"
    if name in ("sts1-10", "sts11-20"):
        lo = 1 if name == "sts1-10" else 11
        return [(f"sts-{n}", sts / "domain.pddl", sts / "instances" / f"instance-{n}.pddl", None)
                for n in range(lo, lo + 10)]
    if name in ("gen10", "gen20"):
        a, t, seeds = (10, 30, range(1, 6)) if name == "gen10" else (20, 60, range(1, 4))
        return [(f"u{a}x{t}-s{s}", *_mission(a, t, s)) for s in seeds]
    if name == "ipc":
        out = []
        for v, numbers in IPC:
            d = EXTRA / v if "/" in v else BENCH / v
            for n in numbers:
                dom = d / "domain.pddl"
                if not dom.exists():
                    dom = d / "domains" / f"domain-{n}.pddl"
                prob = d / "instances" / f"instance-{n}.pddl"
                if prob.exists():
                    out.append((f"{v.split('/')[-1]}-{n}", dom, prob, None))
        return out
    raise SystemExit(f"unknown case set {name!r}")


def first_plan(loaded, config: GAConfig, seed: int) -> tuple[float, float, bool, float]:
    """(wall s, cpu s, solved, makespan of that first plan, scheduled and validated)."""
    got: list[tuple[float, float]] = []
    c0 = time.process_time()

    def cb(gen, stats):
        if not got and stats.best_makespan == stats.best_makespan:   # not NaN
            got.append((stats.seconds, time.process_time() - c0))

    out = api.solve(loaded, config.with_(stop_when_feasible=True, polish=False), seed=seed,
                    callback=cb)
    ms = out.validation.makespan if out.solved else float("nan")
    return (*got[0], out.solved, ms) if got else (float("nan"), float("nan"), False, ms)


def full_run(loaded, config: GAConfig, seed: int) -> tuple[float, float, bool, float, float]:
    """(first wall s, first cpu s, solved, makespan, whole wall s)."""
    got: list[tuple[float, float]] = []
    c0 = time.process_time()

    def cb(gen, stats):
        if not got and stats.best_makespan == stats.best_makespan:
            got.append((stats.seconds, time.process_time() - c0))

    t0 = time.perf_counter()
    out = api.solve(loaded, config, seed=seed, callback=cb)
    wall = time.perf_counter() - t0
    first = got[0] if got else (float("nan"), float("nan"))
    ms = out.validation.makespan if out.solved else float("nan")
    return (*first, out.solved, ms, wall)


def med(xs: list[float]) -> float:
    xs = [x for x in xs if x == x]
    return statistics.median(xs) if xs else float("nan")


def main() -> None:
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("cases", nargs="+")
    ap.add_argument("--seeds", type=int, nargs="+", default=[1, 2, 3])
    ap.add_argument("--time-limit", type=float, default=30.0)
    ap.add_argument("--seeding", type=float, default=None, help="GAConfig.seed_fraction")
    ap.add_argument("--operators", default="informed")
    ap.add_argument("--full", action="store_true")
    args = ap.parse_args()
    if len(args.cases) == 2 and Path(args.cases[0]).exists():
        todo = [(Path(args.cases[1]).stem, Path(args.cases[0]), Path(args.cases[1]), None)]
    else:
        todo = [c for name in args.cases for c in cases(name)]
    fields: dict = {"time_limit": args.time_limit, "operators": args.operators}
    if args.seeding is not None:
        fields["seed_fraction"] = args.seeding
    config = GAConfig(**fields)
    warm = api.load(BENCH / "satellite-time-simple" / "domain.pddl",
                    BENCH / "satellite-time-simple" / "instances" / "instance-1.pddl")
    api.solve(warm, GAConfig(generations=2), seed=0)   # compile once, untimed
    firsts, solved, total = [], 0, 0
    print(f"config: {fields}  seeds {args.seeds}  {'full' if args.full else 'first plan'}")
    for key, dom, prob, witness in todo:
        try:
            loaded = api.load(dom, prob)
        except Exception as exc:   # noqa: BLE001 - a benchmark that does not load is reported
            print(f"{key:34s} does not load: {type(exc).__name__}", flush=True)
            continue
        wit = ""
        if witness is not None:
            wit = f"  witness {loaded.validate(read_plan(witness)).makespan:.1f}"
        rows = []
        for s in args.seeds:
            try:
                rows.append(full_run(loaded, config, s) if args.full
                            else first_plan(loaded, config, s))
            except Exception as exc:   # noqa: BLE001
                print(f"{key:34s} seed {s}: {type(exc).__name__}: {exc}", flush=True)
        total += len(rows)
        solved += sum(r[2] for r in rows)
        fw = [r[0] for r in rows]
        firsts.extend(fw)
        line = (f"{key:34s} A={loaded.task.num_actions:6d} solved {sum(r[2] for r in rows)}/"
                f"{len(rows)}  first wall {' '.join(f'{x:6.2f}' for x in fw)}  "
                f"med {med(fw):6.2f}  cpu med {med([r[1] for r in rows]):6.2f}")
        line += (f"  makespan {' '.join(f'{r[3]:.1f}' for r in rows)} med "
                 f"{med([r[3] for r in rows]):.1f}")
        if args.full:
            line += f"  wall med {med([r[4] for r in rows]):.1f}"
        print(line + wit, flush=True)
    print(f"TOTAL solved {solved}/{total}; median first-plan wall {med(firsts):.2f} s "
          f"(unsolved excluded)")


if __name__ == "__main__":
    main()
