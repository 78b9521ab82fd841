"""IPC scores and seed spreads of a benchmark's runs.

The planning competitions rank planners per domain by a score summed over
its instances; two of them are computed here, on the runs whose plan the
validators accept (:attr:`planner.compare.rows.Row.accepted`; any other run
scores 0):

- **quality** (IPC 2008 onwards, the satisficing tracks): ``C* / C`` for a
  plan of cost ``C``, where ``C*`` is the reference cost of the instance:
  the cheapest accepted plan of the sweep (every planner, every seed), or
  the best known cost of ``--best-known`` when that is lower.  The cost is
  the problem's metric, else the makespan (the number of steps of a
  sequential plan): :attr:`~planner.compare.rows.Row.cost`; metrics are
  taken as minimised, the convention of the IPC domains.
- **agile** (IPC 2014, agile track): ``1 / (1 + log10(T / T*))`` for a
  first plan at ``T`` seconds, where ``T*`` is the earliest first plan of
  any planner on the instance and times under 1 s count as 1 s (so a plan
  within 1 s scores 1).  The competition measured CPU time to the planner's
  answer; here ``T`` is the first-plan time of the run
  (:attr:`~planner.compare.rows.Row.first_seconds`), which for an anytime
  planner is what the agile track asks (its planners stopped at their first
  plan).  IPC 2018's agile track used ``1 - log(T) / log(300)`` instead.

A planner run with several seeds is scored per seed and the per-seed sums
averaged: per instance the mean of its runs' scores, summed over the
domain's instances (the same when every instance has every seed).  An
engine that takes no seed ran once, and that run is its score.
"""

from __future__ import annotations

import csv
import math
import os
import statistics
from collections import defaultdict
from dataclasses import dataclass
from pathlib import Path
from typing import TYPE_CHECKING, Iterable, Mapping, Sequence

from planner.errors import InputFileError, SourceSpan
from planner.fileio import atomic_output, read_text

if TYPE_CHECKING:
    from planner.compare.benchmark import Run

#: columns a ``--best-known`` file must have
BEST_KNOWN_COLUMNS = ("domain", "instance", "cost")


def quality_score(cost: float | None, reference: float | None) -> float:
    """The IPC quality score of one run: ``reference / cost``; 0 without an
    accepted plan (``cost`` None); 1 for an empty plan of cost 0 (a goal
    already true), and never above 1 (a reference above the cost is the
    run's own cost)."""
    if cost is None:
        return 0.0
    if reference is None or cost <= 0:
        return 1.0
    return min(1.0, reference / cost)


def agile_score(seconds: float | None, best_seconds: float | None) -> float:
    """The IPC 2014 agile score of one run: ``1 / (1 + log10(T / T*))``,
    ``T`` and ``T*`` counted as at least 1 s; 0 without an accepted plan."""
    if seconds is None:
        return 0.0
    t = max(1.0, seconds)
    t_star = max(1.0, min(seconds, best_seconds) if best_seconds is not None else seconds)
    return 1.0 / (1.0 + math.log10(t / t_star))


