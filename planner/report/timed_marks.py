"""Timed initial literals on a Gantt chart: windows as bands, the rest as marks.

A timed literal changes a fact at a fixed time whatever the plan does, so a
reader of a chart needs to see it to see why an action waits.  Per fact, in
time order, an add followed by a delete is a *window* (the fact holds from
the one to the other: a communication window, a time slot), drawn as a
band; a delete of a fact true from the start is a *deadline* band from 0;
any other literal is a *mark* at its time.  A fact that names an object of
the agent type is drawn on that agent's row; the others go to a row of
their own, "timed literals".
"""

from __future__ import annotations

from dataclasses import dataclass, replace

from planner.grounding.task import GroundTask

#: the name of the row of the literals that mention no agent
TIMED_ROW = "timed literals"


@dataclass(frozen=True)
class TimedMark:
    """One band (``start < end``) or mark (``start == end``) of a fact.

    ``row`` is the agent whose fact it is, or :data:`TIMED_ROW`; ``kind`` is
    "window" (added, then deleted), "deadline" (true from the start, then
    deleted), "add" or "delete" (a lone literal: a mark); ``lane`` orders the
    bands of one row that overlap.
    """

    fact: str
    row: str
    start: float
    end: float
    kind: str
    lane: int = 0


def timed_marks(task: GroundTask, agents: set[str]) -> tuple[TimedMark, ...]:
    """The bands and marks of ``task``'s timed literals (none without)."""
    tl = task.timed
    if tl is None or not len(tl):
        return ()
    per_fact: dict[int, list[tuple[float, bool]]] = {}
    for t, f, add in zip(tl.time.tolist(), tl.fact.tolist(), tl.add.tolist()):
        per_fact.setdefault(f, []).append((t, add))
    out: list[TimedMark] = []
    for f in sorted(per_fact):
        name = task.fact_name(f)
        row = next((a for a in task.facts[f][1] if a in agents), TIMED_ROW)
        events = per_fact[f]
        true_since: float | None = 0.0 if task.init[f] else None
        for t, add in events:
            if add:
                if true_since is None:
                    true_since = t
                continue
            if true_since is not None and t > true_since:
                kind = "deadline" if true_since == 0.0 and task.init[f] else "window"
                out.append(TimedMark(name, row, true_since, t, kind))
            else:
                out.append(TimedMark(name, row, t, t, "delete"))
            true_since = None
        if true_since is not None and not (true_since == 0.0 and task.init[f]):
            out.append(TimedMark(name, row, true_since, true_since, "add"))
    return tuple(_laned(out))


def _laned(marks: list[TimedMark]) -> list[TimedMark]:
    """Lanes per row: a band goes to the first lane free at its start."""
    out = []
    ends: dict[str, list[float]] = {}
    for m in sorted(marks, key=lambda m: (m.row, m.start, m.end, m.fact)):
        lanes = ends.setdefault(m.row, [])
        lane = next((i for i, e in enumerate(lanes) if e <= m.start), len(lanes))
        if lane == len(lanes):
            lanes.append(m.end)
        else:
            lanes[lane] = m.end
        out.append(replace(m, lane=lane))
    return out
