"""The chart of a monitored mission: what ran, plan after plan, with the events.

One row per agent, as :func:`planner.report.gantt.chart_rows` draws a plan,
but the bars are the steps that ran (:attr:`MonitorResult.timeline`), each
stretch of the mission drawn from the problem it ran under (the original,
then the state at each event that changed the plan), and the energy curve
of each stretch replayed from its own state: a battery an event drained
shows as a drop at the event.  Percentages are of the level at the
mission's start.  A red line marks each event.
"""

from __future__ import annotations

import dataclasses
import os
from pathlib import Path

from planner.api.monitor import MonitorResult
from planner.fileio import atomic_output
from planner.plans.plan import Plan
from planner.report.gantt import Bar, Chart, Row, _draw, _lanes, chart_rows, chart_target


def monitor_chart(result: MonitorResult, *, energy_fluent: str | None = None,
                  agent_type: str | None = None) -> Chart:
    """The merged chart of the executed mission (see the module docstring)."""
    segs = result.segments
    bounds = [s.offset for s in segs[1:]] + [float("inf")]
    rows: dict[str, dict] = {}
    order: list[str] = []
    first: Chart | None = None
    base = 0
    for seg, until in zip(segs, bounds):
        ran = [s for s in result.timeline if seg.offset <= (s.start or 0.0) < until]
        local = Plan(tuple(dataclasses.replace(s, start=(s.start or 0.0) - seg.offset)
                           for s in ran), temporal=True)
        chart = chart_rows(seg.loaded.task, local, energy_fluent=energy_fluent,
                           agent_type=agent_type)
        first = first or chart
        for r in chart.rows:
            if not r.bars and not r.energy:
                continue
            acc = rows.get(r.name)
            if acc is None:
                acc = rows[r.name] = {"bars": [], "energy": [], "fluent": r.energy_fluent,
                                      "reference": r.energy_initial}
                order.append(r.name)
            acc["bars"].extend(dataclasses.replace(b, step=base + b.step,
                                                   start=b.start + seg.offset,
                                                   end=b.end + seg.offset) for b in r.bars)
            acc["energy"].extend((t + seg.offset, v) for t, v in r.energy
                                 if t + seg.offset < until)
            if acc["reference"] is None:
                acc["reference"] = r.energy_initial
        base += len(local.steps)
    merged = []
    for name in order:
        acc = rows[name]
        bars: list[Bar] = acc["bars"]
        lane, n = _lanes([(b.start, b.end) for b in bars])
        merged.append(Row(name, tuple(dataclasses.replace(b, lane=ln) for b, ln in zip(bars, lane)),
                          n, acc["fluent"], tuple(acc["energy"]), acc["reference"]))
    assert first is not None
    end = max([result.end] + [s.offset for s in segs])
    return dataclasses.replace(first, rows=tuple(merged), end=end, timed=())


def monitor_gantt(result: MonitorResult, path: str | os.PathLike[str], *,
                  title: str | None = None, energy_fluent: str | None = None,
                  agent_type: str | None = None) -> Path:
    """Draw :func:`monitor_chart` into ``path`` (.png or .svg), atomically,
    with a red line at each event."""
    out, fmt = chart_target(path)
    chart = monitor_chart(result, energy_fluent=energy_fluent, agent_type=agent_type)
    with atomic_output(out, "wb") as fh:
        _draw(chart, title or "Executed mission (red: events)", fmt, fh,
              now=[c.at for c in result.checks])
    return out
