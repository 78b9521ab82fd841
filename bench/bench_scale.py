"""How the planner grows with the mission: generated underwater missions of
5 x 6, 10 x 30, 20 x 60 and 40 x 120 (AUVs x main tasks), several seeds each.

    python bench/bench_scale.py [--sizes 5x6,10x30] [--seeds 1-3] [--time-limit S]
                                [--json FILE] [--plot FILE] [--solve-args "..."]
    python bench/bench_scale.py --from-json A.json B.json   # table and plot of saved runs

For each size and seed, ``planner generate underwater --agents A --tasks T
--seed S --witness W`` writes a mission and its witness plan (the tour the
batteries were sized for, so every mission is solvable); then
``planner solve --json --time-limit L --seed S`` runs in a child process
(bench/measure.py) and its plan is checked with VAL.  Per run: time to the
first valid plan, the final makespan over the witness's (below 1: better
than the witness), whole-run wall and CPU time, peak RSS, solved or not.

First-plan time: the ``first_plan_seconds`` of ``planner solve --json``
when the planner reports it; else the ``seconds`` of the first GA
generation whose best valid makespan is finite (the search's clock, from
the start of ``evolve``, so parsing and grounding are not in it); the
column ``src`` says which (json / history / final).  ``fcpu`` is the
child's CPU time from the call of ``api.solve`` to that plan (what a loaded
machine disturbs least), ``wall1`` the same moment on the child process's
wall clock (imports, parsing, grounding included).

Defaults (issue 10): 5 x 6 seeds 1-3 with 10 s; 10 x 30 seeds 1-5 with
30 s; 20 x 60 seeds 1-3 with 120 s; 40 x 120 seeds 1-2 with 300 s.  The
targets: 10 x 30 and 20 x 60 all solved within the limit (whole process,
1 s allowance), each makespan below the witness's.  A table is printed, a
JSON file written (``--json``, after every run) and a plot of first-plan
time, makespan ratio, memory and run time against the size (``--plot``,
default docs/bench-scale.png).  The first solve is a discarded warm-up
(numba's one-time compilation).

First figures, 16 Dec 2026, code of main at 14e0dfc, on 2 cores shared with
five other sessions (load average 9-11: CPU time was about a third of wall),
``python bench/bench_scale.py --sizes 5x6,10x30,20x60`` (default seeds and
limits) and ``--sizes 40x120 --seeds 1``:

    size    solved  first (med)   fcpu  makespan/witness  wall (med)  cpu   RSS max
    5x6     2/3     6.4 s         2.0   0.55              18 s (10)   6 s   171 MB
    10x30   0/5     -             -     -                 57 s (30)   15 s  179 MB
    20x60   0/3     -             -     -                 killed 180  52 s  249 MB
    40x120  0/1     -             -     -                 killed 360  100 s 702 MB

Every run overran its limit (10 x 30: 12 s before the search, 30 s of search,
14 s after it; 40 x 120: 158 s of parsing and grounding before the search).
Rerun on a quiet machine before quoting; the lead's figures go in README.

21 Dec 2026, branch scale (constructed seeds, anytime search, hard wall, the
cut final polish), load 6-15 on 2 cores (wall about 5 x CPU), the same two
commands, plot regenerated from both (``--from-json``):

    size    solved  first (med)  fcpu  makespan/witness  wall (med)   cpu    RSS max
    5x6     3/3     9.4 s        0.61  0.56              13.5 s (10)  2.1 s  159 MB
    10x30   5/5     10.0 s       1.64  0.44 (0.40-0.63)  33.1 s (30)  6.3 s  184 MB
    20x60   3/3     16.6 s       4.32  0.41 (0.30-0.46)  123.6 s (120) 28 s  318 MB
    40x120  1/1     105 s        27.0  0.33              313 s (300)  67 s   1043 MB

Every mission solved, every makespan well below the witness's; every run
overran its limit by 1.5-13 s of wall at this load (the ``in time`` column:
0), with 2-67 s of CPU.  At 40 x 120 the peak is mostly before the search:
parsing and grounding 94,520 actions peak at 616 MB RSS (the heap stays that
size after); the polish's kicks held up to two bool[64000, 6169] states
before they were evaluated in blocks, and its neighbourhoods three copies
of their rows (now one: +173 MB instead of +258 MB, measured after this
run).
"""