def read_best_known(path: str | os.PathLike[str]) -> dict[tuple[str, int], float]:
    """The best known costs of a CSV with columns ``domain,instance,cost``
    (``instance`` the number N of ``instance-N.pddl``); a bad row is an
    :class:`~planner.errors.InputFileError` at its file:line:col.  An
    instance given twice keeps its lower cost."""
    name = str(path)
    text = read_text(path, "best-known costs file")
    lines = text.splitlines()
    reader = csv.reader(lines)
    header = next(reader, None)
    if header is None:
        raise InputFileError(f"{name} is empty", hint="its first line names the columns "
                             + ",".join(BEST_KNOWN_COLUMNS))
    names = [h.strip().lower() for h in header]
    missing = [c for c in BEST_KNOWN_COLUMNS if c not in names]
    if missing:
        raise InputFileError(f"no column {', '.join(missing)} in the header",
                             span=SourceSpan(name, 1, 1, text=text),
                             hint="the first line names the columns "
                                  + ",".join(BEST_KNOWN_COLUMNS))
    at = {c: names.index(c) for c in BEST_KNOWN_COLUMNS}
    out: dict[tuple[str, int], float] = {}
    for number, cells in enumerate(reader, start=2):
        if not any(c.strip() for c in cells):
            continue   # a blank line

        def where(column: str) -> SourceSpan:
            i = at[column]
            col = 1 + sum(len(c) + 1 for c in cells[:i]) if i < len(cells) else \
                len(lines[number - 1]) + 1
            return SourceSpan(name, number, col, text=text)

        if len(cells) < len(names):
            raise InputFileError(f"{len(cells)} cells where the header has {len(names)}",
                                 span=where("cost"))
        domain, inst, cost = (cells[at[c]].strip() for c in BEST_KNOWN_COLUMNS)
        if not domain:
            raise InputFileError("no domain", span=where("domain"))
        if inst.startswith("instance-"):
            inst = inst.removeprefix("instance-").removesuffix(".pddl")
        if not inst.isdigit():
            raise InputFileError(f"instance {inst!r} is not a number (N of instance-N.pddl)",
                                 span=where("instance"))
        try:
            value = float(cost)
        except ValueError:
            value = math.nan
        if not math.isfinite(value) or value < 0:
            raise InputFileError(f"cost {cost!r} is not a number at least 0",
                                 span=where("cost"))
        key = (domain, int(inst))
        out[key] = min(value, out.get(key, value))
    return out


def reference_costs(runs: Iterable["Run"],
                    best_known: Mapping[tuple[str, int], float] | None = None
                    ) -> dict[tuple[str, int], float]:
    """``C*`` per (domain, instance): the lowest cost of an accepted plan of
    any run, or the best known cost when it is lower (or none was found)."""
    best: dict[tuple[str, int], float] = dict(best_known or {})
    for r in runs:
        c = r.row.cost
        if c is not None:
            k = (r.domain, r.instance)
            best[k] = min(best.get(k, c), c)
    return best


def first_plan_times(runs: Iterable["Run"]) -> dict[tuple[str, int], float]:
    """``T*`` per (domain, instance): the earliest first plan of an accepted run."""
    best: dict[tuple[str, int], float] = {}
    for r in runs:
        t = r.row.first_seconds
        if r.row.accepted and t is not None:
            k = (r.domain, r.instance)
            best[k] = min(best.get(k, t), t)
    return best


@dataclass(frozen=True)
class Scores:
    """One planner's IPC scores on one domain (each a sum over instances of
    the mean over its seeds: at most the number of instances)."""

    quality: float
    agile: float


def domain_scores(runs: Sequence["Run"],
                  best_known: Mapping[tuple[str, int], float] | None = None
                  ) -> dict[tuple[str, str], Scores]:
    """Quality and agile score per (domain, planner), as the module says."""
    ref = reference_costs(runs, best_known)
    fast = first_plan_times(runs)
    per_instance: dict[tuple[str, str, int], list[tuple[float, float]]] = defaultdict(list)
    for r in runs:
        k = (r.domain, r.instance)
        first = r.row.first_seconds if r.row.accepted else None
        if r.row.accepted and first is None:
            first = r.row.seconds   # a row without the anytime columns
        per_instance[(r.domain, r.row.planner, r.instance)].append(
            (quality_score(r.row.cost, ref.get(k)), agile_score(first, fast.get(k, first))))
    sums: dict[tuple[str, str], list[float]] = defaultdict(lambda: [0.0, 0.0])
    for (domain, planner, _), scores in per_instance.items():
        s = sums[(domain, planner)]
        s[0] += statistics.fmean(q for q, _ in scores)
        s[1] += statistics.fmean(a for _, a in scores)
    return {k: Scores(round(q, 4), round(a, 4)) for k, (q, a) in sums.items()}


