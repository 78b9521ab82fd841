"""Our planner against LPG-td on a folder of IPC instances (issue 10, item 5).

    python bench/bench_ipc.py DOMAIN_DIR [--instances 1-20] [--seeds 1,2,3]
                              [--time-limit 60] [--lpg-cache FILE] [--json FILE]

DOMAIN_DIR holds ``domain.pddl`` (or ``domains/domain-N.pddl``, one per
instance) and ``instances/instance-N.pddl``, as ../shared/benchmarks and
../shared/ipc-extra lay them out: any IPC domain, temporal, STRIPS or
numeric.  Per instance and seed, ``planner solve --json --time-limit L``
runs in a child process (bench/measure.py): first-plan time, final
quality, whole-run wall and CPU time, solved, and VAL's verdict on the plan.

LPG-td runs as the ``lpg`` binary of the up-lpg package (the engine that
``planner compare`` installs; unified-planning's wrapper refuses
``(:metric minimize (total-time))`` and cannot read LPG's plan files for
``-n`` > 1, so the binary is called directly on the original files):
``lpg -o D -f P -n 3 -cputime L -seed S``, its best of three solutions
(the last it writes), checked by our validator and VAL like ours but at
LPG's own separation of happenings, 0.00025 s (``--lpg-tolerance``; at
VAL's default 0.01 every temporal plan of LPG-td fails).  Its runs
are cached in a JSON file (``--lpg-cache``, default
``~/.cache/planner-bench/lpg.json``) keyed by the files' contents and the
options, so reruns only cost our planner's time.

Quality is the problem's metric as our validator computes it on the plan,
else the makespan (temporal) or number of steps; ``ratio`` is ours / LPG's
(for a maximised metric LPG's / ours), so at most 1 means at least as good.
First-plan time is ``first_plan_seconds`` of ``--json`` when the planner
reports it, else the first GA generation with a valid plan (search clock;
``fcpu`` the child's CPU time from the call of ``api.solve`` to then, which
a loaded machine disturbs least; ``wall1`` the same moment counted from the
child's start, imports, parsing and grounding included); an unsolved run
counts as infinitely slow in the medians.  ``solved``: a plan that both
validators accept; ``intime``: that, and the whole run within the limit + 1 s.

The summary gives medians over instance groups (``--groups``, default 1-10
and 11-20) and, for each target of issue 10, whether it is met: every
instance solved (every seed, VAL-valid, within the limit + 1 s); median
first plan at most 1 s on 1-10 and 5 s on 11-20; median ratio at most 1;
and coverage against LPG-td's.

First figures, 16 Dec 2026, code of main at 14e0dfc, 2 cores shared with five
other sessions (load average 10-12: CPU time about a third of wall),
``python bench/bench_ipc.py ../shared/benchmarks/satellite-time-simple
--seeds 1 --time-limit 60 --lpg-cputime 10``:

    group  solved  in time  first (med)  fcpu  wall1  LPG first  ratio  wall  cpu
    1-10   10/10   10       2.78 s       0.80  7.4    0.03 s     1.061  20 s  6 s
    11-20  10/10   1        7.93 s       2.24  13.5   0.12 s     0.763  66 s  19 s

All 40 plans valid under both validators; median ratio over 1-20 0.849
(ours better on 11 of 20; LPG-td on 1-4, 6, 10, 15, 19, 20); the eight
runs stopped by the time limit overran it by 5-11 s.  Instances 1-10 with
``--seeds 1-3``: 30 of 30 VAL-valid, 29 within the limit; median first plan
3.93 s (fcpu 1.07 s), median ratio 1.061 (makespans equal over the seeds).
Rerun on a quiet machine before quoting; the lead's figures go in README.
"""

from __future__ import annotations

import argparse
import hashlib
import json
import math
import os
import re
import shlex
import signal
import subprocess
import sys
import tempfile
import time
from pathlib import Path

