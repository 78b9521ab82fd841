"""``planner solve --objective pareto``: the front's files, table, JSON and chart.

Kept apart from :mod:`planner.cli.solve` (which calls :func:`solve_front`
for that objective) because it answers with many plans: every plan of the
front, validated by :func:`planner.api.front.solve_front`, is written as
``PLAN-1``, ``PLAN-2``, ... (atomically, by ``-o PLAN``; sorted by the first
objective), and the table of their objective values says which file is
which.  Exit 0 when the front holds a valid plan, 1 when none was found.
"""

from __future__ import annotations

import argparse
import json
import sys
import time

from planner.errors import OptionError

DEFAULT_FRONT_SIZE = 20


def _weights(text: str) -> tuple[tuple[float, float], ...]:
    """``--weighted-points``' pairs ("1:0,0.5:0.5"); empty: the default five."""
    from planner.api.front import DEFAULT_WEIGHTS

    if not text:
        return DEFAULT_WEIGHTS
    out = []
    for item in text.split(","):
        try:
            wt, we = (float(x) for x in item.split(":"))
        except ValueError:
            raise OptionError(f"--weighted-points: bad weight pair {item!r}",
                              hint="pairs W_TIME:W_ENERGY separated by commas, e.g. 1:0,0.5:0.5") \
                from None
        if wt < 0 or we < 0 or wt + we == 0:
            raise OptionError(f"--weighted-points: weights must be >= 0, not both 0: {item!r}")
        out.append((wt, we))
    return tuple(out)


def _fmt(v: float | None) -> str:
    return "-" if v is None else f"{v:.6g}"


def solve_front(args: argparse.Namespace, run, loaded, config, progress) -> int:
    """Search, validate and report the front (``run``: the CLI's
    :class:`planner.cli.wall.SolveRun`, whose deadline bounds the search)."""
    from planner.api import front as fr
    from planner.ga.search.front import check_objectives
    from planner.plans.planfile import format_plan, write_plan

    names = check_objectives(loaded.task, tuple((args.objectives or "makespan,energy").split(",")))
    weights = _weights(args.weighted_points) if args.weighted_points is not None else ()
    if run.deadline is not None:
        # 15 % is kept for scheduling and validating the plans after the searches; the
        # front and each weighted run share the rest equally.  (Should the wall still
        # come first, it answers as for one plan: none reported, exit 1.)
        left = max(1e-3, (0.85 * (run.deadline - time.monotonic()) - 0.3) / (1 + len(weights)))
        config = config.with_(time_limit=left if config.time_limit is None
                              else min(left, config.time_limit))
    run.search_started = time.monotonic()
    try:
        out = fr.solve_front(loaded, config, names, seed=args.seed, callback=progress,
                             max_plans=args.front_size or DEFAULT_FRONT_SIZE)
    finally:
        progress.close()
    points = fr.weighted_points(loaded, config, names, weights, seed=args.seed) if weights else ()
    F = [p.values for p in out.plans]
    got = [p for p in points if p.values is not None]
    cmp = fr.comparison(F, [p.values for p in got]) if F and got else None
    if args.front_plot and F:
        from planner.report.front import front_plot, objective_labels

        front_plot(names, F, args.front_plot,
                   labels=objective_labels(loaded.task, names, config.energy_fluent),
                   weighted=[(f"{p.w_time:g}:{p.w_energy:g}", p.values) for p in got],
                   title=f"{loaded.task.problem_name}: Pareto front, seed {args.seed}")
    files = [f"{args.output}-{k + 1}" if args.output else None for k in range(len(out.plans))]

    def output() -> int:
        for p, f in zip(out.plans, files):
            if f:
                write_plan(p.plan, f)
        seconds = time.monotonic() - run.started    # solve's clock: from the process start
        if args.json:
            _json(out, names, files, points, cmp, seconds)
        else:
            _table(out, names, files, points, cmp, format_plan, seconds)
        return 0 if out.solved else 1

    return run.answer(output)


def _json(out, names, files, points, cmp, seconds: float) -> None:
    """``seconds``: the whole run, from the process start (as ``solve``'s);
    ``search_seconds``, ``polish_seconds`` and a weighted run's ``seconds``
    are lengths."""
    s = out.search
    data = {
        "status": "solved" if out.solved else "unsolved",
        "objectives": list(names),
        "front": [{"plan": k + 1, "file": f, "valid": p.validation.valid,
                   "actions": len(p.plan.steps), **dict(zip(names, p.values))}
                  for k, (p, f) in enumerate(zip(out.plans, files))],
        "dropped": out.dropped,
        "generations": s.generations, "evaluations": s.evaluations,
        "seconds": round(seconds, 3),
        "search_seconds": round(s.seconds - s.polish_seconds, 3),
        "polish_seconds": round(s.polish_seconds, 3),
        "seed": out.seed, "stop_reason": s.stop_reason,
    }
    if points:
        data["weighted"] = [{"w_time": p.w_time, "w_energy": p.w_energy,
                             "valid": p.values is not None, "seconds": round(p.seconds, 3),
                             **(dict(zip(names, p.values)) if p.values else {})}
                            for p in points]
    if cmp is not None:
        data["comparison"] = cmp
    print(json.dumps(data, indent=2))


def _table(out, names, files, points, cmp, format_plan, seconds: float) -> None:
    s = out.search
    print(f"; pareto front of {', '.join(names)}: {len(out.plans)} valid plans, "
          f"{s.generations} generations, {seconds:.2f} s, seed {out.seed}"
          + (f" ({out.dropped} refused by the validator, not reported)" if out.dropped else ""))
    head = ["plan"] + list(names) + ["actions"] + (["file"] if files and files[0] else [])
    rows = [[str(k + 1)] + [_fmt(v) for v in p.values] + [str(len(p.plan.steps))]
            + ([f] if f else []) for k, (p, f) in enumerate(zip(out.plans, files))]
    _print_rows(head, rows)
    if points:
        print("; weighted-sum runs (--objective weighted, same settings and seed)")
        head = ["w_time:w_energy"] + list(names) + ["covered", "seconds"]
        cov = iter(cmp["covered"]) if cmp else iter(())
        rows = [[f"{p.w_time:g}:{p.w_energy:g}"]
                + ([_fmt(v) for v in p.values] if p.values else ["-"] * len(names))
                + [("yes" if next(cov) else "no") if p.values else "-", f"{p.seconds:.2f}"]
                for p in points]
        _print_rows(head, rows)
    if cmp is not None:
        print(f"; hypervolume (reference {', '.join(_fmt(v) for v in cmp['reference'])}): "
              f"front {cmp['front_hypervolume']:.6g}, weighted-sum plans "
              f"{cmp['points_hypervolume']:.6g}")
    if out.plans and not files[0]:
        for k, p in enumerate(out.plans):
            print(f"; plan {k + 1}")
            print(format_plan(p.plan), end="")


def _print_rows(head: list[str], rows: list[list[str]]) -> None:
    width = [max(len(r[i]) for r in [head] + rows) for i in range(len(head))]
    for r in [head] + rows:
        print("  ".join(c.rjust(w) if i else c.ljust(w)
                        for i, (c, w) in enumerate(zip(r, width))).rstrip(), file=sys.stdout)
