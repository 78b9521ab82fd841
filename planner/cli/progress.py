"""The progress bar of a search (``planner solve``, ``planner replan``)."""

from __future__ import annotations

import sys

from planner.cli.common import count_text


class Progress:
    """A tqdm bar over generations, on a terminal only; it also shows the
    best valid plan reported so far (:meth:`plan`)."""

    def __init__(self, total: int, enabled: bool, durative: bool = False) -> None:
        self.durative = durative
        self.bar = None
        self.best = None
        self.stats = None
        if enabled:
            from tqdm import tqdm

            self.bar = tqdm(total=total, unit="gen", file=sys.stderr, leave=False)

    def __call__(self, generation: int, stats) -> None:
        self.stats = stats
        if self.bar is None:
            return
        self.bar.n = generation
        self.bar.set_postfix_str(progress_text(stats, self.durative, self.best), refresh=False)
        self.bar.refresh()

    def plan(self, improvement) -> None:
        """A better valid plan was reported (the anytime hook)."""
        self.best = improvement
        if self.stats is not None:
            self(self.stats.generation, self.stats)

    def close(self) -> None:
        if self.bar is not None:
            self.bar.close()


def progress_text(stats, durative: bool, plan=None) -> str:
    """The progress bar's postfix: best cost, feasibility, the makespan of
    the best feasible individual so far (temporal tasks) and the last valid
    plan reported (``plan``, a PlanImprovement: its makespan or metric and
    when it was found)."""
    text = f"best {stats.best_so_far:.2f} {'feasible' if stats.best_feasible else 'infeasible'}"
    if durative and stats.best_makespan == stats.best_makespan:   # not nan
        text += f", makespan {stats.best_makespan:.2f}"
    if plan is not None:
        value = (f"metric {plan.metric:g}" if plan.metric is not None and not durative else
                 f"makespan {plan.makespan:g}")
        text += f", valid plan: {value} at {plan.seconds:.1f} s"
    if stats.phase == "polish":
        text += ", polishing"
        if stats.polish_budget is not None:
            text += (f" ({count_text(stats.polish_evaluations)} of at most "
                     f"{count_text(stats.polish_budget)} evaluations)")
    return text