sys.path.insert(0, str(Path(__file__).resolve().parent))
import measure  # noqa: E402  (bench/measure.py, beside this script)

from planner.compare import lpg  # noqa: E402

ROOT = measure.ROOT
ALLOWANCE = 1.0
#: LPG-td separates dependent happenings by 0.00025 s (up-lpg's engine epsilon),
#: below VAL's default tolerance of 0.01: its plans are checked at its own epsilon
LPG_TOLERANCE = lpg.TOLERANCE
DEFAULT_CACHE = Path(os.environ.get("XDG_CACHE_HOME", Path.home() / ".cache")) \
    / "planner-bench" / "lpg.json"
_INSTANCE = re.compile(r"instance-(\d+)\.pddl$")
INF = float("inf")


# ----------------------------------------------------------------- instances
def find_instances(folder: Path, numbers: list[int] | None) -> list[tuple[int, Path, Path]]:
    """(number, domain, problem) of the folder's instances, sorted by number."""
    out = []
    for p in (folder / "instances").glob("instance-*.pddl"):
        m = _INSTANCE.search(p.name)
        if not m:
            continue
        n = int(m.group(1))
        if numbers is not None and n not in numbers:
            continue
        domain = folder / "domain.pddl"
        if not domain.is_file():
            domain = folder / "domains" / f"domain-{n}.pddl"
        if domain.is_file():
            out.append((n, domain, p))
    return sorted(out)


# ---------------------------------------------------------------------- LPG
# the binary and its plan files: planner/compare/lpg.py's (planner compare runs it too)
find_lpg = lpg.find_lpg
lpg_plan_text = lpg.plan_text


def _digest(*paths: Path) -> str:
    h = hashlib.sha1()
    for p in paths:
        h.update(p.read_bytes())
    return h.hexdigest()[:16]


def run_lpg(exe: str, domain: Path, problem: Path, *, n: int, cputime: float,
            seed: int) -> dict:
    """One LPG-td run: every solution's time and the best plan's text."""
    # LPG-td runs in a temporary folder (its plan files land in its cwd): a
    # relative path, as the command line is given one, would not be found
    domain, problem = Path(domain).resolve(), Path(problem).resolve()
    with tempfile.TemporaryDirectory(prefix="bench-lpg-") as tmp:
        out = Path(tmp) / "plan"
        cmd = [exe, "-o", str(domain), "-f", str(problem), "-n", str(n), "-out", str(out),
               "-cputime", f"{cputime:g}", "-seed", str(seed)]
        t0 = time.monotonic()
        proc = subprocess.Popen(cmd, stdout=subprocess.PIPE, stderr=subprocess.STDOUT,
                                text=True, cwd=tmp, start_new_session=True)
        try:
            text, _ = proc.communicate(timeout=cputime + 30)
            status = "ran"
        except subprocess.TimeoutExpired:
            os.killpg(proc.pid, signal.SIGKILL)
            text, _ = proc.communicate()
            status = "killed"
        wall = time.monotonic() - t0
        sols = sorted(Path(tmp).glob("plan_*.SOL"),
                      key=lambda p: int(re.search(r"_(\d+)\.SOL$", p.name).group(1)))
        times = []
        for s in sols:
            m = re.search(r"^; Time ([\d.]+)", s.read_text(errors="replace"), re.M)
            times.append(float(m.group(1)) if m else None)
        best = sols[-1].read_text(errors="replace") if sols else ""
    tail = " | ".join(ln.strip() for ln in text.strip().splitlines()[-3:])
    return {"status": "solved" if sols else ("killed" if status == "killed" else "unsolved"),
            "solutions": len(sols), "times": times, "wall_s": round(wall, 3),
            "sol": best, "note": "" if sols else tail[:200]}


