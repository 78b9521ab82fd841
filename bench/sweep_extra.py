"""Does instance 1 of every variant in ../shared/ipc-extra parse and ground?

Run: ``python bench/sweep_extra.py [--timeout S] [--markdown] [--solve]``.  For each
``<ipc>/<variant>`` folder of ``$PLANNER_IPC_EXTRA`` (default
``../shared/ipc-extra``) it runs ``planner ground --json`` on the variant's
domain (``domain.pddl``, or ``domains/domain-1.pddl``) and
``instances/instance-1.pddl`` in a subprocess with a time limit, and prints one
row: the counts (actions, facts), the number of warnings, or the first line of
the error.  The subprocess is the command a user runs, so the row is what the
user sees.  Exit status 0 always: this is a survey, not a test.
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

ROOT = Path(__file__).resolve().parent.parent
EXTRA = Path(os.environ.get("PLANNER_IPC_EXTRA", ROOT.parent / "shared" / "ipc-extra"))


def variants(root: Path) -> list[tuple[str, Path, Path]]:
    """(label, domain, instance 1) of every variant under ``root``, sorted."""
    out = []
    for folder in sorted(p for p in root.glob("*/*") if p.is_dir()):
        domain = folder / "domain.pddl"
        if not domain.exists():
            domain = folder / "domains" / "domain-1.pddl"
        problem = folder / "instances" / "instance-1.pddl"
        if domain.exists() and problem.exists():
            out.append((f"{folder.parent.name}/{folder.name}", domain, problem))
    return out


def ground_row(domain: Path, problem: Path, timeout: float) -> dict:
    """Run ``planner ground --json`` and summarise what it says."""
    cmd = [sys.executable, "-m", "planner", "ground", "--json", str(domain), str(problem)]
    env = dict(os.environ, PYTHONPATH=str(ROOT))
    t0 = time.perf_counter()
    try:
        proc = subprocess.run(cmd, capture_output=True, text=True, timeout=timeout, env=env)
    except subprocess.TimeoutExpired:
        return {"status": "timeout", "detail": f"over {timeout:g} s", "seconds": timeout}
    seconds = time.perf_counter() - t0
    warnings = [ln for ln in proc.stderr.splitlines() if ": warning: " in ln]
    if proc.returncode == 0:
        counts = json.loads(proc.stdout)
        return {"status": "grounds", "actions": counts["actions"], "facts": counts["facts"],
                "warnings": len(warnings), "seconds": seconds,
                "detail": warnings[0].split(": warning: ", 1)[1] if warnings else ""}
    lines = [ln for ln in proc.stderr.splitlines() if ln.strip() and ": warning: " not in ln]
    first = lines[0] if lines else f"exit {proc.returncode}"
    first = first.replace(str(domain.parent) + "/", "").replace(str(problem.parent) + "/", "")
    return {"status": f"exit {proc.returncode}", "detail": first, "seconds": seconds,
            "warnings": len(warnings)}


def solve_row(domain: Path, problem: Path, timeout: float, population: int,
              generations: int) -> str:
    """``planner solve`` on the pair, then VAL on its plan: one word or two."""
    from planner.compare.val import run_val

    with tempfile.TemporaryDirectory() as tmp:
        plan = Path(tmp) / "plan.txt"
        cmd = [sys.executable, "-m", "planner", "solve", str(domain), str(problem), "--quiet",
               "--seed", "0", "--population", str(population), "--generations",
               str(generations), "-o", str(plan)]
        env = dict(os.environ, PYTHONPATH=str(ROOT))
        try:
            proc = subprocess.run(cmd, capture_output=True, text=True, timeout=timeout, env=env)
        except subprocess.TimeoutExpired:
            return f"solve timeout ({timeout:g} s)"
        if proc.returncode == 1:
            return "unsolvable" if proc.stdout.startswith("unsolvable") else "no plan"
        if proc.returncode != 0:
            lines = [ln for ln in proc.stderr.splitlines() if ": warning: " not in ln]
            return f"solve exit {proc.returncode}: {lines[0] if lines else ''}"
        verdict = run_val(domain, problem, plan.read_text())
        if verdict is None:
            return "solved (VAL absent)"
        return "solved, VAL valid" if verdict.valid else "solved, VAL INVALID"


def main(argv: list[str] | None = None) -> int:
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("--timeout", type=float, default=300.0, help="seconds per variant")
    ap.add_argument("--markdown", action="store_true", help="print a Markdown table")
    ap.add_argument("--solve", action="store_true", help="also solve instance 1, check with VAL")
    ap.add_argument("--population", type=int, default=60)
    ap.add_argument("--generations", type=int, default=80)
    args = ap.parse_args(argv)
    if not EXTRA.is_dir():
        print(f"no IPC files at {EXTRA} (set PLANNER_IPC_EXTRA)")
        return 0
    rows = []
    for label, domain, problem in variants(EXTRA):
        row = ground_row(domain, problem, args.timeout)
        if args.solve and row["status"] == "grounds":
            row["solve"] = solve_row(domain, problem, args.timeout, args.population,
                                     args.generations)
        rows.append((label, row))
        if not args.markdown:
            counts = (f"{row['actions']} actions, {row['facts']} facts"
                      if row["status"] == "grounds" else "")
            warn = f", {row['warnings']} warnings" if row.get("warnings") else ""
            warn += f"; {row['solve']}" if "solve" in row else ""
            print(f"{label:<62} {row['status']:<8} {counts}{warn} ({row['seconds']:.1f} s)"
                  f"{'  ' + row['detail'] if row['detail'] else ''}", flush=True)
    if args.markdown:
        solve = " solve |" if args.solve else ""
        print(f"| variant | instance 1 | actions | facts | warnings | s |{solve} first message |")
        print("|---|---|---:|---:|---:|---:|" + ("---|" if args.solve else "") + "---|")
        for label, row in rows:
            cell = f" {row.get('solve', '')} |" if args.solve else ""
            print(f"| {label} | {row['status']} | {row.get('actions', '')} | "
                  f"{row.get('facts', '')} | {row.get('warnings', '')} | "
                  f"{row['seconds']:.1f} |{cell} {row['detail'].replace('|', '/')} |")
    grounds = sum(r["status"] == "grounds" for _, r in rows)
    print(f"{grounds} of {len(rows)} variants ground instance 1")
    return 0


if __name__ == "__main__":
    sys.exit(main())
