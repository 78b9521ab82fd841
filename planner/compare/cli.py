"""The ``compare`` and ``benchmark`` commands, registered on the main parser.

``planner.cli.parser`` calls :func:`add_compare_parsers` with its subparsers; the
functions here are as thin as the rest of the command line: they parse
options and call :mod:`planner.compare.rows` and
:mod:`planner.compare.benchmark`.  Exit status: 0 when the genetic planner
(if asked) solved every problem with a valid plan, 1 otherwise, 2 for bad
input.
"""

from __future__ import annotations

import argparse
import sys

from planner import argtypes as t
from planner.errors import OptionError

EXIT_OK, EXIT_NEGATIVE = 0, 1


def _ga_options(args: argparse.Namespace) -> dict:
    return {k: v for k, v in (("population", args.population),
                              ("generations", args.generations),
                              ("extend", args.extend)) if v is not None}


def _planners(args: argparse.Namespace) -> list[str]:
    """The ``--planners`` list, refused before any run when a name is unknown
    (a known planner that is not installed still gets its table row)."""
    from planner.compare.runners import KNOWN_PLANNERS, parse_planners

    names = parse_planners(args.planners)
    unknown = [n for n in names if n not in KNOWN_PLANNERS and ":" not in n]
    if unknown:
        raise OptionError(f"--planners: unknown planner {', '.join(map(repr, unknown))}",
                           hint=f"known planners: {', '.join(KNOWN_PLANNERS)} "
                                "(or module:function)")
    if not names:
        raise OptionError("--planners: no planner named")
    return names


def cmd_compare(args: argparse.Namespace) -> int:
    from planner.compare.rows import compare
    from planner.compare.table import format_markdown, format_reasons, format_text, write_csv
    from planner.fileio import read_text

    for f in (args.domain, args.problem):
        read_text(f, "PDDL file")  # one wording for a missing file, as every command
    rows = compare(args.domain, args.problem, _planners(args), time_limit=args.time_limit,
                   seed=args.seed, ga_options=_ga_options(args))
    print(format_markdown(rows) if args.markdown else format_text(rows), end="")
    if not args.markdown and format_reasons(rows):
        print("\nnotes in full:\n" + format_reasons(rows), end="")
    if args.csv:
        write_csv(rows, args.csv)
        print(f"rows written to {args.csv}", file=sys.stderr)
    ours = [r for r in rows if r.planner == "genetic"]
    return EXIT_OK if all(r.accepted for r in ours) else EXIT_NEGATIVE


def _seeds(args: argparse.Namespace) -> list[int]:
    """``--seeds 1-10`` (as ``--instances``), or the one ``--seed``."""
    from planner.compare.benchmark import parse_range

    if args.seeds is None:
        return [args.seed]
    if args.seed_given:
        raise OptionError("--seed and --seeds both given", hint="--seed N is --seeds N")
    seeds = parse_range(args.seeds, "seed")
    if not seeds:
        raise OptionError("--seeds: no seed named", hint="write e.g. --seeds 1-10")
    return sorted(seeds)


class _SeedAction(argparse.Action):
    """``--seed N``, remembering that it was given (to refuse it with ``--seeds``)."""

    def __call__(self, parser, namespace, values, option_string=None) -> None:
        setattr(namespace, self.dest, values)
        namespace.seed_given = True


