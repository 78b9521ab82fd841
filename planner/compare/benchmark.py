"""Sweeping planners over folders of IPC instances: runs, summary, plots.

Layout read: a *domain folder* holds ``domain.pddl`` and
``instances/instance-N.pddl`` (the layout of the shared IPC benchmarks); the
folder given is a domain folder or a folder of them.  A sweep makes one run
per planner, instance and seed (:func:`plan_runs`: a planner that takes no
seed runs once per instance).  Every run is appended to ``runs.csv`` as
soon as it ends, so a sweep that is stopped resumes where it was: runs
already in the CSV are not run again.

Each run records three times (:class:`~planner.compare.rows.Row`): the
first plan, the plan returned, and the process's wall time; the genetic
planner is anytime, so its first plan comes long before the limit it
returns at, and the tables and the solved-against-time plot use the
first-plan time.

The summary, per planner and domain: runs (instances x seeds) and those
solved with a plan the validators accept, coverage (solved over the runs
the planner could make: "n/a" when it supports none or is not installed),
the median and interquartile range of the first-plan time of those runs,
the IPC quality and agile scores (:mod:`planner.compare.scores`), and
quality ratios per instance against the best plan any planner found for
it, ``best / ours`` for plan length, makespan and metric (1 = as good as
the best, lower = worse; averaged over the planner's accepted runs; metrics
are taken as minimised, the IPC convention of these domains).  Per
instance, over the seeds: :func:`planner.compare.scores.seed_spreads`.
"""

from __future__ import annotations

import csv
import os
import re
import statistics
import tempfile
from collections import Counter, defaultdict
from dataclasses import dataclass
from pathlib import Path
from typing import Any, Callable, Iterable, Sequence

from planner.compare import scores
from planner.compare.rows import Judge, Row
from planner.compare.runners import RunResult, RunStatus, run_planner, takes_seed
from planner.compare.table import csv_value, row_from_record
from planner.errors import InputFileError, PlannerError, SourceSpan
from planner.fileio import atomic_output

RUN_COLUMNS = ("domain", "instance", "planner", "seed", "status", "valid", "val_valid",
               "seconds", "actions", "makespan", "metric", "note", "reader", "first_seconds",
               "final_seconds", "wall_seconds")
SUMMARY_COLUMNS = ("domain", "planner", "instances", "seeds", "runs", "solved", "coverage",
                   "first_median", "first_iqr", "quality_score", "agile_score",
                   "length_ratio", "makespan_ratio", "metric_ratio")
_INSTANCE = re.compile(r"instance-(\d+)\.pddl$")
#: statuses of runs a planner could not attempt: they do not count in coverage
_NOT_RUN = frozenset({RunStatus.UNSUPPORTED.value, RunStatus.NOT_INSTALLED.value})
#: the line under every summary table
RATIO_NOTE = ("ratios: the best plan any planner found / this planner's (1 = as good as the "
              "best, lower = worse); coverage n/a: the planner supports no instance here; "
              "first: seconds to the first valid plan; scores: IPC quality (best cost / "
              "cost) and IPC 2014 agile (1 / (1 + log10(T / T*)), T >= 1 s), summed over "
              "instances, per seed averaged over seeds; unsolved 0")


@dataclass(frozen=True)
class Instance:
    domain: str          # the domain folder's name
    number: int
    domain_file: Path
    problem_file: Path


@dataclass(frozen=True)
class Run:
    """One line of ``runs.csv``; ``seed`` None for a planner that takes none."""

    domain: str
    instance: int
    row: Row
    seed: int | None = None

    @property
    def key(self) -> tuple[str, int, str, int | None]:
        return (self.domain, self.instance, self.row.planner, self.seed)


