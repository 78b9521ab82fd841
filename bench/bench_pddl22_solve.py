"""Issue 12's search targets: every instance of the PDDL 2.2 variants solved,
VAL-checked, and the timed-literal makespans beside their ``-compiled-`` twins.

    PLANNER_IPC_EXTRA=/work/shared/ipc-extra python bench/bench_pddl22_solve.py
    python bench/bench_pddl22_solve.py --time-limit 60 --only satellite

Per instance: solved by ``planner solve`` (its own validator), VAL's verdict
on the written plan, the makespan, and for a variant with a compiled twin
the twin's makespan on the same instance number and the ratio (target:
within 10 %), and the makespan of LPG-td's plan where the project keeps one
(tests/fixtures/plans, VAL-valid), a reference when the twin is not solved:
the compiled twins wrap the literals in an envelope action whose over-all
conditions the nested "timedliteral" actions need, a required concurrency
that the compressed sequential plan the search evaluates cannot express.
Prints one table line per instance as it goes.
"""

from __future__ import annotations

import argparse
import os
import subprocess
import sys
import tempfile
from pathlib import Path

ROOT = Path(__file__).resolve().parent.parent
sys.path.insert(0, str(ROOT))

VARIANTS = {   # variant -> its compiled twin (or None)
    "airport-temporal-time-windows-strips": "airport-temporal-time-windows-compiled-strips",
    "satellite-complex-time-windows-strips": "satellite-complex-time-windows-compiled-strips",
    "umts-temporal-time-windows-strips": None,
    "pipesworld-no-tankage-temporal-deadlines-strips": None,
    "psr-middle-derived-predicates-strips": None,
    "promela-optical-telegraph-derived-predicates-strips": None,
}


def files(base: Path, n: int) -> tuple[Path, Path]:
    dom = base / "domains" / f"domain-{n}.pddl"
    return (dom if dom.exists() else base / "domain.pddl"), base / "instances" / f"instance-{n}.pddl"


def solve(dom: Path, prob: Path, time_limit: float, seed: int) -> tuple[bool, bool, float | None]:
    """(solved, VAL accepts, makespan) of one ``planner solve`` run."""
    from planner.compare.val import run_val

    with tempfile.TemporaryDirectory() as tmp:
        out = Path(tmp) / "plan.txt"
        cmd = [sys.executable, "-m", "planner", "solve", str(dom), str(prob), "--quiet",
               "--seed", str(seed), "--time-limit", str(time_limit), "--json", "-o", str(out)]
        env = dict(os.environ, PYTHONPATH=str(ROOT))
        r = subprocess.run(cmd, capture_output=True, text=True, env=env, cwd=ROOT)
        if r.returncode != 0 or not out.exists():
            return False, False, None
        import json
        try:
            info = json.loads(r.stdout)
        except ValueError:
            info = {}
        ok = run_val(dom, prob, out.read_text())
        ms = info.get("makespan")
        return True, ok is not None and bool(ok.valid), ms


def lpg_makespan(dom: Path, prob: Path, variant: str, n: int) -> float | None:
    """The makespan of the kept LPG-td plan of ``variant`` instance ``n``."""
    plan = ROOT / "tests" / "fixtures" / "plans" / f"{variant}-{n}.plan"
    if not plan.exists():
        return None
    from planner import api
    v = api.validate_files(dom, prob, plan)
    return v.makespan if v.valid else None


def main() -> None:
    ap = argparse.ArgumentParser()
    ap.add_argument("--time-limit", type=float, default=60.0)
    ap.add_argument("--seed", type=int, default=0)
    ap.add_argument("--only", default="")
    ap.add_argument("--no-twins", action="store_true", help="skip the compiled twins")
    args = ap.parse_args()
    extra = Path(os.environ.get("PLANNER_IPC_EXTRA", ROOT.parent / "shared" / "ipc-extra"))
    print(f"{'variant':52s} {'inst':>4s} {'solved':>6s} {'VAL':>4s} {'makespan':>9s} "
          f"{'twin':>9s} {'ratio':>6s} {'LPG-td':>9s} {'ratio':>6s}", flush=True)
    for v, twin in VARIANTS.items():
        if args.only and args.only not in v:
            continue
        base = extra / "ipc-2004" / v
        n_inst = len(list((base / "instances").glob("instance-*.pddl")))
        for n in range(1, n_inst + 1):
            s, ok, ms = solve(*files(base, n), args.time_limit, args.seed)
            tm = None
            if twin is not None and not args.no_twins:
                _, tok, tm = solve(*files(extra / "ipc-2004" / twin, n), args.time_limit,
                                   args.seed)
            ratio = f"{ms / tm:6.3f}" if ms and tm else "     -"
            lm = lpg_makespan(*files(base, n), v, n) if twin is not None or "time" in v \
                or "deadline" in v else None
            lratio = f"{ms / lm:6.3f}" if ms and lm else "     -"
            nan = float("nan")
            print(f"{v:52s} {n:4d} {str(s):>6s} {str(ok):>4s} "
                  f"{ms if ms is not None else nan:9.2f} "
                  f"{tm if tm is not None else nan:9.2f} {ratio} "
                  f"{lm if lm is not None else nan:9.2f} {lratio}", flush=True)


if __name__ == "__main__":
    main()