# ----------------------------------------------------------------- spread
def spread(values: Sequence[float]) -> dict[str, float] | None:
    """Median, interquartile range (Q3 - Q1, quartiles by the inclusive
    method: 0 for one value), best (lowest) and worst; None for no value."""
    if not values:
        return None
    vals = sorted(values)
    if len(vals) > 1:
        q1, _, q3 = statistics.quantiles(vals, n=4, method="inclusive")
    else:
        q1 = q3 = vals[0]
    return {"median": statistics.median(vals), "iqr": q3 - q1, "best": vals[0],
            "worst": vals[-1]}


#: columns of the per-instance table of seeds (``spread.csv``)
SPREAD_COLUMNS = ("domain", "instance", "planner", "seeds", "solved",
                  "cost_median", "cost_iqr", "cost_best", "cost_worst",
                  "first_median", "first_iqr", "first_best", "first_worst")


def seed_spreads(runs: Sequence["Run"]) -> list[dict[str, object]]:
    """One record per (domain, instance, planner) in :data:`SPREAD_COLUMNS`:
    its runs (``seeds``: one for an engine without a seed), how many ended
    with an accepted plan, and the spread over those of the cost and of the
    first-plan time."""
    groups: dict[tuple[str, int, str], list["Run"]] = defaultdict(list)
    for r in runs:
        groups[(r.domain, r.instance, r.row.planner)].append(r)
    out = []
    for (domain, number, planner), rs in sorted(groups.items()):
        ok = [r.row for r in rs if r.row.accepted]
        rec: dict[str, object] = {"domain": domain, "instance": number, "planner": planner,
                                  "seeds": len(rs), "solved": len(ok)}
        for name, vals in (("cost", [x.cost for x in ok if x.cost is not None]),
                           ("first", [x.first_seconds for x in ok
                                      if x.first_seconds is not None])):
            s = spread(vals) or {}
            for stat in ("median", "iqr", "best", "worst"):
                v = s.get(stat)
                rec[f"{name}_{stat}"] = None if v is None else round(v, 3)
        out.append(rec)
    return out


# ------------------------------------------------------------------- plot
def plot_scores(summary: Sequence[Mapping[str, object]], path: Path) -> Path | None:
    """``scores.png``: per domain, a bar per planner of its quality and its
    agile score (two panels); None without matplotlib."""
    try:
        import matplotlib

        matplotlib.use("Agg")
        import matplotlib.pyplot as plt
    except ImportError:
        return None

    domains = list(dict.fromkeys(str(s["domain"]) for s in summary))
    planners = list(dict.fromkeys(str(s["planner"]) for s in summary))
    value = {(str(s["domain"]), str(s["planner"])): s for s in summary}
    width = 0.8 / max(1, len(planners))
    fig, axes = plt.subplots(1, 2, figsize=(max(8, 1.6 * len(domains) * 2 + 2), 4.5))
    for ax, key, title in ((axes[0], "quality_score", "IPC quality score"),
                           (axes[1], "agile_score", "IPC 2014 agile score")):
        for j, p in enumerate(planners):
            xs = [i + (j - (len(planners) - 1) / 2) * width for i in range(len(domains))]
            ys = [float(value.get((d, p), {}).get(key) or 0.0) for d in domains]
            bars = ax.bar(xs, ys, width=width, label=p)
            ax.bar_label(bars, fmt="%.2f", fontsize=7)
        top = max((int(s.get("instances") or 0) for s in summary), default=1)
        ax.set_xticks(range(len(domains)))
        ax.set_xticklabels(domains, rotation=20, fontsize=8)
        ax.set_ylim(0, max(1, top) * 1.1)
        ax.set_ylabel("score (sum over instances; at most their number)")
        ax.set_title(title)
        ax.grid(axis="y", alpha=0.3)
    if planners:   # below the panels: bars reach the top of them
        handles, labels = axes[0].get_legend_handles_labels()
        fig.legend(handles, labels, loc="lower center", ncol=min(6, len(planners)))
    fig.tight_layout(rect=(0, 0.08, 1, 1))
    with atomic_output(path, "wb") as fh:
        fig.savefig(fh, format="png", dpi=110)
    plt.close(fig)
    return path
