"""Anytime reporting: the valid plans of a run as the search finds them.

The search (:func:`planner.ga.evolve`) tells every strictly cheaper
feasible individual (``on_improvement``); this module, above the plans
layer, schedules and validates some of them and hands each valid one on as
a :class:`PlanImprovement` (the command line writes it to ``-o``, the
unified-planning engine yields it).  They are scheduled by the ordered
rule without the per-step verified starts (``schedule(verify=False)``: one
validation instead of one per step, for a slightly longer makespan); the
final plan gets the full schedule.  Even so, scheduling and validating
cost far more than a generation (figures in
docs/tuning.md#the-command-line-and-the-application-issue-22), so not every
improvement is validated: the first at once (the first valid plan is what a user waits
for), later ones only when :data:`MIN_GAP` seconds have passed and
validating has taken at most :data:`SHARE` of the time since the previous
one; a newer improvement replaces one still waiting, and the one waiting is
validated at the first generation at which it is due.  The run's final plan
is always validated (by :func:`planner.api.solve`), so the throttle only
delays what a killed run leaves behind, never the answer.

Which plan is better depends on the task (:func:`by_metric`).  When the
search follows the problem's ``:metric`` (objective ``auto``), a plan is
better when the validator's value of that metric is (lower for
``minimize``), and the fitness (eq. 5, with the paper's awards) only breaks
ties: the fitness falls while the metric may rise (umts-temporal: the award
for every contributing agent buys a longer makespan).  Then the search's
improvements that the throttle skipped are validated at the end of the run
(:meth:`Reporter.catch_up`, at most :data:`CATCH_UP`, the most promising
first), so that the answer is the best by metric of them and the final
plan, the same whatever the throttle did.
Otherwise (no ``:metric``, or an objective asked for: the paper's fitness,
as the underwater missions' experiments use it) the fitness decides, as in
the paper.
"""

from __future__ import annotations

import time
from dataclasses import dataclass
from typing import TYPE_CHECKING, Callable

from planner.grounding.semantics import NUMERIC_TOLERANCE, TIME_TOLERANCE
from planner.grounding.task import TOTAL_TIME
from planner.plans.plan import Plan
from planner.plans.schedule import plan_of
from planner.plans.validate import ValidationResult

if TYPE_CHECKING:
    from planner.api.solving import Loaded
    from planner.ga import GAConfig, Improvement
    from planner.grounding.task import GroundTask

#: validating improvements takes at most this share of the run's wall time
SHARE = 0.1
#: and happens at most this often (seconds)
MIN_GAP = 0.2
#: at most this many skipped improvements are validated at the end of a run
#: (a count, not a time, so that the answer stays the same on a loaded
#: machine; what one costs: docs/tuning.md#the-command-line-and-the-application-issue-22)
CATCH_UP = 16


@dataclass(frozen=True)
class PlanImprovement:
    """A valid plan better than every one reported before it.

    seconds: since the run started (the process, for the command line);
    generation: the generation that found it; cost: its fitness (eq. 5);
    energy: its energy (eq. 3); plan, validation: the scheduled plan and
    the validator's verdict on it (valid), whose makespan and metric are
    the plan's.
    """

    seconds: float
    generation: int
    cost: float
    energy: float
    plan: Plan
    validation: ValidationResult

    @property
    def makespan(self) -> float:
        return self.validation.makespan

    @property
    def metric(self) -> float | None:
        return self.validation.metric

    def as_json(self) -> dict:
        """The record of ``planner solve --json``'s ``improvements``."""
        return {"seconds": round(self.seconds, 3), "generation": self.generation,
                "makespan": self.makespan, "metric": self.metric, "cost": self.cost}


def by_metric(task: "GroundTask", config: "GAConfig") -> bool:
    """Whether plans are compared by the task's ``:metric`` (the search
    follows it: objective ``auto``) rather than by the fitness."""
    return task.metric is not None and config.objective == "auto"