def parse_range(text: str | None, what: str = "instance") -> set[int] | None:
    """``"1-3,7"`` -> {1, 2, 3, 7}; None or "" -> None (all instances).
    ``what`` names the numbers in the error (``instance``, ``seed``)."""
    if not text:
        return None
    out: set[int] = set()
    for part in text.split(","):
        part = part.strip()
        m = re.fullmatch(r"(\d+)(?:\s*-\s*(\d+))?", part)
        if m is None:
            raise PlannerError(f"bad {what} range {part!r}: write e.g. 1-10 or 1,3,5-7")
        lo, hi = int(m.group(1)), int(m.group(2) or m.group(1))
        if hi < lo:
            raise PlannerError(f"bad {what} range {part!r}: {hi} < {lo}")
        out.update(range(lo, hi + 1))
    return out


def plan_runs(instances: Sequence[Instance], planners: Sequence[str],
              seeds: Sequence[int]) -> list[tuple[Instance, str, int | None]]:
    """The runs of a sweep, in the order they are made: per instance, per
    planner, per seed; a planner that takes no seed
    (:func:`~planner.compare.runners.takes_seed`) once, with seed None."""
    return [(inst, planner, seed) for inst in instances for planner in planners
            for seed in (seeds if takes_seed(planner) else (None,))]


def find_instances(folder: str | os.PathLike[str], numbers: set[int] | None = None) -> list[Instance]:
    """The instances of a domain folder or of a folder of domain folders, sorted."""
    root = Path(folder)
    if (root / "domain.pddl").is_file():
        domains = [root]
    elif root.is_dir():
        domains = sorted(p for p in root.iterdir() if (p / "domain.pddl").is_file())
    else:
        raise PlannerError(f"no such folder: {str(root)!r}")
    if not domains:
        raise PlannerError(f"{str(root)!r} holds no domain.pddl, nor folders that do")
    out = []
    for d in domains:
        for p in (d / "instances").glob("instance-*.pddl"):
            m = _INSTANCE.search(p.name)
            if m and (numbers is None or int(m.group(1)) in numbers):
                out.append(Instance(d.name, int(m.group(1)), d / "domain.pddl", p))
    return sorted(out, key=lambda i: (i.domain, i.number))


def read_runs(path: str | os.PathLike[str]) -> list[Run]:
    """The runs of a ``runs.csv``; [] when it does not exist.

    One written before the seeds and the anytime times (no ``seed`` or
    ``first_seconds`` column) is refused: its genetic runs' times are their
    limits, and which seed they ran is unknown, so resuming would mix two
    kinds of rows.  A line that does not read is an
    :class:`~planner.errors.InputFileError` at its file:line.
    """
    p = Path(path)
    if not p.is_file():
        return []
    with open(p, newline="", encoding="utf-8") as fh:
        reader = csv.DictReader(fh)
        missing = [c for c in RUN_COLUMNS if c not in (reader.fieldnames or RUN_COLUMNS)]
        if missing:
            raise InputFileError(
                f"{p} was written by an older planner benchmark: no column "
                f"{', '.join(missing)}", span=SourceSpan(str(p), 1, 1),
                hint="its genetic runs' times are their time limits, not first plans, and "
                     "their seed is unknown; move it away or give another --out "
                     "to run the sweep again")
        out = []
        for rec in reader:
            try:
                seed = None if rec["seed"] in ("", None) else int(rec["seed"])
                out.append(Run(rec["domain"], int(rec["instance"]), row_from_record(rec), seed))
            except (ValueError, TypeError, KeyError) as exc:
                raise InputFileError(f"a run that does not read ({exc})",
                                     span=SourceSpan(str(p), reader.line_num, 1),
                                     hint="a sweep stopped while writing leaves a cut "
                                          "last line: delete it to rerun that run") from None
        return out


def _check_header(path: Path) -> None:
    """Refuse to append to a ``runs.csv`` of other columns (another version's):
    the rows would land under the wrong headers."""
    if not path.is_file() or path.stat().st_size == 0:
        return
    with open(path, newline="", encoding="utf-8") as fh:
        header = next(csv.reader(fh), [])
    if tuple(header) != RUN_COLUMNS:
        raise PlannerError(f"{path} holds runs of other columns ({', '.join(header)}); "
                           "choose another --out folder, or move it away")


def _trim_partial_line(path: Path) -> None:
    """Cut a last line left half-written by a kill, so that the next row
    starts on a line of its own."""
    if path.is_file() and path.stat().st_size:
        data = path.read_bytes()
        if not data.endswith(b"\n"):
            with path.open("r+b") as fh:
                fh.truncate(data.rfind(b"\n") + 1)


