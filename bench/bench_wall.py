"""How far past ``--time-limit S`` does ``planner solve`` end?  (issue 10,
deliverable 4: within S + 1 s, with a complete valid plan or exit 1.)

    python bench/bench_wall.py [--sizes 10x30,20x60] [--time-limit S] [--runs N]
                               [--busy 0,1] [--json FILE]

For each size, ``planner generate underwater --agents A --tasks T --seed 1``
writes a mission; one discarded solve warms numba's cache; then, with 0
and with 1 background busy process (a Python loop, the other core taken),
``--runs`` times: ``python -m planner solve DOMAIN MISSION --time-limit S
-o PLAN --quiet --seed R`` as a user runs it, timed from spawn to exit by
this process (``os.wait4``: CPU time too), so interpreter start and imports
count, as the wall counts them (it is armed from the process's start time).
Overshoot = wall - S.  Each run's outcome is checked: exit 0 with a plan
file that VAL accepts, or exit 1 with no plan file; no temporary file left
in the folder.  A table (median and max overshoot per size and load) is
printed; ``--json`` saves the runs.

Figures, 21 Dec 2026, two cores at load 6-8 (CPU time a third to all of
wall), ``python bench/bench_wall.py`` (defaults), before (main at 9ee0c43)
and after the kernels released the GIL and the CLI froze the loaded task
out of the collector (overshoot in s, median / max of 3):

    size   busy   before        after
    10x30  0      0.55 / 0.58   0.52 / 0.54
    10x30  1      0.58 / 0.58   0.53 / 0.54
    20x60  0      0.11 / 0.20   0.39 / 0.53   (before: no plan in 20 s, no grace)
    20x60  1      0.63 / 0.90   0.58 / 0.58

At 20 s the loaded machine rarely reaches the polish, where the long
calls were; the GIL holds themselves (a watcher thread in the CLI's
process, 20 x 60, ``--time-limit 40``, busy other core) were 1.1-1.9 s
(full collections, kernel calls of the polish) before, at most 0.25 s
(collections) and 0.4-0.8 s (one-off deallocation at the end of grounding,
a numpy call) after; those two runs ended 2.41 and 0.51 s after the limit
before, 0.16 and 0.17 s after.  Without the busy process, ``--time-limit
45`` (the polish reached): holds of 0.8-1.4 s in the polish's
``evaluate_near`` before, none above 0.27 s after; the same plan (207
actions, makespan 12049.2, VAL-valid) at 0.80 and 0.57 s over.  The 0.5 s of a run with a plan is the
wall's grace (``planner.cli.wall.SolveRun.GRACE``) for the run's final plan.
"""

from __future__ import annotations

import argparse
import json
import os
import signal
import subprocess
import sys
import tempfile
import time
from pathlib import Path

sys.path.insert(0, str(Path(__file__).resolve().parent))
from measure import ROOT, median, val_check  # noqa: E402

DOMAIN = ROOT / "domains" / "underwater.pddl"


def _env() -> dict[str, str]:
    env = dict(os.environ)
    env["PYTHONPATH"] = str(ROOT) + (os.pathsep + env["PYTHONPATH"]
                                     if env.get("PYTHONPATH") else "")
    return env


def generate(agents: int, tasks: int, folder: Path) -> Path:
    out = folder / f"m{agents}x{tasks}.pddl"
    subprocess.run([sys.executable, "-m", "planner", "generate", "underwater", "--agents",
                    str(agents), "--tasks", str(tasks), "--seed", "1", "-o", str(out)],
                   check=True, env=_env(), stdout=subprocess.DEVNULL, stderr=subprocess.DEVNULL)
    return out


