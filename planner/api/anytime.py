"""Anytime reporting: the valid plans of a run as the search finds them.

The search (:func:`planner.ga.evolve`) tells every strictly cheaper
feasible individual (``on_improvement``); this module, above the plans
layer, schedules and validates some of them and hands each valid one on as
a :class:`PlanImprovement` (the command line writes it to ``-o``, the
unified-planning engine yields it).  They are scheduled by the ordered
rule without the per-step verified starts (``schedule(verify=False)``: one
validation instead of one per step, 0.1 s instead of 2 s on a plan of 70
steps of the case study, for a makespan longer by about 0.01); the final
plan gets the full schedule.  Even so, scheduling and validating cost
0.05-0.2 s on the case study, far more than a generation, so not every
improvement is validated: the first at once (the first valid plan is what a user waits
for), later ones only when :data:`MIN_GAP` seconds have passed and
validating has taken at most :data:`SHARE` of the time since the previous
one; a newer improvement replaces one still waiting, and the one waiting is
validated at the first generation at which it is due.  The run's final plan
is always validated (by :func:`planner.api.solve`), so the throttle only
delays what a killed run leaves behind, never the answer.
"""

from __future__ import annotations

import time
from dataclasses import dataclass
from typing import TYPE_CHECKING, Callable

from planner.grounding.semantics import TIME_TOLERANCE
from planner.plans.plan import Plan
from planner.plans.schedule import schedule
from planner.plans.validate import ValidationResult

if TYPE_CHECKING:
    from planner.api.solving import Loaded
    from planner.ga import Improvement

#: validating improvements takes at most this share of the run's wall time
SHARE = 0.1
#: and happens at most this often (seconds)
MIN_GAP = 0.2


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


class Reporter:
    """Validates the search's improvements on the throttle of the module
    docstring and records the valid ones (:attr:`improvements`)."""

    def __init__(self, loaded: "Loaded", epsilon: float,
                 on_plan: Callable[[PlanImprovement], None] | None, started: float,
                 clock: Callable[[], float] = time.monotonic) -> None:
        self.loaded, self.epsilon, self.on_plan = loaded, epsilon, on_plan
        self.started, self.clock = started, clock
        self.improvements: list[PlanImprovement] = []
        self.seconds = 0.0          # spent scheduling and validating improvements
        self.validated = 0          # improvements validated (valid or not)
        self._pending: "Improvement | None" = None
        self._next = -float("inf")  # clock() before which nothing is validated

    def offer(self, improvement: "Improvement") -> None:
        """The search found a cheaper feasible individual (``on_improvement``)."""
        self._pending = improvement
        self.tick()

    def tick(self, *_: object) -> None:
        """Validate the waiting improvement if it is due (once a generation)."""
        if self._pending is not None and self.clock() >= self._next:
            imp, self._pending = self._pending, None
            t = self.clock()
            actions, agents = imp.steps()
            plan = schedule(imp.task, actions, agents, epsilon=self.epsilon, verify=False)
            verdict = self.loaded.validate(plan)
            now = self.clock()
            self.seconds += now - t
            self.validated += 1
            self._next = now + max(MIN_GAP, (now - t) * (1 - SHARE) / SHARE)
            self.record(imp.generation, imp.cost, imp.energy, plan, verdict)

    def record(self, generation: int, cost: float, energy: float, plan: Plan,
               verdict: ValidationResult) -> PlanImprovement | None:
        """Keep a validated plan when it is valid and better than the last
        one kept (cheaper; or as cheap with a shorter makespan, as the final
        plan's full schedule may be), and hand it on; the record, or None."""
        if not verdict.valid:
            return None
        if self.improvements:
            last = self.improvements[-1]
            if not (cost < last.cost - 1e-12 or (cost <= last.cost + 1e-12
                                                 and verdict.makespan < last.makespan - TIME_TOLERANCE)):
                return None
        rec = PlanImprovement(self.clock() - self.started, generation, cost, energy, plan, verdict)
        self.improvements.append(rec)
        if self.on_plan is not None:
            self.on_plan(rec)
        return rec