def _append(path: Path, run: Run) -> None:
    new = not path.is_file() or path.stat().st_size == 0
    rec = {"domain": run.domain, "instance": str(run.instance),
           "seed": "" if run.seed is None else str(run.seed),
           **{c: csv_value(getattr(run.row, c)) for c in Row.columns()}}
    with open(path, "a", newline="", encoding="utf-8") as fh:
        w = csv.DictWriter(fh, fieldnames=RUN_COLUMNS, lineterminator="\n")
        if new:
            w.writeheader()
        w.writerow(rec)
        fh.flush()
        os.fsync(fh.fileno())


@dataclass(frozen=True)
class RunSpec:
    """One run to do, self-contained, so that a Dask worker elsewhere can do
    it: the planner, the instance, its files' paths and texts (a worker
    without the files at those paths gets copies, :func:`execute`) and the
    run's options; ``seed`` None for a planner that takes none."""

    planner: str
    instance: Instance
    domain_text: str
    problem_text: str
    time_limit: float
    seed: int | None
    ga_options: dict | None = None

    @property
    def key(self) -> tuple[str, int, str, int | None]:
        return (self.instance.domain, self.instance.number, self.planner, self.seed)


def execute(spec: RunSpec) -> RunResult:
    """Do one run where this is called (here, or in a Dask worker): the
    planner in a child process killed at its wall limit
    (:func:`~planner.compare.runners.run_planner`).  The files are used
    where they are when they hold the spec's texts; else copies, with the
    same names, in a temporary folder."""
    inst = spec.instance
    if _holds(inst.domain_file, spec.domain_text) and _holds(inst.problem_file,
                                                             spec.problem_text):
        return run_planner(spec.planner, inst.domain_file, inst.problem_file,
                           time_limit=spec.time_limit, seed=spec.seed or 0,
                           ga_options=spec.ga_options)
    with tempfile.TemporaryDirectory(prefix="planner-bench-") as tmp:
        dom = Path(tmp) / inst.domain_file.name
        prob = Path(tmp) / "instances" / inst.problem_file.name
        prob.parent.mkdir()
        dom.write_text(spec.domain_text, encoding="utf-8")
        prob.write_text(spec.problem_text, encoding="utf-8")
        return run_planner(spec.planner, dom, prob, time_limit=spec.time_limit,
                           seed=spec.seed or 0, ga_options=spec.ga_options)


def _holds(path: Path, text: str) -> bool:
    try:
        return path.read_text(encoding="utf-8") == text
    except (OSError, UnicodeDecodeError):
        return False