class LpgCache:
    """LPG runs on disk, keyed by the files' contents and the options."""

    def __init__(self, path: Path | None) -> None:
        self.path = path
        self.data: dict = {}
        if path is not None and path.is_file():
            try:
                self.data = json.loads(path.read_text())
            except ValueError:
                self.data = {}

    def get(self, exe: str, domain: Path, problem: Path, *, n: int, cputime: float,
            seed: int) -> dict:
        key = f"{_digest(domain, problem)}|n{n}|cpu{cputime:g}|seed{seed}|{problem.name}"
        if key not in self.data:
            self.data[key] = run_lpg(exe, domain, problem, n=n, cputime=cputime, seed=seed)
            if self.path is not None:
                measure.write_json(self.path, self.data)
        return self.data[key]


# ----------------------------------------------------------------- judging
class Judge:
    """Our validator (grounded once per instance) and VAL, for every plan."""

    def __init__(self, domain: Path, problem: Path) -> None:
        from planner import api
        from planner.errors import PlannerError

        self.domain, self.problem = domain, problem
        self.durative = ":durative-action" in domain.read_text(errors="replace").lower()
        self.loaded, self.error = None, ""
        try:
            self.loaded = api.load(domain, problem)
        except PlannerError as err:
            self.error = str(err).splitlines()[0]
        metric = self.loaded.problem.metric if self.loaded is not None else None
        self.maximize = metric is not None and metric.sense == "maximize"

    def quality(self, plan_text: str, tolerance: float = 0.01) -> tuple[float | None, str]:
        """(quality of a plan, our verdict: valid / INVALID: why / unchecked)."""
        from planner.errors import PlannerError
        from planner.plans.planfile import parse_plan

        if self.loaded is None:
            return None, f"unchecked: {self.error}"
        try:
            verdict = self.loaded.validate(parse_plan(plan_text), tolerance=tolerance)
        except PlannerError as err:
            return None, f"INVALID: {str(err).splitlines()[0]}"
        if not verdict.valid:
            return None, f"INVALID: {verdict.message[:120]}"
        q = verdict.metric if verdict.metric is not None else verdict.makespan
        return float(q), "valid"

    def ratio(self, ours: float | None, lpg: float | None) -> float | None:
        if ours is None or lpg is None:
            return None
        num, den = (lpg, ours) if self.maximize else (ours, lpg)
        if den == 0:
            return 1.0 if num == 0 else INF
        return round(num / den, 4)


