"""The statistics of Tables II and III, per setting, and their CSV and text forms.

For every setting: the mean, standard deviation (sample, ddof=1), median,
minimum and maximum of the runs' best cost, the mean wall time of a run,
how many runs ended feasible (and validated), and the median and best
makespan of the valid runs.
"""

from __future__ import annotations

import math
import os
from collections.abc import Iterable, Sequence
from dataclasses import dataclass, fields

import numpy as np

from planner.experiments.runner import RunResult, Setting
from planner.fileio import write_text_atomic

SUMMARY_CSV = "summary.csv"


@dataclass(frozen=True)
class SummaryRow:
    """One line of Table II or III."""

    population: int
    generations: int
    runs: int
    mean: float
    std: float
    median: float
    min: float
    max: float
    seconds: float          # mean wall time of a run
    feasible: int           # runs whose best individual is feasible
    valid: int              # runs whose plan the validator accepted
    makespan_median: float  # of the valid runs (NaN if none)
    makespan_best: float

    @property
    def setting(self) -> Setting:
        return Setting(self.population, self.generations)


def summarize(results: Iterable[RunResult]) -> list[SummaryRow]:
    """One :class:`SummaryRow` per setting, in the order settings first appear."""
    groups: dict[Setting, list[RunResult]] = {}
    for r in results:
        groups.setdefault(r.setting, []).append(r)
    rows = []
    for setting, runs in groups.items():
        cost = np.array([r.cost for r in runs], dtype=float)
        spans = np.array([r.makespan for r in runs if r.valid], dtype=float)
        rows.append(SummaryRow(
            setting.population, setting.generations, len(runs),
            mean=float(cost.mean()), std=float(cost.std(ddof=1)) if len(runs) > 1 else 0.0,
            median=float(np.median(cost)), min=float(cost.min()), max=float(cost.max()),
            seconds=float(np.mean([r.seconds for r in runs])),
            feasible=sum(r.feasible for r in runs), valid=sum(r.valid for r in runs),
            makespan_median=float(np.median(spans)) if spans.size else math.nan,
            makespan_best=float(spans.min()) if spans.size else math.nan))
    return rows


def _cell(v: object) -> str:
    if isinstance(v, float):
        return "nan" if math.isnan(v) else f"{v:.4f}"
    return str(v)


def summary_csv(rows: Sequence[SummaryRow]) -> str:
    """The summary as CSV text (a header, one line per setting)."""
    names = [f.name for f in fields(SummaryRow)]
    lines = [",".join(names)]
    lines += [",".join(_cell(getattr(r, n)) for n in names) for r in rows]
    return "\n".join(lines) + "\n"


def write_summary(path: str | os.PathLike[str], rows: Sequence[SummaryRow]) -> None:
    """Write :func:`summary_csv` atomically."""
    write_text_atomic(path, summary_csv(rows))


def format_table(rows: Sequence[SummaryRow], varies: str) -> str:
    """The table as the paper prints it, plus feasibility and makespan."""
    head = ("Pop." if varies == "population" else "Gen.",
            "Mean", "Std.", "Median", "Min.", "Max.", "Time s", "Feasible", "Makespan")
    lines = ["{:>6} {:>9} {:>8} {:>9} {:>9} {:>9} {:>7} {:>9} {:>9}".format(*head)]
    for r in rows:
        span = "-" if math.isnan(r.makespan_median) else f"{r.makespan_median:.0f}"
        lines.append("{:>6} {:>9.1f} {:>8.1f} {:>9.1f} {:>9.1f} {:>9.1f} {:>7.1f} {:>9} {:>9}"
                     .format(getattr(r, varies), r.mean, r.std, r.median, r.min, r.max,
                             r.seconds, f"{r.feasible}/{r.runs}", span))
    return "\n".join(lines)
