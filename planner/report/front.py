"""The chart of a Pareto front (``planner solve --objective pareto --front-plot``).

The front's plans as points joined by the staircase they dominate, each
labelled with its plan file's number so a user can pick one; with a third
objective its value is the points' colour.  Weighted-sum plans, when given,
are drawn as crosses labelled with their weights.  Written atomically
(.png or .svg), as the Gantt charts are.
"""

from __future__ import annotations

import os
from pathlib import Path
from typing import Sequence

from planner.fileio import atomic_output
from planner.grounding.task import GroundTask
from planner.report.gantt import chart_target


def objective_labels(task: GroundTask, names: Sequence[str],
                     energy_fluent: str | None = None) -> tuple[str, ...]:
    """The axis label of each objective, with its unit: PDDL states none,
    so the unit is the one the problem's numbers are in, named by what
    carries it (the plan's time, the energy fluent), so that a reader
    knows what a value of the axis is a quantity of."""
    from planner.ga.sim.compiled import energy_coefficients  # numba: only when plotting a front

    out = []
    for n in names:
        if n == "makespan":
            out.append("makespan (time units of the plan)")
        elif n == "energy":
            if energy_fluent is not None:
                out.append(f"energy: drain of ({energy_fluent.lower()} ...), summed "
                           f"(units of {energy_fluent.lower()})")
            elif energy_coefficients(task, None)[1]:
                out.append("energy: sum of the step durations (time units)")
            else:
                out.append("energy: the :metric's fluents (their units)")
        else:
            out.append(f"final ({n} ...), summed (units of {n})")
    return tuple(out)


def front_plot(names: Sequence[str], front: Sequence[Sequence[float]],
               path: str | os.PathLike[str], *,
               weighted: Sequence[tuple[str, Sequence[float]]] = (),
               title: str | None = None, labels: Sequence[str] | None = None) -> Path:
    """Draw the front (points, in the order of ``names``) into ``path``;
    ``weighted``: (label, values) pairs drawn beside it; ``labels``: the
    axes' (default: the names).  Raises
    PlannerError for an unknown suffix or without matplotlib."""
    out, fmt = chart_target(path)
    from matplotlib.figure import Figure
    axes = list(labels) if labels is not None else list(names)
    fig = Figure(figsize=(7.0, 4.6), layout="constrained")
    ax = fig.add_subplot()
    pts = sorted((tuple(p), k + 1) for k, p in enumerate(front))
    if pts:
        xs = [p[0] for p, _ in pts]
        ys = [p[1] for p, _ in pts]
        ax.step(xs, ys, where="post", color="0.6", lw=1.0, zorder=1)
        if len(names) > 2:
            sc = ax.scatter(xs, ys, c=[p[2] for p, _ in pts], cmap="viridis", s=40,
                            edgecolor="0.15", zorder=3, label="Pareto front")
            fig.colorbar(sc, ax=ax, label=axes[2])
        else:
            ax.scatter(xs, ys, color="tab:blue", s=40, edgecolor="0.15", zorder=3,
                       label="Pareto front")
        for (p, k) in pts:
            ax.annotate(f"{k}", (p[0], p[1]), textcoords="offset points", xytext=(5, 4),
                        fontsize=8, color="tab:blue")
    if weighted:
        ax.scatter([v[0] for _, v in weighted], [v[1] for _, v in weighted], marker="x",
                   color="tab:red", s=50, zorder=4, label="weighted sum (w_time:w_energy)")
        at: dict[tuple[float, float], list[str]] = {}
        for label, v in weighted:         # runs that found the same plan share one label
            at.setdefault((v[0], v[1]), []).append(label)
        for (x, y), labels in at.items():
            ax.annotate(", ".join(labels), (x, y), textcoords="offset points", xytext=(5, -10),
                        fontsize=7, color="tab:red")
    ax.set_xlabel(axes[0])
    ax.set_ylabel(axes[1])
    ax.grid(True, color="0.9")
    ax.legend(fontsize=8, frameon=False)
    ax.set_title(title or "Pareto front", fontsize=11)
    with atomic_output(out, "wb") as fh:
        fig.savefig(fh, format=fmt, dpi=110)
    return out
