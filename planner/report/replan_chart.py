"""The chart of a re-plan: the old plan, the re-planning time T and the new
plan, in one figure.

Each agent gets two rows: ``auv1 · old`` (the whole old plan, so that what
was given up after T stays visible) and ``auv1 · new`` (the new plan, moved
to mission time: its times count from the state at T, so T is added), with
a red vertical line at T on every row.  The new rows' energy curves start at
T (before it, the state file's levels would mean nothing), and their
percentages are of the old row's level at the mission's start, as the old
row's are: of the level at T, a battery drained to half before T read 100 %.
An agent's two energy axes span the same levels, so that a drop is as
tall on both.  Rows, lanes and
colours are those of :func:`planner.report.gantt.chart_rows`.
"""

from __future__ import annotations

import dataclasses
import os
from pathlib import Path

from planner.fileio import atomic_output
from planner.grounding.task import GroundTask
from planner.plans.plan import Plan
from planner.report.gantt import Chart, _draw, chart_rows, chart_target


def replan_chart(old_task: GroundTask, old_plan: Plan, new_task: GroundTask, new_plan: Plan,
                 at: float, *, energy_fluent: str | None = None,
                 agent_type: str | None = None) -> Chart:
    """The merged chart: per agent its old row, then its new row."""
    moved = Plan(tuple(dataclasses.replace(s, start=(s.start or 0.0) + at)
                       for s in new_plan.steps), temporal=new_plan.temporal)
    old = chart_rows(old_task, old_plan, energy_fluent=energy_fluent, agent_type=agent_type)
    new = chart_rows(new_task, moved, energy_fluent=energy_fluent, agent_type=agent_type)
    by_name = {r.name: r for r in new.rows}
    rows = []
    for r in old.rows:
        rows.append(dataclasses.replace(r, name=f"{r.name} · old"))
        n = by_name.pop(r.name, None)
        if n is None:
            continue
        n = _from(n, at, r.energy_reference)
        if r.energy and n.energy:
            # one scale for the agent's two rows, so that a drop reads the same on both
            levels = [v for _, v in r.energy + n.energy]
            span = (min(levels), max(levels))
            rows[-1] = dataclasses.replace(rows[-1], energy_span=span)
            n = dataclasses.replace(n, energy_span=span)
        rows.append(n)
    rows.extend(_from(n, at, n.energy_reference) for n in by_name.values())
    return dataclasses.replace(old, rows=tuple(rows), end=max(old.end, new.end, at),
                               action_names=tuple(dict.fromkeys(old.action_names
                                                                + new.action_names)),
                               timed=())


def _from(row, at: float, reference: float | None):
    # the level at T holds from T: the points before it collapse onto T
    clipped = [(max(t, at), v) for t, v in row.energy]
    energy = tuple(e for i, e in enumerate(clipped)
                   if i + 1 >= len(clipped) or clipped[i + 1][0] > e[0])
    return dataclasses.replace(row, name=f"{row.name} · new", energy=energy,
                               energy_reference=reference)


def replan_gantt(old_task: GroundTask, old_plan: Plan, new_task: GroundTask, new_plan: Plan,
                 at: float, path: str | os.PathLike[str], *, title: str | None = None,
                 energy_fluent: str | None = None, agent_type: str | None = None) -> Path:
    """Draw :func:`replan_chart` into ``path`` (.png or .svg), atomically."""
    out, fmt = chart_target(path)
    chart = replan_chart(old_task, old_plan, new_task, new_plan, at,
                         energy_fluent=energy_fluent, agent_type=agent_type)
    with atomic_output(out, "wb") as fh:
        _draw(chart, title, fmt, fh, now=at)
    return out