# -------------------------------------------------------------------- runs
def run_instance(number: int, domain: Path, problem: Path, args, cache: LpgCache,
                 lpg_exe: str | None, folder: Path) -> dict:
    judge = Judge(domain, problem)
    ours = []
    for seed in args.seed_list:
        plan = folder / f"instance-{number}-s{seed}.plan"
        r = measure.run_solve(domain, problem, time_limit=args.time_limit, seed=seed,
                              plan_path=plan, extra=args.extra, grace=args.grace)
        r["seed"] = seed
        r["val"] = r["quality"] = None
        if r["status"] == "solved":
            text = plan.read_text()
            r["quality"], r["ours_check"] = judge.quality(text)
            r["val"] = measure.val_check(domain, problem, text) if args.val else None
        r["has_plan"] = (r["status"] == "solved" and r["val"] in (None, "valid", "absent")
                         and not str(r.get("ours_check")).startswith("INVALID"))
        r["ok"] = r["has_plan"] and r["wall_s"] <= args.time_limit + ALLOWANCE
        ours.append(r)
        print(f"  instance {number} seed {seed}: {r['status']}, VAL {measure.fmt(r['val'])}, "
              f"first {measure.fmt(r['first_plan_s'])} s ({r['first_plan_source']}), "
              f"quality {measure.fmt(r['quality'])}, wall {r['wall_s']:.1f} s, "
              f"cpu {r['cpu_s']:.1f} s {r['note'][:80]}", file=sys.stderr, flush=True)
    lpg = []
    if lpg_exe is not None and not args.no_lpg:
        for s in args.lpg_seed_list:
            run = cache.get(lpg_exe, domain, problem, n=args.lpg_n,
                            cputime=args.lpg_cputime or args.time_limit, seed=s)
            q = check = val = None
            if run["status"] == "solved":
                text = lpg_plan_text(run["sol"], judge.durative)
                q, check = judge.quality(text, tolerance=args.lpg_tolerance)
                val = (measure.val_check(domain, problem, text, tolerance=args.lpg_tolerance)
                       if args.val else None)
            lpg.append({"seed": s, "status": run["status"], "solutions": run["solutions"],
                        "first_s": run["times"][0] if run["times"] else None,
                        "best_s": run["times"][-1] if run["times"] else None,
                        "wall_s": run["wall_s"], "quality": q, "check": check, "val": val,
                        "note": run["note"]})
    solved = [r for r in ours if r["has_plan"]]
    lpg_ok = [r for r in lpg if r["status"] == "solved" and r["check"] in ("valid", None)
              and r["val"] in (None, "valid", "absent")]
    row = {
        "instance": number, "runs": ours, "lpg": lpg,
        "solved": len(solved), "in_time": sum(r["ok"] for r in ours), "seeds": len(ours),
        "first_plan_s": measure.median([r["first_plan_s"] if r["has_plan"] else INF
                                        for r in ours], keep_inf=True),
        "first_plan_cpu_s": measure.median([r["first_plan_cpu_s"] if r["has_plan"] else INF
                                            for r in ours], keep_inf=True),
        "first_plan_wall_s": measure.median([r["first_plan_wall_s"] for r in solved]),
        "quality": measure.median([r["quality"] for r in solved]),
        "wall_s": measure.median([r["wall_s"] for r in ours]),
        "cpu_s": measure.median([r["cpu_s"] for r in ours]),
        "rss_mb": max((r["rss_mb"] for r in ours), default=None),
        "val": ",".join(sorted({r["val"] or "-" for r in ours})),
        "lpg_solved": bool(lpg_ok),
        "lpg_first_s": measure.median([r["first_s"] for r in lpg_ok]),
        "lpg_quality": measure.median([r["quality"] for r in lpg_ok]),
        "lpg_val": ",".join(sorted({r["val"] or "-" for r in lpg})) if lpg else "",
    }
    row["ratio"] = judge.ratio(row["quality"], row["lpg_quality"])
    return row


HEADER = (f"{'inst':>4} {'solved':>6} {'intime':>6} {'VAL':<8} {'first':>7} {'fcpu':>6} "
          f"{'wall1':>7} {'quality':>9} "
          f"{'wall':>6} {'cpu':>6} {'RSS':>5} | {'LPG':>4} {'VAL':<6} {'first':>6} "
          f"{'quality':>9} {'ratio':>6}")


def line(r: dict) -> str:
    f = measure.fmt
    return (f"{r['instance']:>4} {r['solved']:>3}/{r['seeds']:<2} {r['in_time']:>6} "
            f"{r['val']:<8} {f(r['first_plan_s']):>7} {f(r['first_plan_cpu_s']):>6} "
            f"{f(r['first_plan_wall_s']):>7} {f(r['quality']):>9} "
            f"{f(r['wall_s'], 1):>6} {f(r['cpu_s'], 1):>6} {f(r['rss_mb'], 0):>5} | "
            f"{'yes' if r['lpg_solved'] else 'no' if r['lpg'] else '-':>4} {r['lpg_val']:<6} "
            f"{f(r['lpg_first_s']):>6} {f(r['lpg_quality']):>9} {f(r['ratio'], 3):>6}")


def parse_groups(text: str, numbers: list[int]) -> list[tuple[str, list[int]]]:
    groups = []
    for part in text.split(","):
        nums = [n for n in measure.parse_range(part) if n in numbers]
        if nums:
            groups.append((part.strip(), nums))
    return groups or [("all", numbers)]


