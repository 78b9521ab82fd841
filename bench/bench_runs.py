"""Do runs end when a user expects?  (issue 21: the final polish without a
time limit, ``replan --time-limit``.)

    python bench/bench_runs.py [--size 20x60] [--mission-seed 0] [--runs 3]
                               [--generations 500,40] [--replan-limit 4]
                               [--checkout DIR] [--json FILE]

``planner generate underwater --agents A --tasks T --seed M --witness``
writes a mission and its witness plan (``--mission-seed M`` for the
solves, default 0: the mission of issue 21; seed 1 for the re-plans, as
bench_replan.py's, where the lost AUV still has work at half the plan); one discarded solve warms numba's
cache.  Then, ``--runs`` times each (seeds 0, 1, ...), as a user runs them,
timed from spawn to exit by this process (``os.wait4``: CPU time too):

- ``planner solve underwater.pddl MISSION --json --quiet --seed S
  --generations G`` for each G of ``--generations`` (no time limit): the
  wall, the search's and the polish's seconds and evaluations, and the
  polish's budget (``polish_budget``; absent before it existed);
- ``planner replan underwater.pddl MISSION WITNESS --at HALF --event LOST
  --time-limit L --json --seed S`` (an AUV lost at half the witness plan):
  the wall and its overshoot past L.

``--checkout DIR`` runs the ``planner`` of another checkout (a copy of main,
say) to compare before and after.  A table of medians (and the spread) is
printed; ``--json`` saves the runs.

Figures, 24 Dec 2026, two cores shared with five other developers' work,
20 x 60, medians of 3 (range), wall s (CPU s); before = main at 8d7dca2
(``--checkout`` a copy of it):

    run                        before                      now (load 2-3)
    solve --generations 40     48.0 (38.5-68.7) (38.2)     4.0 (3.9-4.0) (4.0)
    solve (500 generations)    148.2 (89.7-189.3) (43.9)   52.4 (45.0-89.6) (44.5)
                               at load 6-8; the same plans and evaluations
    replan --time-limit 4      6.1 (5.7-6.2) (6.1) load 3  3.8 (3.8-3.8) (3.7)
                               13.8 (12.9-13.8) load 7     4.1 (4.0-4.1) load 8, no plan
"""

from __future__ import annotations

import argparse
import json
import os
import subprocess
import sys
import tempfile
import time
from pathlib import Path

sys.path.insert(0, str(Path(__file__).resolve().parent))
from measure import ROOT, median  # noqa: E402


def _env(root: Path) -> dict[str, str]:
    env = dict(os.environ)
    env["PYTHONPATH"] = str(root)
    return env


def _timed(cmd: list[str], root: Path) -> dict:
    """One command from spawn to exit: exit status, wall, CPU, its JSON."""
    t0 = time.monotonic()
    proc = subprocess.Popen(cmd, stdout=subprocess.PIPE, stderr=subprocess.DEVNULL, cwd=root,
                            env=_env(root), start_new_session=True)
    out = proc.stdout.read().decode(errors="replace")
    _, status, ru = os.wait4(proc.pid, 0)
    wall = time.monotonic() - t0
    try:
        data = json.loads(out)
    except ValueError:
        data = {}
    return {"exit": os.waitstatus_to_exitcode(status), "wall_s": round(wall, 2),
            "cpu_s": round(ru.ru_utime + ru.ru_stime, 2), "json": data}


def _mission(agents: int, tasks: int, seed: int, folder: Path,
             root: Path) -> tuple[Path, Path, Path, float]:
    folder.mkdir()
    problem, witness = folder / f"m{agents}x{tasks}.pddl", folder / "witness.plan"
    subprocess.run([sys.executable, "-m", "planner", "generate", "underwater", "--agents",
                    str(agents), "--tasks", str(tasks), "--seed", str(seed), "-o", str(problem),
                    "--witness", str(witness)], check=True, cwd=root, env=_env(root),
                   stdout=subprocess.DEVNULL, stderr=subprocess.DEVNULL)
    # as bench_replan.py's: the second AUV by name lost
    auv = sorted(f"auv{i}" for i in range(1, agents + 1))[1]
    event = folder / "auv-lost.pddl"
    event.write_text(f"(:event (not (motion-free {auv})) (not (acoustic-free {auv})) "
                     f"(not (payload-free {auv})) (:remove-goal (at {auv} base) "
                     f"(status-reported {auv})))\n")
    ends = [float(line.split(":")[0]) + float(line.rsplit("[", 1)[1].rstrip("]"))
            for line in witness.read_text().splitlines() if line and not line.startswith(";")]
    return problem, witness, event, round(max(ends) / 2)


