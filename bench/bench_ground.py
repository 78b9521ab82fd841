"""Parse + ground time and peak memory on large benchmarks.

Run: ``python bench/bench_ground.py [runs] [case ...]``.  Each run of a case
is a fresh subprocess (so that its peak memory is its own); the script
prints, per case, the median over ``runs`` runs (default 3) of the seconds
of parsing and grounding, the grounding's CPU time (on a shared machine the
wall-clock time also counts the other processes) and the process's peak
resident memory (``ru_maxrss``: the interpreter, the parsed model and the
grounding), then the size of the grounded task.  Cases whose label contains
one of the ``case`` words (``airport``, ``scanalyzer``, ``depots``, ...) are
run; all of them without words.

Cases:

* satellite and logistics instance 20 of the shared benchmarks (skipped
  when the folder is absent);
* IPC 2004 airport-nontemporal-adl instance 50 (14,807 actions): its
  ``forall``/``when`` effects range over all 200 segments, of which a static
  atom (``is-blocked``) keeps a few; IPC 2008 scanalyzer-3d instance 30
  (207,360 actions over 156 facts): the most actions per fact of the
  collection (both in ``../shared/ipc-extra``, skipped when absent).
  Measured 2026-12-16 on the shared 2-core machine (load 5-6), median of
  5: scanalyzer 2.6 s CPU, 5.0 s wall, 283 MB (17 s CPU, 434 MB before
  the bulk form, grounding/bulk.py); airport 4.6 s CPU, 123 MB under that
  load, the same as before the change when run alternately with it;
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

import json
import os
import resource
import statistics
import subprocess
import sys
import time
from pathlib import Path

from planner.grounding import ground
from planner.pddl import load
from planner.pddl.parser import parse_domain, parse_problem

ROOT = Path(__file__).resolve().parent.parent
BENCHMARKS = Path(os.environ.get("PLANNER_BENCHMARKS", ROOT.parent / "shared" / "benchmarks"))
IPC_EXTRA = Path(os.environ.get("PLANNER_IPC_EXTRA", ROOT.parent / "shared" / "ipc-extra"))
IPC = Path(os.environ.get("PLANNER_IPC", "/tmp/ipc")) / "2002-depots-numeric-hand-coded"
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


def _files(folder: Path, n: int) -> tuple[Path, Path]:
    return folder / "domain.pddl", folder / "instances" / f"instance-{n}.pddl"


def cases() -> dict[str, object]:
    """Label -> ``(domain file, problem file)`` or a function returning the
    parsed pair (generated cases)."""
    out: dict[str, object] = {}
    for domain in ("satellite", "logistics"):
        out[f"{domain} instance-20"] = _files(BENCHMARKS / domain, 20)
    out["airport-nontemporal-adl instance-50"] = _files(
        IPC_EXTRA / "ipc-2004" / "airport-nontemporal-adl", 50)
    out["scanalyzer-3d instance-30"] = _files(
        IPC_EXTRA / "ipc-2008" / "scanalyzer-3d-sequential-satisficing-strips", 30)
    for sizes in DEPOTS_SIZES:
        def parse(sizes=sizes):
            dom = parse_domain(DEPOTS_DOMAIN)
            return dom, parse_problem(depots_problem(*sizes), domain=dom)
        out["depots-like " + "/".join(map(str, sizes))] = parse
    out["IPC 2002 depots numeric instance-1"] = (IPC / "domain.pddl", IPC / "instance-1.pddl")
    return out


def _child(label: str) -> None:
    """One run of one case, in this process; prints its figures as JSON."""
    case = cases()[label]
    t0 = time.perf_counter()
    dom, prob = case() if callable(case) else load(*case)
    t1 = time.perf_counter()
    c1 = time.process_time()
    task = ground(dom, prob)
    print(json.dumps({
        "parse": t1 - t0, "ground": time.perf_counter() - t1,
        "cpu": time.process_time() - c1,
        "peak_mb": resource.getrusage(resource.RUSAGE_SELF).ru_maxrss / 1024,
        "size": f"objects {len(task.objects)}, facts {task.num_facts}, "
                f"fluents {task.num_fluents}, actions {task.num_actions}"}))


def _measure(label: str, runs: int) -> None:
    results = []
    for _ in range(runs):
        out = subprocess.run([sys.executable, __file__, "--child", label], check=True,
                             capture_output=True, text=True).stdout
        results.append(json.loads(out.splitlines()[-1]))

    def med(k: str) -> float:
        return statistics.median(r[k] for r in results)
    print(f"{label}: parse {med('parse'):.3f} s, ground {med('ground'):.3f} s "
          f"(cpu {med('cpu'):.3f} s), peak {med('peak_mb'):.0f} MB (median of {runs}); "
          f"{results[0]['size']}", flush=True)


def main(runs: int = 3, words: list[str] | None = None) -> None:
    for label, case in cases().items():
        if words and not any(w in label for w in words):
            continue
        if not callable(case) and not all(p.is_file() for p in case):
            print(f"{label}: skipped, {case[1]} not found"
                  + (" (set PLANNER_IPC to the folder that holds "
                     "2002-depots-numeric-hand-coded)" if "IPC 2002" in label else ""))
            continue
        _measure(label, runs)


if __name__ == "__main__":
    if sys.argv[1:2] == ["--child"]:
        _child(sys.argv[2])
    else:
        args = sys.argv[1:]
        n = int(args.pop(0)) if args and args[0].isdigit() else 3
        main(n, args)
