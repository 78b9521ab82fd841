"""Parse + ground speed on the largest benchmarks and on a depots-like domain.

Run: ``python bench/bench_ground.py [runs]``.  Prints, per case, the median
seconds of parsing, grounding and both, over ``runs`` runs (default 5), and
the size of the grounded task.  The grounding's CPU time is printed too: on
a shared machine the wall-clock time also counts the other processes.

Cases:

* satellite and logistics instance 20 of the shared benchmarks (skipped
  when the folder is absent);
* ``depots-like P/H/S/T/C``: a depots domain generated here, with P places,
  H hoists, S pallets, T trucks and C crates.  Its schemas join several
  dynamic atoms (``(at ?x ?p) (at ?y ?p) (on ?y ?z)``), so a grounder that
  prunes only on static predicates builds every typed binding (600,000 for
  lift alone at 20/30/30/6/20, the size of IPC 2002 depots instance 1),
  while reachability-driven grounding builds the 52,540 that can fire;
* the IPC 2002 depots numeric instance 1 itself, when
  ``$PLANNER_IPC/2002-depots-numeric-hand-coded`` (default ``/tmp/ipc``)
  holds it; skipped with a message otherwise.
"""

from __future__ import annotations

import os
import statistics
import sys
import time
from pathlib import Path

from planner.grounding import ground
from planner.pddl import load
from planner.pddl.parser import parse_domain, parse_problem

ROOT = Path(__file__).resolve().parent.parent
BENCHMARKS = ROOT.parent / "shared" / "benchmarks"
IPC = Path(os.environ.get("PLANNER_IPC", "/tmp/ipc")) / "2002-depots-numeric-hand-coded"
CASES = [("satellite", 20), ("logistics", 20)]
DEPOTS_SIZES = [(4, 4, 4, 4, 15), (20, 30, 30, 6, 20)]

DEPOTS_DOMAIN = (ROOT / "domains" / "depots-like.pddl").read_text()


def depots_problem(places: int, hoists: int, pallets: int, trucks: int, crates: int) -> str:
    """A depots-like problem: hoist, pallet and truck ``i`` at place ``i mod
    places``, crate ``c`` stacked on the pile of pallet ``c mod pallets``."""
    init = ["(= (fuel-cost) 0)"]
    for i in range(hoists):
        init += [f"(at hoist{i} place{i % places})", f"(available hoist{i})"]
    for t in range(trucks):
        init += [f"(at truck{t} place{t % places})", f"(= (current_load truck{t}) 0)",
                 f"(= (load_limit truck{t}) {200 + 10 * t})"]
    top = {}
    for s in range(pallets):
        init.append(f"(at pallet{s} place{s % places})")
        top[s] = f"pallet{s}"
    for c in range(crates):
        s = c % pallets
        init += [f"(at crate{c} place{s % places})", f"(on crate{c} {top[s]})",
                 f"(= (weight crate{c}) {10 + 7 * c % 40})"]
        top[s] = f"crate{c}"
    init += [f"(clear {x})" for x in top.values()]

    def names(prefix: str, n: int) -> str:
        return " ".join(f"{prefix}{i}" for i in range(n))

    half = places // 2
    objects = (f"{' '.join(f'place{i}' for i in range(half))} - depot "
               f"{' '.join(f'place{i}' for i in range(half, places))} - distributor "
               f"{names('truck', trucks)} - truck {names('hoist', hoists)} - hoist "
               f"{names('pallet', pallets)} - pallet {names('crate', crates)} - crate")
    goal = " ".join(f"(on crate{c} pallet{(c + 1) % pallets})" for c in range(min(crates, 5)))
    return (f"(define (problem depots-like-{places}-{crates}) (:domain depots-like)\n"
            f"  (:objects {objects})\n  (:init {' '.join(init)})\n  (:goal (and {goal})))")


def _measure(label: str, parse, runs: int) -> None:
    parse_t, ground_t, ground_cpu = [], [], []
    task = None
    for _ in range(runs):
        task = None  # the previous run's task is freed here, not inside the timing
        t0 = time.perf_counter()
        dom, prob = parse()
        t1 = time.perf_counter()
        c1 = time.process_time()
        task = ground(dom, prob)
        t2 = time.perf_counter()
        ground_cpu.append(time.process_time() - c1)
        parse_t.append(t1 - t0)
        ground_t.append(t2 - t1)
    total = [a + b for a, b in zip(parse_t, ground_t)]
    print(f"{label}: parse {statistics.median(parse_t):.3f} s, "
          f"ground {statistics.median(ground_t):.3f} s "
          f"(cpu {statistics.median(ground_cpu):.3f} s), "
          f"parse+ground {statistics.median(total):.3f} s (median of {runs}); "
          f"objects {len(task.objects)}, facts {task.num_facts}, "
          f"fluents {task.num_fluents}, actions {task.num_actions}", flush=True)


def main(runs: int = 5) -> None:
    for domain, n in CASES:
        d = BENCHMARKS / domain / "domain.pddl"
        p = BENCHMARKS / domain / "instances" / f"instance-{n}.pddl"
        if not p.is_file():
            print(f"{domain} instance-{n}: skipped, {p} not found")
            continue
        _measure(f"{domain} instance-{n}", lambda: load(d, p), runs)
    for sizes in DEPOTS_SIZES:
        problem_text = depots_problem(*sizes)

        def parse():
            dom = parse_domain(DEPOTS_DOMAIN)
            return dom, parse_problem(problem_text, domain=dom)
        _measure("depots-like " + "/".join(map(str, sizes)), parse, runs)
    d, p = IPC / "domain.pddl", IPC / "instance-1.pddl"
    if p.is_file() and d.is_file():
        _measure("IPC 2002 depots numeric instance-1", lambda: load(d, p), runs)
    else:
        print(f"IPC 2002 depots numeric instance-1: skipped, {p} not found "
              "(set PLANNER_IPC to the folder that holds 2002-depots-numeric-hand-coded)")


if __name__ == "__main__":
    main(int(sys.argv[1]) if len(sys.argv) > 1 else 5)
