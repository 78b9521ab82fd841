"""The figures of the paper's experiments, drawn from stored runs.

- :func:`plot_mean_cost` (Fig. 5): the mean over runs of the best cost so
  far, against generations, one curve per setting.
- :func:`plot_spread` (Fig. 6): per setting, the median, minimum, maximum
  and mean +- one standard deviation of the runs' final cost.
- :func:`plot_convergence` (Fig. 8): for one setting, the best cost of
  each generation of one run and the mean over runs of the best so far.

matplotlib (the ``plots`` extra) is imported only here, through its
object API (``Figure`` + the Agg canvas), so drawing touches no global
pyplot state.
"""

from __future__ import annotations

import os
from collections.abc import Sequence

import numpy as np

from planner.experiments.runner import RunResult, Setting
from planner.experiments.tables import SummaryRow
from planner.fileio import atomic_output


def _figure(width: float = 7.0, height: float = 4.2, panels: int = 1):
    from matplotlib.backends.backend_agg import FigureCanvasAgg
    from matplotlib.figure import Figure

    fig = Figure(figsize=(width, height), dpi=110)
    FigureCanvasAgg(fig)
    axes = [fig.add_subplot(1, panels, i + 1) for i in range(panels)]
    return (fig, axes[0]) if panels == 1 else (fig, axes)


def _zoom(ax, curves: Sequence[Sequence[float]]) -> tuple[float, float, float, float]:
    """Limit ``ax`` to the band of the curves' final values and the
    generations from which every curve stays in it: infeasible plans cost
    hundreds more than feasible ones, so on the full scale the differences
    between the final costs are flat lines.  Returns the limits (x0, x1, y0, y1)."""
    finals = [float(c[-1]) for c in curves]
    lo, hi = min(finals), max(finals)
    pad = max(1.0, 0.1 * (hi - lo))
    top = hi + pad
    end = max(len(c) for c in curves) - 1
    x0 = 0
    for c in curves:
        above = np.nonzero(np.asarray(c, dtype=float) > top)[0]
        if len(above):
            x0 = max(x0, int(above[-1]))
    x0 = min(x0, max(0, end - 1))
    from matplotlib.ticker import MaxNLocator

    ax.set_xlim(x0, max(end, x0 + 1))
    ax.xaxis.set_major_locator(MaxNLocator(integer=True))   # generations
    ax.set_ylim(lo - pad, top)
    ax.set_title(f"zoom on the final costs (generations {x0}-{end})", fontsize=9)
    return (x0, max(end, x0 + 1), lo - pad, top)


def _save(fig, path: str | os.PathLike[str]) -> None:
    """Save atomically (a temporary file, then a rename), in the format the
    suffix names."""
    fig.tight_layout()
    fmt = os.path.splitext(str(path))[1].lstrip(".").lower() or "png"
    with atomic_output(path, "wb") as fh:
        fig.savefig(fh, format=fmt)


def _label(s: Setting, varies: str) -> str:
    return f"pop {s.population}" if varies == "population" else f"{s.generations} gen"


def _histories(results: Sequence[RunResult], setting: Setting, name: str) -> np.ndarray:
    """runs x generations+1 of history ``name`` (shorter runs padded with
    their last value, as the best so far stays)."""
    rows = [getattr(r, name) for r in results if r.setting == setting and getattr(r, name)]
    if not rows:
        return np.empty((0, 0))
    width = max(len(h) for h in rows)
    return np.array([list(h) + [h[-1]] * (width - len(h)) for h in rows], dtype=float)


def plot_mean_cost(results: Sequence[RunResult], varies: str,
                   path: str | os.PathLike[str]) -> None:
    """Fig. 5: mean best-so-far cost against generations, one curve per setting."""
    fig, (ax, zoom) = _figure(11.0, 4.2, panels=2)
    settings = list(dict.fromkeys(r.setting for r in results))
    cmap = __import__("matplotlib").colormaps["viridis"]
    curves = []
    for i, s in enumerate(settings):
        h = _histories(results, s, "best_so_far")
        if h.size:
            curve = h.mean(axis=0)
            curves.append(curve)
            for a in (ax, zoom):
                a.plot(np.arange(h.shape[1]), curve, lw=1.3,
                       color=cmap(i / max(1, len(settings) - 1)),
                       label=f"{_label(s, varies)} ({h.shape[0]} runs)")
    for a in (ax, zoom):
        a.set_xlabel("generation")
        a.grid(alpha=0.3)
    ax.set_ylabel("mean of the best cost so far")
    ax.set_title("Mean cost over runs (cf. the paper's Fig. 5)")
    ax.legend(fontsize=7, ncol=2)
    if curves:
        _zoom(zoom, curves)
    _save(fig, path)


def plot_spread(rows: Sequence[SummaryRow], varies: str,
                path: str | os.PathLike[str]) -> None:
    """Fig. 6: median, min, max and mean +- std of the final cost per setting."""
    fig, ax = _figure()
    x = np.array([getattr(r, varies) for r in rows], dtype=float)
    pos = np.arange(len(rows))
    mean = np.array([r.mean for r in rows])
    std = np.array([r.std for r in rows])
    ax.errorbar(pos, mean, yerr=std, fmt="o", color="tab:blue", capsize=4,
                label="mean +- std")
    ax.plot(pos, [r.median for r in rows], "s", color="tab:red", label="median")
    ax.plot(pos, [r.min for r in rows], "v", color="tab:green", label="min")
    ax.plot(pos, [r.max for r in rows], "^", color="tab:orange", label="max")
    ax.set_xticks(pos, [f"{v:g}" for v in x])
    ax.set_xlabel("population size" if varies == "population" else "generations")
    ax.set_ylabel("final best cost")
    ax.set_title("Spread of the final cost (cf. the paper's Fig. 6)")
    ax.grid(alpha=0.3)
    ax.legend(fontsize=8)
    _save(fig, path)


def plot_convergence(results: Sequence[RunResult], setting: Setting,
                     path: str | os.PathLike[str], *, run: int | None = None) -> None:
    """Fig. 8: the best cost of each generation of one run (the first run
    of ``setting`` unless ``run`` is given) and the mean over the setting's
    runs of the best so far."""
    mine = [r for r in results if r.setting == setting and r.best]
    if not mine:
        raise ValueError(f"no runs with histories for {setting}")
    one = next((r for r in mine if r.run == run), None) if run is not None else None
    one = one or min(mine, key=lambda r: r.run)
    fig, (ax, zoom) = _figure(11.0, 4.2, panels=2)
    h = _histories(mine, setting, "best_so_far")
    mean = h.mean(axis=0)
    for a in (ax, zoom):
        a.plot(np.arange(len(one.best)), one.best, color="tab:blue", lw=1.0,
               label=f"best of each generation (run {one.run})")
        a.plot(np.arange(h.shape[1]), mean, color="m", lw=1.6,
               label=f"mean of the best so far ({h.shape[0]} runs)")
        a.set_xlabel("generation")
        a.grid(alpha=0.3)
    ax.set_ylabel("cost")
    ax.set_title(f"Convergence, population {setting.population} (cf. the paper's Fig. 8)")
    ax.legend(fontsize=8)
    _zoom(zoom, [one.best, mean])
    _save(fig, path)


def convergence_setting(settings: Sequence[Setting], varies: str) -> Setting:
    """The setting nearest the paper's case-study choice (population 100,
    500 generations), for Fig. 8."""
    if varies == "population":
        return min(settings, key=lambda s: (abs(s.population - 100), s.population))
    return min(settings, key=lambda s: (abs(s.generations - 500), s.generations))