from __future__ import annotations

import argparse
import os
import shlex
import subprocess
import sys
import tempfile
import time
from pathlib import Path

sys.path.insert(0, str(Path(__file__).resolve().parent))
import measure  # noqa: E402  (bench/measure.py, beside this script)

ROOT = measure.ROOT
DOMAIN = ROOT / "domains" / "underwater.pddl"

#: (agents, tasks) -> (default seeds, default time limit in seconds)
DEFAULTS: dict[tuple[int, int], tuple[str, float]] = {
    (5, 6): ("1-3", 10.0), (10, 30): ("1-5", 30.0), (20, 60): ("1-3", 120.0),
    (40, 120): ("1-2", 300.0)}
#: the sizes issue 10 sets targets for
TARGETS = {(10, 30), (20, 60)}
ALLOWANCE = 1.0   # seconds a run may exceed its limit (issue 10, item 4)


def parse_sizes(text: str) -> list[tuple[int, int]]:
    out = []
    for part in text.split(","):
        a, _, t = part.strip().lower().partition("x")
        out.append((int(a), int(t)))
    return out


def generate(agents: int, tasks: int, seed: int, folder: Path) -> tuple[Path, Path]:
    """The mission and witness files, written by ``planner generate``."""
    problem = folder / f"underwater-{agents}x{tasks}-s{seed}.pddl"
    witness = folder / f"underwater-{agents}x{tasks}-s{seed}.witness.txt"
    if not (problem.is_file() and witness.is_file()):
        env = dict(os.environ, PYTHONPATH=str(ROOT))
        subprocess.run([sys.executable, "-m", "planner", "generate", "underwater",
                        "--agents", str(agents), "--tasks", str(tasks), "--seed", str(seed),
                        "-o", str(problem), "--witness", str(witness)],
                       check=True, env=env, capture_output=True)
    return problem, witness


def witness_makespan(witness: Path) -> float:
    from planner.compare.rows import plan_makespan
    from planner.plans.planfile import read_plan

    return plan_makespan(read_plan(witness))


def run_one(agents: int, tasks: int, seed: int, limit: float, folder: Path, *,
            grace: float, extra: list[str], use_val: bool) -> dict:
    problem, witness = generate(agents, tasks, seed, folder)
    plan = folder / f"underwater-{agents}x{tasks}-s{seed}.plan.txt"
    row = {"agents": agents, "tasks": tasks, "seed": seed, "time_limit": limit,
           **measure.run_solve(DOMAIN, problem, time_limit=limit, seed=seed, plan_path=plan,
                               extra=extra, grace=grace)}
    row["witness_makespan"] = witness_makespan(witness)
    row["ratio"] = (round(row["makespan"] / row["witness_makespan"], 4)
                    if row["status"] == "solved" and row["makespan"] else None)
    row["val"] = (measure.val_check(DOMAIN, problem, plan.read_text())
                  if use_val and row["status"] == "solved" else None)
    row["in_time"] = row["wall_s"] <= limit + ALLOWANCE
    return row


HEADER = (f"{'size':>7} {'seed':>4} {'status':<9} {'VAL':<7} {'first':>7} {'src':<7} "
          f"{'fcpu':>6} "
          f"{'wall1':>7} {'makespan':>9} {'witness':>9} {'ratio':>6} {'wall':>7} {'cpu':>7} "
          f"{'RSS MB':>7} {'gens':>5}  note")


def line(r: dict) -> str:
    f = measure.fmt
    return (f"{r['agents']:>3}x{r['tasks']:<3} {r['seed']:>4} {r['status']:<9} "
            f"{f(r['val']):<7} {f(r['first_plan_s']):>7} {f(r['first_plan_source']):<7} "
            f"{f(r.get('first_plan_cpu_s')):>6} "
            f"{f(r['first_plan_wall_s']):>7} {f(r['makespan'], 1):>9} "
            f"{f(r['witness_makespan'], 1):>9} {f(r['ratio'], 3):>6} {f(r['wall_s'], 1):>7} "
            f"{f(r['cpu_s'], 1):>7} {f(r['rss_mb'], 0):>7} {f(r['generations']):>5}  "
            f"{r['note'][:70]}")