def one_run(problem: Path, limit: float, seed: int, folder: Path) -> dict:
    """One timed solve and the check of what it left."""
    plan = folder / "plan.txt"
    if plan.exists():
        plan.unlink()
    cmd = [sys.executable, "-m", "planner", "solve", str(DOMAIN), str(problem),
           "--time-limit", repr(float(limit)), "-o", str(plan), "--quiet", "--seed", str(seed)]
    t0 = time.monotonic()
    proc = subprocess.Popen(cmd, stdout=subprocess.PIPE, stderr=subprocess.DEVNULL, env=_env(),
                            start_new_session=True)
    out = proc.stdout.read().decode(errors="replace")
    _, status, ru = os.wait4(proc.pid, 0)
    wall = time.monotonic() - t0
    code = os.waitstatus_to_exitcode(status)
    leftovers = [p.name for p in folder.iterdir() if p.name.startswith(".plan.txt.")]
    if code == 0:
        check = val_check(DOMAIN, problem, plan.read_text()) if plan.is_file() else "NO FILE"
    elif code == 1:
        check = "no plan" if not plan.exists() else "PLAN LEFT ON EXIT 1"
    else:
        check = f"exit {code}"
    if leftovers:
        check += f" TEMP LEFT {leftovers}"
    return {"problem": problem.name, "limit": limit, "seed": seed, "exit": code,
            "wall_s": round(wall, 3), "over_s": round(wall - limit, 3),
            "cpu_s": round(ru.ru_utime + ru.ru_stime, 3), "check": check,
            "stdout": out.strip().splitlines()[0][:160] if out.strip() else ""}


def busy() -> subprocess.Popen:
    return subprocess.Popen([sys.executable, "-c", "while True: pass"],
                            start_new_session=True)


def main() -> int:
    ap = argparse.ArgumentParser(description=__doc__.split("\n\n")[0])
    ap.add_argument("--sizes", default="10x30,20x60")
    ap.add_argument("--time-limit", type=float, default=20.0)
    ap.add_argument("--runs", type=int, default=3)
    ap.add_argument("--busy", default="0,1", help="background busy processes, a comma list")
    ap.add_argument("--json")
    a = ap.parse_args()
    rows: list[dict] = []
    with tempfile.TemporaryDirectory(prefix="bench-wall-") as tmp:
        folder = Path(tmp)
        for size in a.sizes.split(","):
            agents, tasks = (int(x) for x in size.split("x"))
            problem = generate(agents, tasks, folder)
            one_run(problem, 5.0, 0, folder)      # warm-up: numba's cache
            for n_busy in (int(x) for x in a.busy.split(",")):
                loaders = [busy() for _ in range(n_busy)]
                try:
                    for r in range(a.runs):
                        row = one_run(problem, a.time_limit, r + 1, folder)
                        row.update(size=size, busy=n_busy, load=round(os.getloadavg()[0], 1))
                        rows.append(row)
                        print(json.dumps(row), flush=True)
                finally:
                    for p in loaders:
                        os.killpg(p.pid, signal.SIGKILL)
                        p.wait()
                if a.json:
                    Path(a.json).write_text(json.dumps(rows, indent=1))
    print(f"\n{'size':8} {'busy':>4} {'runs':>4} {'over med':>9} {'over max':>9} "
          f"{'cpu med':>8} {'exit0':>5}  checks")
    for size in a.sizes.split(","):
        for n_busy in sorted({r["busy"] for r in rows}):
            rs = [r for r in rows if r["size"] == size and r["busy"] == n_busy]
            if not rs:
                continue
            checks = sorted({r["check"] for r in rs})
            print(f"{size:8} {n_busy:4d} {len(rs):4d} {median([r['over_s'] for r in rs]):9.2f} "
                  f"{max(r['over_s'] for r in rs):9.2f} {median([r['cpu_s'] for r in rs]):8.1f} "
                  f"{sum(r['exit'] == 0 for r in rs):5d}  {', '.join(checks)}")
    bad = [r for r in rows if r["over_s"] > 1.0 or r["check"] not in ("valid", "no plan")]
    return 1 if bad else 0


if __name__ == "__main__":
    sys.exit(main())
