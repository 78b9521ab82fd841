"""One row per planner: a run's plan checked by the project's validator and by VAL.

Every plan goes through the same two validators, whichever planner made it,
so that the columns of a comparison mean the same thing on every row:
``valid`` is the project's verdict (None when the project cannot ground the
problem), ``val_valid`` VAL's (None when VAL is not installed), and
``actions``, ``makespan`` and ``metric`` are measured on the plan itself,
not taken from the planner's own claims.
"""

from __future__ import annotations

import os
from dataclasses import dataclass, fields
from pathlib import Path
from typing import Iterable

from planner import api
from planner.compare.runners import RunResult, RunStatus, run_planner
from planner.compare.val import find_val, run_val
from planner.errors import PlannerError
from planner.plans.plan import Plan
from planner.plans.planfile import format_plan


@dataclass(frozen=True)
class Row:
    """One planner's line of the comparison table.

    ``seconds``: the planner's solving time (the time limit for a timeout);
    ``makespan``: plan length for a sequential plan, latest end for a
    temporal one; ``metric``: the problem's metric in the plan's final state
    (the project's validator, else VAL's final value), None without a metric
    or a valid plan; ``note``: why the run is not solved, or what disagrees;
    ``reader``: whose reading of the files the planner got, ``up``
    (unified-planning's PDDLReader) or ``planner`` (the project's parser,
    handed to the engine as a UP problem when UP's reader fails); "" for
    planners that read the files themselves.
    ``first_seconds``, ``final_seconds``: when the planner had its first
    plan and the plan it returned, on the clock of ``seconds`` (an anytime
    planner such as ours returns at its limit, with its first plan far
    earlier; the others answer once, and both are ``seconds``), None
    without a plan; ``wall_seconds``: the planner's process from start to
    end (imports and reading the files included).
    """

    planner: str
    status: str
    valid: bool | None = None
    val_valid: bool | None = None
    seconds: float | None = None
    actions: int | None = None
    makespan: float | None = None
    metric: float | None = None
    note: str = ""
    reader: str = ""
    first_seconds: float | None = None
    final_seconds: float | None = None
    wall_seconds: float | None = None

    def __post_init__(self) -> None:
        if self.status not in {s.value for s in RunStatus}:
            raise ValueError(f"unknown status {self.status!r}")
        if self.status != RunStatus.SOLVED.value and (
                self.actions is not None or self.first_seconds is not None
                or self.final_seconds is not None):
            raise ValueError("only a solved run has a plan to measure")

    @classmethod
    def columns(cls) -> tuple[str, ...]:
        return tuple(f.name for f in fields(cls))

    @property
    def accepted(self) -> bool:
        """Solved with a plan that the validators accept (ours, else VAL's)."""
        if self.status != RunStatus.SOLVED.value:
            return False
        verdict = self.valid if self.valid is not None else self.val_valid
        return bool(verdict)

    @property
    def cost(self) -> float | None:
        """What the IPC scores a plan by: the problem's metric, else the
        makespan (the number of steps of a sequential plan); None without a
        plan the validators accept."""
        if not self.accepted:
            return None
        return self.metric if self.metric is not None else self.makespan


def plan_makespan(plan: Plan) -> float:
    """Number of steps of a sequential plan, latest end of a temporal one."""
    if not plan.temporal:
        return float(len(plan))
    return max(((s.start or 0.0) + (s.duration or 0.0) for s in plan.steps), default=0.0)


class Judge:
    """Checks the plans of one problem; grounds it once for all planners.

    Parameters
    ----------
    use_val:
        Run VAL too when it is installed (False: the ``val_valid`` column
        is None).
    """

    def __init__(self, domain: str | os.PathLike[str], problem: str | os.PathLike[str],
                 *, use_val: bool = True) -> None:
        self.domain, self.problem = Path(domain), Path(problem)
        self.val_exe = find_val() if use_val else None
        self.loaded = None
        self.load_error = ""
        try:
            self.loaded = api.load(self.domain, self.problem)
        except PlannerError as err:
            self.load_error = str(err).splitlines()[0]

    def row(self, run: RunResult) -> Row:
        """The table row of a run, its plan validated."""
        times = {"wall_seconds": run.wall_seconds}
        if run.status is not RunStatus.SOLVED or run.plan is None:
            return Row(run.planner, run.status.value, seconds=run.seconds,
                       note=_one_line(run.reason, width=None), reader=run.reader, **times)
        times.update(first_seconds=run.first_seconds, final_seconds=run.final_seconds)
        plan = run.plan
        notes = []
        # a planner checked at a finer separation than VAL's default (LPG-td):
        # its times written with the digits that keep them apart
        decimals = 3 if run.tolerance is None else 4
        if run.tolerance is not None:
            notes.append(f"checked at the planner's separation {run.tolerance:g} s")
        if run.reason.startswith("killed"):   # an anytime planner's last plan before the wall
            notes.append(run.reason)
        valid = metric = None
        if self.loaded is not None:
            verdict = self.loaded.validate(plan, tolerance=run.tolerance)
            valid = verdict.valid
            if verdict.valid:
                metric = verdict.metric
            else:
                notes.append(f"ours: {verdict.message}")
        else:
            notes.append(f"not checked by ours: {self.load_error}")
        val_valid = None
        if self.val_exe is not None:
            v = run_val(self.domain, self.problem, format_plan(plan, decimals=decimals),
                        tolerance=run.tolerance, exe=self.val_exe)
            if v is not None:
                val_valid = v.valid
                if not v.valid:
                    notes.append("VAL: " + _val_reason(v.output))
                elif metric is None and self.loaded is None:
                    metric = v.value
        return Row(run.planner, run.status.value, valid, val_valid, run.seconds, len(plan),
                   plan_makespan(plan), metric, _one_line("; ".join(notes), width=None),
                   run.reader, **times)


def _val_reason(output: str) -> str:
    lines = [ln.strip() for ln in output.splitlines() if ln.strip()]
    keys = ("Plan failed", "Goal not satisfied", "Bad plan", "unsatisfied", "Error", "invalid")
    picked = [ln for ln in lines if any(k.lower() in ln.lower() for k in keys)]
    return " ".join(picked[:2]) or (lines[-1] if lines else "no output")


def _one_line(text: str, width: int | None = 240) -> str:
    """``text`` on one line; cut to ``width`` characters unless None (a row
    keeps its reason whole: the plain table cuts it, and prints it in full
    below, :func:`planner.compare.table.format_reasons`)."""
    text = " ".join(text.split())
    return text if width is None or len(text) <= width else text[: width - 3] + "..."


def compare(domain: str | os.PathLike[str], problem: str | os.PathLike[str],
            planners: Iterable[str], *, time_limit: float = 60.0, seed: int = 0,
            ga_options: dict | None = None, use_val: bool = True) -> list[Row]:
    """Run each planner on the same files and return one validated row each.

    Planners run one after the other, each in its own process under the time
    limit (see :func:`planner.compare.runners.run_planner`); a planner that is
    missing, refuses the problem, crashes or hangs gets a row saying so.
    """
    planners = list(planners)
    judge = Judge(domain, problem, use_val=use_val)
    if "genetic" in planners and judge.loaded is not None and judge.loaded.task.num_actions:
        # refuse a population that cannot fit before any planner runs
        from planner.ga import GAConfig   # numba: only for a genetic run
        from planner.ga.search.memory import check_memory

        check_memory(judge.loaded.task, GAConfig(**(ga_options or {})))
    return [judge.row(run_planner(p, domain, problem, time_limit=time_limit, seed=seed,
                                  ga_options=ga_options))
            for p in planners]