#: issue 10's first-plan targets per group of satellite-time-simple (seconds)
FIRST_PLAN_TARGET = {"1-10": 1.0, "11-20": 5.0}


def summarise(rows: list[dict], groups: list[tuple[str, list[int]]], limit: float) -> dict:
    f = measure.fmt
    out: dict = {"groups": []}
    for name, nums in groups:
        rs = [r for r in rows if r["instance"] in nums]
        g = {"group": name, "instances": len(rs),
             "solved": sum(r["solved"] == r["seeds"] for r in rs),
             "lpg_solved": sum(r["lpg_solved"] for r in rs),
             "in_time": sum(r["in_time"] == r["seeds"] for r in rs),
             "first_plan_s": measure.median([r["first_plan_s"] for r in rs], keep_inf=True),
             "first_plan_cpu_s": measure.median([r["first_plan_cpu_s"] for r in rs],
                                                keep_inf=True),
             "first_plan_wall_s": measure.median([r["first_plan_wall_s"] for r in rs]),
             "lpg_first_s": measure.median([r["lpg_first_s"] for r in rs]),
             "ratio": measure.median([r["ratio"] for r in rs]),
             "wall_s": measure.median([r["wall_s"] for r in rs]),
             "cpu_s": measure.median([r["cpu_s"] for r in rs])}
        out["groups"].append(g)
    both = [r for r in rows if r["ratio"] is not None]
    ours_cover = sum(r["solved"] == r["seeds"] for r in rows)
    targets = {
        f"every instance solved (every seed, VAL-valid, within {limit:g} s + 1 s)":
            all(r["in_time"] == r["seeds"] for r in rows)}
    if any(r["lpg"] for r in rows):
        lpg_cover = sum(r["lpg_solved"] for r in rows)
        ratio = measure.median([r["ratio"] for r in both])
        targets[f"median ratio ours / LPG-td's best of three at most 1 (over the {len(both)} "
                f"instances both solved: {measure.fmt(ratio, 3)})"] = (ratio is not None
                                                                       and ratio <= 1.0)
        targets[f"coverage at least LPG-td's ({ours_cover} vs {lpg_cover} of {len(rows)})"] = \
            ours_cover >= lpg_cover
    for g in out["groups"]:
        if g["group"] in FIRST_PLAN_TARGET:
            t = FIRST_PLAN_TARGET[g["group"]]
            targets[f"median first plan on {g['group']} at most {t:g} s "
                    f"(is {f(g['first_plan_s'])} s)"] = (g["first_plan_s"] is not None
                                                         and g["first_plan_s"] <= t)
    out["targets"] = targets
    return out


def print_summary(summary: dict) -> None:
    f = measure.fmt
    print(f"\n{'group':<7} {'solved':>7} {'in time':>7} {'LPG':>4} {'first (med)':>11} "
          f"{'fcpu (med)':>10} {'wall1 (med)':>11} "
          f"{'LPG first':>9} {'ratio (med)':>11} {'wall (med)':>10} {'cpu (med)':>9}")
    for g in summary["groups"]:
        print(f"{g['group']:<7} {g['solved']:>3}/{g['instances']:<3} {g['in_time']:>7} "
              f"{g['lpg_solved']:>4} {f(g['first_plan_s']):>11} {f(g['first_plan_cpu_s']):>10} "
              f"{f(g['first_plan_wall_s']):>11} "
              f"{f(g['lpg_first_s']):>9} {f(g['ratio'], 3):>11} {f(g['wall_s'], 1):>10} "
              f"{f(g['cpu_s'], 1):>9}")
    print()
    for what, met in summary["targets"].items():
        print(f"{'met    ' if met else 'NOT met'}  {what}")