def run_benchmark(folder: str | os.PathLike[str], planners: Sequence[str], out_dir: str | os.PathLike[str],
                  *, numbers: set[int] | None = None, time_limit: float = 60.0, seed: int = 0,
                  seeds: Sequence[int] | None = None,
                  ga_options: dict | None = None, use_val: bool = True,
                  progress: Callable[[Run, bool], None] | None = None,
                  scheduler: Any = None) -> list[Run]:
    """Run every planner on every instance, with every seed (``seeds``, else
    ``seed`` alone), that is not yet in ``out_dir/runs.csv``.

    Returns all runs of the CSV (old and new) for the instances, planners
    and seeds asked, in the order :func:`plan_runs` makes them.
    ``progress(run, skipped)`` is called after each run or skip.
    ``scheduler``: a Dask scheduler address (``tcp://host:port``) or
    ``distributed.Client``; the runs then go to its workers
    (:func:`planner.cluster.map_on_dask`), each still a child process
    killed at its wall limit there, and come back here to be validated and
    stored as they end.  None: one after the other, here.

    Raises
    ------
    PlannerError: the folder holds no instance, ``runs.csv`` has other
        columns, or the scheduler cannot be reached;
        :class:`planner.cluster.ClusterLost` when it is lost mid-sweep (the
        runs that came back are stored: run again to resume).
    """
    out = Path(out_dir)
    out.mkdir(parents=True, exist_ok=True)
    csv_path = out / "runs.csv"
    _trim_partial_line(csv_path)
    done = {r.key: r for r in read_runs(csv_path)}   # refuses a runs.csv of before the seeds
    _check_header(csv_path)
    runs = plan_runs(find_instances(folder, numbers), planners,
                     [seed] if seeds is None else seeds)
    keys = [(inst.domain, inst.number, p, s) for inst, p, s in runs]
    for key in keys:
        if key in done and progress:
            progress(done[key], True)
    todo = [_spec(inst, p, time_limit, s, ga_options) for (inst, p, s), key in zip(runs, keys)
            if key not in done]
    left = Counter(s.instance for s in todo)
    judges: dict[Instance, Judge] = {}

    def finished(spec: RunSpec, result: RunResult) -> None:
        inst = spec.instance
        if inst not in judges:   # grounds the problem once for all its planners
            judges[inst] = Judge(inst.domain_file, inst.problem_file, use_val=use_val)
        rec = Run(inst.domain, inst.number, judges[inst].row(result), spec.seed)
        left[inst] -= 1
        if not left[inst]:
            del judges[inst]
        _append(csv_path, rec)
        done[rec.key] = rec
        if progress:
            progress(rec, False)

    if scheduler is None:
        for spec in todo:
            finished(spec, execute(spec))
    elif todo:
        from planner.cluster import map_on_dask

        map_on_dask(execute, todo, scheduler, finished)
    return [done[k] for k in keys if k in done]


def _spec(inst: Instance, planner: str, time_limit: float, seed: int | None,
          ga_options: dict | None) -> RunSpec:
    return RunSpec(planner, inst, inst.domain_file.read_text(encoding="utf-8"),
                   inst.problem_file.read_text(encoding="utf-8"), time_limit, seed,
                   ga_options)


# ----------------------------------------------------------------- summary
def _quality(runs: Iterable[Run], attr: str) -> dict[tuple[str, int], float]:
    """Best (lowest) value of ``attr`` per instance over accepted runs."""
    best: dict[tuple[str, int], float] = {}
    for r in runs:
        v = getattr(r.row, attr)
        if r.row.accepted and v is not None:
            k = (r.domain, r.instance)
            best[k] = min(best.get(k, v), v)
    return best


def ratio(best: float, ours: float) -> float:
    """best / ours, 1 when both are 0 (an empty plan for a goal already true)."""
    if ours == 0:
        return 1.0
    return best / ours


def instance_ratios(runs: Sequence[Run], attr: str) -> dict[tuple[str, int, str, int | None], float]:
    """best / ours of ``attr`` for each accepted run, keyed by run key."""
    best = _quality(runs, attr)
    out = {}
    for r in runs:
        v = getattr(r.row, attr)
        if r.row.accepted and v is not None:
            out[r.key] = ratio(best[(r.domain, r.instance)], v)
    return out


def summarize(runs: Sequence[Run],
              best_known: dict[tuple[str, int], float] | None = None) -> list[dict[str, object]]:
    """One summary record per (domain, planner), in SUMMARY_COLUMNS.

    ``best_known``: costs per (domain, instance) that the quality score's
    reference may not exceed (:func:`planner.compare.scores.read_best_known`).
    """
    ratios = {a: instance_ratios(runs, a) for a in ("actions", "makespan", "metric")}
    ipc = scores.domain_scores(runs, best_known)
    groups: dict[tuple[str, str], list[Run]] = defaultdict(list)
    for r in runs:
        groups[(r.domain, r.row.planner)].append(r)
    out = []
    for (domain, planner), rs in sorted(groups.items()):
        ok = [r for r in rs if r.row.accepted]
        tried = [r for r in rs if r.row.status not in _NOT_RUN]
        first = scores.spread([r.row.first_seconds for r in ok
                               if r.row.first_seconds is not None])

        def mean(attr: str) -> float | None:
            vals = [ratios[attr][r.key] for r in ok if r.key in ratios[attr]]
            return round(statistics.fmean(vals), 4) if vals else None

        instances = {r.instance for r in rs}
        out.append({"domain": domain, "planner": planner, "instances": len(instances),
                    "seeds": max(sum(r.instance == n for r in rs) for n in instances),
                    "runs": len(rs), "solved": len(ok),
                    "coverage": round(len(ok) / len(tried), 4) if tried else None,
                    "first_median": None if first is None else round(first["median"], 3),
                    "first_iqr": None if first is None else round(first["iqr"], 3),
                    "quality_score": ipc[(domain, planner)].quality,
                    "agile_score": ipc[(domain, planner)].agile,
                    "length_ratio": mean("actions"), "makespan_ratio": mean("makespan"),
                    "metric_ratio": mean("metric")})
    return out