def cmd_benchmark(args: argparse.Namespace) -> int:
    from planner.compare import benchmark as bm
    from planner.compare import scores

    planners = _planners(args)
    seeds = _seeds(args)
    best_known = scores.read_best_known(args.best_known) if args.best_known else None
    numbers = bm.parse_range(args.instances)
    instances = bm.find_instances(args.dir, numbers)
    if not instances:
        held = sorted({i.number for i in bm.find_instances(args.dir)})
        raise OptionError(
            f"no instance of {args.dir!r} is selected"
            + (f" by --instances {args.instances}" if numbers else ""),
            hint=f"the folder holds instances {held[0]}-{held[-1]}" if held else
            "instances are the files instances/instance-N.pddl of each domain folder")
    total = len(bm.plan_runs(instances, planners, seeds))
    seen = [0]

    def progress(run: "bm.Run", skipped: bool) -> None:
        seen[0] += 1
        if not args.quiet:
            r = run.row
            what = "already in CSV" if skipped else (
                f"{r.status}" + ("" if r.first_seconds is None else
                                 f", first plan {r.first_seconds:.2f} s")
                + ("" if r.actions is None else f", {r.actions} actions"))
            seed = "" if run.seed is None else f" seed {run.seed}"
            print(f"[{seen[0]}/{total}] {run.domain} {run.instance} {r.planner}{seed}: {what}",
                  file=sys.stderr)

    from planner.cluster import ClusterLost

    try:
        runs = bm.run_benchmark(args.dir, planners, args.out, numbers=numbers,
                                time_limit=args.time_limit, seeds=seeds,
                                ga_options=_ga_options(args), progress=progress,
                                scheduler=args.scheduler)
    except ClusterLost as err:
        kept = len(bm.read_runs(f"{args.out}/runs.csv"))
        raise ClusterLost(f"{err.message}: {kept} runs are kept in {args.out}/runs.csv",
                          hint="run the same command again to resume (finished runs "
                               "are not run again)") from err
    summary = bm.summarize(runs, best_known)
    spreads = scores.seed_spreads(runs)
    bm.write_summary(summary, args.out, spreads)
    plots = [] if args.no_plots else bm.plot(runs, args.out, summary)
    print(bm.format_summary(summary), end="")
    print(bm.format_spreads(spreads), end="")
    print(f"runs: {args.out}/runs.csv; summary: {args.out}/summary.csv, summary.md, "
          "spread.csv" + (f"; plots: {', '.join(p.name for p in plots)}" if plots else ""),
          file=sys.stderr)
    return EXIT_OK


def _common(p: argparse.ArgumentParser) -> None:
    from planner.compare.runners import KNOWN_PLANNERS

    p.add_argument("--planners", help="comma-separated planners among "
                   f"{','.join(KNOWN_PLANNERS)} (or module:function); default: genetic and "
                   "every engine installed")
    p.add_argument("--time-limit", type=t.SECONDS, default=60.0,
                   help="seconds per planner run; a run still going 10 s later is killed, "
                        "the genetic planner's with its last plan (default 60)")
    p.add_argument("--seed", type=t.SEED, default=0, action=_SeedAction,
                   help="seed of the genetic planner and LPG-td (default 0)")
    p.set_defaults(seed_given=False)
    p.add_argument("--population", type=t.POPULATION,
                   help="genetic planner: individuals (default 200)")
    p.add_argument("--generations", type=t.GENERATIONS,
                   help="genetic planner: generations (default 500)")
    p.add_argument("--extend", choices=("none", "plan", "limit"),
                   help="genetic planner, past its generations: stop (none), go on until "
                        "a plan (plan), or improve until the time limit (limit, the default); "
                        "none makes a seeded run repeatable whatever the machine's speed")


def add_compare_parsers(sub: "argparse._SubParsersAction") -> None:
    """Register ``compare`` and ``benchmark`` on the ``planner`` subparsers."""
    p = sub.add_parser("compare", help="run several planners on one problem, table of "
                                       "validated results")
    p.add_argument("domain", help="PDDL domain file")
    p.add_argument("problem", help="PDDL problem file")
    _common(p)
    p.add_argument("--csv", help="also write the rows to this CSV file")
    p.add_argument("--markdown", action="store_true", help="print a Markdown table")
    p.set_defaults(func=cmd_compare)

    p = sub.add_parser("benchmark", help="run planners over folders of IPC instances; CSV, "
                                         "summary and plots (resumes from its CSV)")
    p.add_argument("dir", help="a folder with domain.pddl and instances/instance-N.pddl, "
                               "or a folder of such folders")
    _common(p)
    p.add_argument("--instances", help="instance numbers, e.g. 1-10 or 1,3,5-7 (default all)")
    p.add_argument("--seeds", help="seeds, e.g. 1-10 or 1,3,5-7: each planner that takes a "
                                   "seed (genetic, lpg) runs once per seed, the others once "
                                   "(default: --seed)")
    p.add_argument("--best-known", metavar="FILE",
                   help="CSV of best known costs (columns domain,instance,cost): the IPC "
                        "quality score's reference where it is below the best plan found")
    p.add_argument("--out", default="benchmark-results",
                   help="folder for runs.csv, summary.csv/md and plots (default "
                        "benchmark-results)")
    p.add_argument("--no-plots", action="store_true", help="skip the plots")
    p.add_argument("--quiet", action="store_true", help="no progress lines")
    p.add_argument("--scheduler", help="Dask scheduler address, tcp://HOST:PORT: the runs go "
                                       "to its workers, each killed at its time limit there "
                                       "(default: one after the other, here)")
    p.set_defaults(func=cmd_benchmark)