def summarise(rows: list[dict]) -> list[dict]:
    """Per size: solved, medians, peak memory and the target's verdict."""
    out = []
    for size in dict.fromkeys((r["agents"], r["tasks"]) for r in rows):
        rs = [r for r in rows if (r["agents"], r["tasks"]) == size]
        ok = [r for r in rs if r["status"] == "solved" and r["val"] in (None, "valid", "absent")]
        s = {"agents": size[0], "tasks": size[1], "runs": len(rs), "solved": len(ok),
             "in_time": sum(r["in_time"] for r in ok),
             "below_witness": sum(1 for r in ok if r["ratio"] is not None and r["ratio"] < 1),
             "first_plan_s": measure.median([r["first_plan_s"] for r in ok]),
             "first_plan_cpu_s": measure.median([r.get("first_plan_cpu_s") for r in ok]),
             "ratio": measure.median([r["ratio"] for r in ok]),
             "wall_s": measure.median([r["wall_s"] for r in rs]),
             "cpu_s": measure.median([r["cpu_s"] for r in rs]),
             "rss_mb_max": max(r["rss_mb"] for r in rs)}
        if size in TARGETS:
            s["target_met"] = (s["solved"] == s["in_time"] == s["below_witness"] == len(rs))
        out.append(s)
    return out


def print_summary(summary: list[dict]) -> None:
    f = measure.fmt
    print(f"\n{'size':>7} {'solved':>7} {'in time':>7} {'<witness':>8} {'first (med)':>11} "
          f"{'fcpu (med)':>10} {'ratio (med)':>11} {'wall (med)':>10} {'cpu (med)':>9} "
          f"{'RSS max':>8}  target")
    for s in summary:
        target = ("" if "target_met" not in s else
                  "met" if s["target_met"] else "NOT met")
        print(f"{s['agents']:>3}x{s['tasks']:<3} {s['solved']:>3}/{s['runs']:<3} "
              f"{s['in_time']:>7} {s['below_witness']:>8} {f(s['first_plan_s']):>11} "
              f"{f(s['first_plan_cpu_s']):>10} {f(s['ratio'], 3):>11} {f(s['wall_s'], 1):>10} "
              f"{f(s['cpu_s'], 1):>9} "
              f"{f(s['rss_mb_max'], 0):>8}  {target}")


def plot(rows: list[dict], path: Path) -> None:
    """Four panels against the problem size: every run a dot, medians a line;
    the first panel says how many runs of each size found a plan."""
    import matplotlib

    matplotlib.use("Agg")
    import matplotlib.pyplot as plt

    sizes = list(dict.fromkeys((r["agents"], r["tasks"]) for r in rows))
    xs = [t for _, t in sizes]
    panels = (("first_plan_s", "first valid plan (s, search clock)"),
              ("ratio", "final makespan / witness makespan"),
              ("rss_mb", "peak RSS (MB)"),
              ("wall_s", "whole run, wall (s)"))
    fig, axes = plt.subplots(1, 4, figsize=(16, 3.8))
    for ax, (key, title) in zip(axes, panels):
        meds, every = [], []
        for size in sizes:
            vals = [r[key] for r in rows if (r["agents"], r["tasks"]) == size
                    and r[key] is not None and (key in ("rss_mb", "wall_s")
                                                or r["status"] == "solved")]
            ax.scatter([size[1]] * len(vals), vals, s=14, alpha=0.6, color="tab:blue")
            meds.append(measure.median(vals))
            every += vals
        pts = [(x, m) for x, m in zip(xs, meds) if m is not None]
        if pts:
            ax.plot(*zip(*pts), color="tab:red", marker="o", label="median")
            ax.legend(fontsize=8)
        if key == "first_plan_s":
            for size in sizes:
                rs = [r for r in rows if (r["agents"], r["tasks"]) == size]
                ok = sum(r["status"] == "solved" for r in rs)
                ax.annotate(f"{ok}/{len(rs)}", (size[1], 1.0), xycoords=("data", "axes fraction"),
                            xytext=(0, -12), textcoords="offset points", ha="center", fontsize=8)
        if key == "ratio":
            ax.axhline(1.0, color="grey", lw=0.8, ls="--")
        if key == "wall_s":
            limits = [max(r["time_limit"] for r in rows if (r["agents"], r["tasks"]) == size)
                      for size in sizes]
            ax.plot(xs, limits, color="grey", ls="--", marker="_", label="time limit")
            ax.legend(fontsize=8)
        ax.set_xscale("log")
        ax.set_xlim(min(xs) / 1.6, max(xs) * 1.6)
        if every and min(every) > 0 and max(every) / min(every) > 20:
            ax.set_yscale("log")
        ax.set_xticks(xs, [f"{a}x{t}" for a, t in sizes])
        ax.minorticks_off()
        ax.set_title(title, fontsize=10)
        ax.set_xlabel("AUVs x main tasks")
    fig.suptitle("planner on generated underwater missions (bench/bench_scale.py; "
                 "first panel: runs solved)", fontsize=11)
    fig.tight_layout()
    path.parent.mkdir(parents=True, exist_ok=True)
    tmp = path.with_name(path.stem + ".tmp" + path.suffix)
    fig.savefig(tmp, dpi=110)
    plt.close(fig)
    os.replace(tmp, path)