def write_summary(summary: Sequence[dict[str, object]], out_dir: str | os.PathLike[str],
                  spreads: Sequence[dict[str, object]] | None = None) -> tuple[Path, Path]:
    """``summary.csv`` and ``summary.md`` in ``out_dir``; with ``spreads``
    (:func:`planner.compare.scores.seed_spreads`) also ``spread.csv``, and
    the per-instance table below the summary in ``summary.md``."""
    out = Path(out_dir)
    csv_path, md_path = out / "summary.csv", out / "summary.md"
    _write_records(csv_path, SUMMARY_COLUMNS, summary)
    text = format_summary(summary, markdown=True)
    if spreads is not None:
        _write_records(out / "spread.csv", scores.SPREAD_COLUMNS, spreads)
        text += "\n" + format_spreads(spreads, markdown=True)
    with atomic_output(md_path) as fh:
        fh.write(text)
    return csv_path, md_path


def _write_records(path: Path, columns: Sequence[str],
                   records: Sequence[dict[str, object]]) -> None:
    with atomic_output(path) as fh:
        w = csv.DictWriter(fh, fieldnames=columns, lineterminator="\n")
        w.writeheader()
        for rec in records:
            w.writerow({k: csv_value(v) for k, v in rec.items()})


def _table(head: Sequence[str], body: Sequence[Sequence[str]], notes: Sequence[str],
           markdown: bool) -> str:
    if markdown:
        lines = ["| " + " | ".join(head) + " |", "|" + "|".join("---" for _ in head) + "|"]
        lines += ["| " + " | ".join(b) + " |" for b in body]
        return "\n".join(lines + [""] + list(notes)) + "\n"
    widths = [max(len(x) for x in col) for col in zip(head, *body)]
    fmt = lambda cs: "  ".join(c.ljust(w) for c, w in zip(cs, widths)).rstrip()
    return "\n".join([fmt(head), fmt(["-" * w for w in widths])] + [fmt(b) for b in body]
                     + list(notes)) + "\n"


def format_summary(summary: Sequence[dict[str, object]], *, markdown: bool = False) -> str:
    """The summary as an aligned text table, or Markdown."""
    head = list(SUMMARY_COLUMNS)
    body = [[("n/a" if c == "coverage" else "-") if rec[c] is None else str(rec[c])
             for c in head] for rec in summary]
    return _table(head, body, [RATIO_NOTE], markdown)


#: the line under every table of seeds
SPREAD_NOTE = ("per instance over the seeds (one run for a planner without a seed): solved "
               "runs / runs; cost (the metric, else the makespan or plan length) and first-"
               "plan seconds of the solved runs: median, IQR (Q3 - Q1), best, worst")


def format_spreads(spreads: Sequence[dict[str, object]], *, markdown: bool = False) -> str:
    """The per-instance table of seeds: solved out of runs, then the cost and
    the first-plan time as ``median (IQR) best-worst``."""
    def cell(rec: dict[str, object], name: str) -> str:
        if rec[f"{name}_median"] is None:
            return "-"
        return (f"{rec[f'{name}_median']:g} ({rec[f'{name}_iqr']:g}) "
                f"{rec[f'{name}_best']:g}-{rec[f'{name}_worst']:g}")

    head = ["domain", "instance", "planner", "solved", "cost: median (IQR) best-worst",
            "first (s): median (IQR) best-worst"]
    body = [[str(r["domain"]), str(r["instance"]), str(r["planner"]),
             f"{r['solved']}/{r['seeds']}", cell(r, "cost"), cell(r, "first")]
            for r in spreads]
    return _table(head, body, [SPREAD_NOTE], markdown)