def main(argv: list[str] | None = None) -> int:
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("folder", help="a domain folder: domain.pddl and instances/instance-N.pddl")
    ap.add_argument("--instances", default="1-20", help="e.g. 1-20 or 1,3,5-7 (default 1-20)")
    ap.add_argument("--seeds", default="1", help="our seeds, e.g. 1-3 (default 1)")
    ap.add_argument("--time-limit", type=float, default=60.0,
                    help="seconds per run, ours and LPG-td's CPU time (default 60)")
    ap.add_argument("--grace", type=float, default=60.0,
                    help="kill our run this long after the time limit (default 60)")
    ap.add_argument("--solve-args", default="", help="more options for planner solve")
    ap.add_argument("--groups", default="1-10,11-20", help="instance groups for the medians")
    ap.add_argument("--lpg-n", type=int, default=3, help="LPG-td's -n (default 3)")
    ap.add_argument("--lpg-seeds", default="1", help="LPG-td's -seed values (default 1)")
    ap.add_argument("--lpg-cputime", type=float,
                    help="LPG-td's -cputime (default: the time limit)")
    ap.add_argument("--lpg-tolerance", type=float, default=LPG_TOLERANCE,
                    help=f"validation tolerance for LPG-td's plans (default {LPG_TOLERANCE:g})")
    ap.add_argument("--lpg-cache", default=str(DEFAULT_CACHE),
                    help=f"LPG-td runs cached here (default {DEFAULT_CACHE}; '' for none)")
    ap.add_argument("--no-lpg", action="store_true", help="our planner only")
    ap.add_argument("--no-val", dest="val", action="store_false", help="skip VAL")
    ap.add_argument("--no-warm-up", action="store_true",
                    help="skip the discarded first solve (the kernel is compiled already)")
    ap.add_argument("--json", dest="json_path", help="write every run and the summary here")
    args = ap.parse_args(argv)
    args.seed_list = measure.parse_range(args.seeds)
    args.lpg_seed_list = measure.parse_range(args.lpg_seeds)
    args.extra = shlex.split(args.solve_args)
    folder = Path(args.folder)
    instances = find_instances(folder, measure.parse_range(args.instances))
    if not instances:
        print(f"no instances in {folder} (expected instances/instance-N.pddl)", file=sys.stderr)
        return 2
    lpg_exe = None if args.no_lpg else find_lpg()
    if lpg_exe is None and not args.no_lpg:
        print("LPG-td not found (pip install up-lpg): our planner only", file=sys.stderr)
    cache = LpgCache(Path(args.lpg_cache) if args.lpg_cache else None)
    if not args.no_warm_up:
        n, d, p = instances[0]
        w = measure.warm_up(d, p)
        print(f"warm-up (discarded): instance {n}, {w['status']}, {w['wall_s']:.1f} s",
              file=sys.stderr, flush=True)
    print(f"{folder}: instances {args.instances}, seeds {args.seeds}, time limit "
          f"{args.time_limit:g} s; LPG-td -n {args.lpg_n} seeds {args.lpg_seeds}"
          + (f"; solve {args.solve_args}" if args.solve_args else ""))
    print(HEADER, flush=True)
    rows = []
    with tempfile.TemporaryDirectory(prefix="bench-ipc-") as tmp:
        for n, d, p in instances:
            rows.append(run_instance(n, d, p, args, cache, lpg_exe, Path(tmp)))
            print(line(rows[-1]), flush=True)
            if args.json_path:
                measure.write_json(args.json_path, {"rows": rows})
    summary = summarise(rows, parse_groups(args.groups, [n for n, _, _ in instances]),
                        args.time_limit)
    print_summary(summary)
    if args.json_path:
        measure.write_json(args.json_path, {"folder": str(folder), "rows": rows,
                                            "summary": summary, "seeds": args.seeds,
                                            "time_limit": args.time_limit,
                                            "solve_args": args.solve_args})
    return 0


if __name__ == "__main__":
    sys.exit(main())