class Reporter:
    """Validates the search's improvements on the throttle of the module
    docstring and records the valid ones (:attr:`improvements`, the best
    last).  ``metric``: compare by the task's metric (:func:`by_metric`);
    ``live``: validate during the run (anytime), else only in
    :meth:`catch_up`."""

    def __init__(self, loaded: "Loaded", epsilon: float,
                 on_plan: Callable[[PlanImprovement], None] | None, started: float,
                 clock: Callable[[], float] = time.monotonic, *,
                 metric: bool = False, live: bool = True) -> None:
        self.loaded, self.epsilon, self.on_plan = loaded, epsilon, on_plan
        self.started, self.clock = started, clock
        self.sense = loaded.task.metric.sense if metric else None
        self.live = live
        self.improvements: list[PlanImprovement] = []
        self.seconds = 0.0          # spent scheduling and validating improvements
        self.validated = 0          # improvements validated (valid or not)
        self._pending: "Improvement | None" = None
        self._skipped: list["Improvement"] = []   # told, not validated (by metric only)
        self._next = -float("inf")  # clock() before which nothing is validated

    def offer(self, improvement: "Improvement") -> None:
        """The search found a cheaper feasible individual (``on_improvement``)."""
        if self.sense is not None and self._pending is not None:
            self._skipped.append(self._pending)
        self._pending = improvement
        self.tick()

    def tick(self, *_: object) -> None:
        """Validate the waiting improvement if it is due (once a generation)."""
        if self.live and self._pending is not None and self.clock() >= self._next:
            imp, self._pending = self._pending, None
            t = self.clock()
            self._validate(imp)
            now = self.clock()
            self._next = now + max(MIN_GAP, (now - t) * (1 - SHARE) / SHARE)

    def catch_up(self, deadline: float | None = None) -> None:
        """Comparing by metric: validate the improvements not validated yet,
        so that the best of them is among :attr:`improvements`: at most
        :data:`CATCH_UP` of them, the shortest by the search's makespan
        first when the metric is the plan's duration, else the cheapest
        (the latest); none that would end past ``deadline`` (a ``clock()``
        instant) by the time the last validation took."""
        if self.sense is None:
            return
        waiting = self._skipped + ([self._pending] if self._pending is not None else [])
        self._skipped, self._pending = [], None
        m = self.loaded.task.metric
        if self.sense == "minimize" and bool((m.expr.index == TOTAL_TIME).all()) \
                and bool((m.expr.coef > 0).all()) and len(m.expr.index):
            order = sorted(range(len(waiting)), key=lambda k: (waiting[k].makespan, -k))
        else:
            order = list(reversed(range(len(waiting))))
        last = 0.0
        for k in order[:CATCH_UP]:
            t = self.clock()
            if deadline is not None and t + last >= deadline:
                return
            self._validate(waiting[k])
            last = self.clock() - t

    def _validate(self, imp: "Improvement") -> None:
        t = self.clock()
        steps, agents = imp.steps()
        plan = plan_of(imp.task, steps.actions, agents, steps.start, steps.duration,
                       epsilon=self.epsilon, verify=False)
        verdict = self.loaded.validate(plan)
        self.seconds += self.clock() - t
        self.validated += 1
        self.record(imp.generation, imp.cost, imp.energy, plan, verdict)

    def better(self, cost: float, verdict: ValidationResult, than: PlanImprovement) -> bool:
        """Whether a valid plan of fitness ``cost`` and ``verdict`` beats
        ``than``: by metric when comparing by metric (ties by what follows);
        cheaper; or as cheap with a shorter makespan (as the final plan's
        full schedule may be)."""
        if self.sense is not None and verdict.metric is not None and than.metric is not None:
            d = verdict.metric - than.metric
            if abs(d) > NUMERIC_TOLERANCE * max(1.0, abs(than.metric)):
                return d < 0 if self.sense == "minimize" else d > 0
        return cost < than.cost - 1e-12 or (cost <= than.cost + 1e-12
                                            and verdict.makespan < than.makespan - TIME_TOLERANCE)

    def record(self, generation: int, cost: float, energy: float, plan: Plan,
               verdict: ValidationResult) -> PlanImprovement | None:
        """Keep a validated plan when it is valid and better than the last
        one kept (:meth:`better`), and hand it on; the record, or None."""
        if not verdict.valid:
            return None
        if self.improvements and not self.better(cost, verdict, self.improvements[-1]):
            return None
        rec = PlanImprovement(self.clock() - self.started, generation, cost, energy, plan, verdict)
        self.improvements.append(rec)
        if self.on_plan is not None:
            self.on_plan(rec)
        return rec