def main() -> int:
    ap = argparse.ArgumentParser(description=__doc__.split("\n\n")[0])
    ap.add_argument("--size", default="20x60")
    ap.add_argument("--mission-seed", type=int, default=0)
    ap.add_argument("--runs", type=int, default=3)
    ap.add_argument("--generations", default="500,40")
    ap.add_argument("--replan-limit", type=float, default=4.0)
    ap.add_argument("--checkout", type=Path, default=ROOT)
    ap.add_argument("--json")
    a = ap.parse_args()
    root = a.checkout.resolve()
    domain = str(root / "domains" / "underwater.pddl")
    agents, tasks = (int(x) for x in a.size.split("x"))
    rows: list[dict] = []
    with tempfile.TemporaryDirectory(prefix="bench-runs-") as tmp:
        problem = _mission(agents, tasks, a.mission_seed, Path(tmp) / "solve", root)[0]
        re_problem, witness, event, half = _mission(agents, tasks, 1, Path(tmp) / "replan",
                                                    root)
        _timed([sys.executable, "-m", "planner", "solve", domain, str(problem), "--quiet",
                "--time-limit", "15"], root)     # numba's cache (bounded: a polish may not be)
        for gens in (int(g) for g in a.generations.split(",") if g):
            for seed in range(a.runs):
                r = _timed([sys.executable, "-m", "planner", "solve", domain, str(problem),
                            "--json", "--quiet", "--seed", str(seed), "--generations",
                            str(gens)], root)
                d = r.pop("json")
                r.update(what=f"solve --generations {gens}", seed=seed,
                         search_s=d.get("search_seconds"), polish_s=d.get("polish_seconds"),
                         evaluations=d.get("evaluations"),
                         polish_evaluations=d.get("polish_evaluations"),
                         polish_budget=d.get("polish_budget"), makespan=d.get("makespan"),
                         load=round(os.getloadavg()[0], 1))
                rows.append(r)
                print(json.dumps(r), flush=True)
        for seed in range(a.runs):
            r = _timed([sys.executable, "-m", "planner", "replan", domain, str(re_problem),
                        str(witness), "--at", str(half), "--event", str(event), "--time-limit",
                        repr(a.replan_limit), "--json", "--seed", str(seed)], root)
            d = r.pop("json")
            r.update(what=f"replan --time-limit {a.replan_limit:g}", seed=seed,
                     over_s=round(r["wall_s"] - a.replan_limit, 2), status=d.get("status"),
                     makespan=d.get("makespan"), load=round(os.getloadavg()[0], 1))
            rows.append(r)
            print(json.dumps(r), flush=True)
    if a.json:
        Path(a.json).write_text(json.dumps(rows, indent=1))
    print(f"\n{'run':28} {'wall s':>16} {'cpu s':>6} {'polish s':>9} {'makespan':>9}")
    for what in dict.fromkeys(r["what"] for r in rows):
        rs = [r for r in rows if r["what"] == what]
        walls = [r["wall_s"] for r in rs]
        pol = [r["polish_s"] for r in rs if r.get("polish_s") is not None]
        ms = [r["makespan"] for r in rs if r.get("makespan") is not None]
        print(f"{what:28} {median(walls):6.1f} ({min(walls):.1f}-{max(walls):.1f})"
              f" {median([r['cpu_s'] for r in rs]):6.1f}"
              f" {median(pol) if pol else float('nan'):9.1f}"
              f" {median(ms) if ms else float('nan'):9.1f}")
    return 0


if __name__ == "__main__":
    sys.exit(main())