# ------------------------------------------------------------------- plots
def _save(fig, ax, path: Path) -> Path:
    """Finish a figure and write it atomically (never a half-written PNG);
    the legend lists only what was drawn."""
    import matplotlib.pyplot as plt

    if ax.get_legend_handles_labels()[0]:
        ax.legend()
    fig.tight_layout()
    with atomic_output(path, "wb") as fh:
        fig.savefig(fh, format="png", dpi=110)
    plt.close(fig)
    return path


def plot(runs: Sequence[Run], out_dir: str | os.PathLike[str],
         summary: Sequence[dict[str, object]] | None = None) -> list[Path]:
    """``solved_vs_time.png`` and ``makespan_ratio.png`` (and ``scores.png``
    given the ``summary``); [] without matplotlib.

    The first is the number of instances with an accepted first plan within
    t seconds, per planner (all domains; a run counts 1 / the planner's
    seeds of its instance, so a planner with seeds is on the scale of one
    without); the second, per
    instance, each planner's best / ours makespan ratio (one point per
    seed); the third the IPC scores per domain
    (:func:`planner.compare.scores.plot_scores`).
    """
    try:
        import matplotlib

        matplotlib.use("Agg")
        import matplotlib.pyplot as plt
        from matplotlib.ticker import MaxNLocator
    except ImportError:
        return []
    out = Path(out_dir)
    planners = list(dict.fromkeys(r.row.planner for r in runs))
    paths = []

    fig, ax = plt.subplots(figsize=(7, 4.5))
    per_instance = defaultdict(int)   # a planner's runs of an instance: its seeds
    for r in runs:
        per_instance[(r.domain, r.instance, r.row.planner)] += 1
    for p in planners:
        # each run counts 1 / its seeds: instances solved, averaged over the seeds
        pts = sorted((_first(r.row), 1 / per_instance[(r.domain, r.instance, p)])
                     for r in runs if r.row.planner == p and r.row.accepted)
        if pts:
            ys = [0.0]
            for _, w in pts:
                ys.append(ys[-1] + w)
            ax.step([0.0] + [t for t, _ in pts], ys, where="post", label=p)
    ax.set_xlabel("time to the first valid plan (s)")
    ax.set_ylabel("instances solved (mean over seeds)")
    ax.yaxis.set_major_locator(MaxNLocator(integer=True))   # counts: whole numbers
    ax.set_title("Solved instances against first-plan time")
    ax.grid(alpha=0.3)
    paths.append(_save(fig, ax, out / "solved_vs_time.png"))

    ratios = instance_ratios(runs, "makespan")
    instances = sorted({(r.domain, r.instance) for r in runs})
    index = {k: i for i, k in enumerate(instances)}
    fig, ax = plt.subplots(figsize=(max(7, 0.35 * len(instances) + 2), 4.5))
    for p in planners:
        xs = [index[(k[0], k[1])] for k in ratios if k[2] == p]
        ys = [ratios[k] for k in ratios if k[2] == p]
        if xs:
            ax.plot(xs, ys, "o", label=p, alpha=0.8)
    ax.set_xticks(range(len(instances)))
    ax.set_xticklabels([f"{d} {n}" for d, n in instances], rotation=70, fontsize=7)
    ax.set_ylim(0, 1.05)
    ax.set_ylabel("best makespan / makespan (higher is better)")
    ax.set_title("Makespan ratio per instance (1 = the best found, lower = longer)")
    ax.grid(alpha=0.3)
    paths.append(_save(fig, ax, out / "makespan_ratio.png"))
    if summary:
        drawn = scores.plot_scores(summary, out / "scores.png")
        if drawn is not None:
            paths.append(drawn)
    return paths


def _first(row: Row) -> float:
    """A run's first-plan time (its time for a row of before the column)."""
    return row.first_seconds if row.first_seconds is not None else (row.seconds or 0.0)