def main(argv: list[str] | None = None) -> int:
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("--sizes", default="5x6,10x30,20x60,40x120",
                    help="comma list of AUVSxTASKS (default 5x6,10x30,20x60,40x120)")
    ap.add_argument("--seeds", help="e.g. 1-5: for every size (default: per size, see above)")
    ap.add_argument("--time-limit", type=float,
                    help="seconds per run, every size (default: per size, see above)")
    ap.add_argument("--grace", type=float, default=60.0,
                    help="kill a run this long after its time limit (default 60)")
    ap.add_argument("--solve-args", default="", help="more options for planner solve")
    ap.add_argument("--workdir", help="keep missions, witnesses and plans here")
    ap.add_argument("--json", dest="json_path", help="write every run and the summary here")
    ap.add_argument("--plot", default=str(ROOT / "docs" / "bench-scale.png"),
                    help="figure to write (default docs/bench-scale.png)")
    ap.add_argument("--no-plot", action="store_true")
    ap.add_argument("--no-val", action="store_true", help="do not check plans with VAL")
    ap.add_argument("--no-warm-up", action="store_true",
                    help="skip the discarded first solve (the kernel is compiled already)")
    ap.add_argument("--from-json", nargs="+", metavar="FILE",
                    help="no runs: summarise and plot the runs of these --json files")
    args = ap.parse_args(argv)
    if args.from_json:
        import json

        rows = [r for p in args.from_json for r in json.loads(Path(p).read_text())["runs"]]
        rows.sort(key=lambda r: (r["tasks"], r["agents"], r["seed"]))
        print(HEADER)
        for r in rows:
            print(line(r))
        print_summary(summarise(rows))
        if not args.no_plot:
            plot(rows, Path(args.plot))
            print(f"plot: {args.plot}")
        return 0
    sizes = parse_sizes(args.sizes)
    extra = shlex.split(args.solve_args)
    with tempfile.TemporaryDirectory(prefix="bench-scale-") as tmp:
        folder = Path(args.workdir) if args.workdir else Path(tmp)
        folder.mkdir(parents=True, exist_ok=True)
        if not args.no_warm_up:
            t0 = time.monotonic()
            problem, _ = generate(5, 6, 1, folder)
            w = measure.warm_up(DOMAIN, problem)
            print(f"warm-up (discarded): 5x6 seed 1, {w['status']}, "
                  f"{time.monotonic() - t0:.1f} s", flush=True)
        rows: list[dict] = []
        print(HEADER, flush=True)
        for a, t in sizes:
            seeds_text, limit = DEFAULTS.get((a, t), ("1-3", 60.0))
            limit = args.time_limit if args.time_limit is not None else limit
            for seed in measure.parse_range(args.seeds or seeds_text):
                rows.append(run_one(a, t, seed, limit, folder, grace=args.grace, extra=extra,
                                    use_val=not args.no_val))
                print(line(rows[-1]), flush=True)
                if args.json_path:
                    measure.write_json(args.json_path, {"runs": rows})
    summary = summarise(rows)
    print_summary(summary)
    if args.json_path:
        measure.write_json(args.json_path, {"runs": rows, "summary": summary,
                                            "solve_args": args.solve_args})
    if not args.no_plot and rows:
        plot(rows, Path(args.plot))
        print(f"plot: {args.plot}")
    return 0


if __name__ == "__main__":
    sys.exit(main())
