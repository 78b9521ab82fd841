"""Following a mission as it runs: events, checks, re-plans (``planner monitor``).

The paper's Mission Management Tool plans, monitors the execution and
re-plans on unexpected events.  :class:`Monitor` holds the plan being
executed and, at each event (:meth:`Monitor.event`, in time order: a
script read by :func:`planner.pddl.event.read_events`, or a program that
feeds them live), asks :func:`planner.api.replan` what the state is then
(the steps done, the running ones finished, the event's changes) and
whether the rest of the plan still holds from there; if it does not, the
warm-started search re-plans within the event's budget, and the mission
goes on with the new plan.  Each plan's times count from the state it was
made for (0 = its event's time); :class:`Check` keeps the state's PDDL
text, which VAL checks the plan against.

The steps running at an event finish, their effects counted then and
their agents busy until their ends, as in ``planner replan``.  A step the
world makes last longer (``(:longer STEP F)``) must be running at the
event: what its end gives comes at its new end, F times its duration after
its start (timed literals of the state; its numeric effects are counted at
the event, a commitment: the energy is spent), so the plan holds only with
its agent's next steps moved after it (``ReplanOptions.later``).

When no plan exists from a state, the mission stops there: the steps that
ran until then (and the running ones, which finish) are its timeline, and
:attr:`MonitorResult.completed` is False with the reason in the check.
"""

from __future__ import annotations

import dataclasses
import time
from dataclasses import dataclass
from typing import TYPE_CHECKING, Iterable

from planner.api.replanning import replan
from planner.api.solving import Loaded
from planner.errors import PDDLSemanticError, PlannerError
from planner.pddl.event import Event
from planner.pddl.writer import fluent_text, formula_text
from planner.plans.execute import split
from planner.plans.plan import Plan, PlanStep
from planner.tolerance import VAL_TOLERANCE

if TYPE_CHECKING:
    from planner.ga import GAConfig

#: seconds of re-planning per event by default (the issue's figure)
BUDGET = 2.0


@dataclass(frozen=True)
class Check:
    """What the monitor did at one event.

    ``at`` is mission time; ``holds``: the plan being executed still held
    from the state then (``delayed``: once the agents a longer step keeps
    busy waited for it); ``reason``: why it did not (the validator's first
    failure), empty when it held; ``replanned``: a search ran, for
    ``seconds`` of wall time (its first valid plan after
    ``first_plan_seconds``); ``plan``: the plan from here on (times from
    ``at``), None when none was found; ``state_text``: the state at ``at``
    as a PDDL problem, which ``plan`` is valid against."""

    at: float
    event: Event
    holds: bool
    reason: str
    replanned: bool
    seconds: float
    first_plan_seconds: float | None
    plan: Plan | None
    state_text: str
    delayed: bool = False

    def summary(self) -> dict[str, object]:
        """The check as the JSON log writes it."""
        return {"at": self.at, "event": _event_words(self.event), "holds": self.holds,
                "delayed": self.delayed, "reason": self.reason, "replanned": self.replanned,
                "seconds": round(self.seconds, 3),
                "first_plan_seconds": (None if self.first_plan_seconds is None
                                       else round(self.first_plan_seconds, 3)),
                "plan_found": self.plan is not None,
                "steps": None if self.plan is None else len(self.plan.steps),
                "makespan": None if self.plan is None else round(makespan(self.plan), 3)}


@dataclass(frozen=True)
class Segment:
    """A stretch of the mission under one plan: from mission time
    ``offset``, ``plan`` (times from ``offset``) of the problem ``loaded``
    (the original, or the state at ``offset``)."""

    offset: float
    loaded: Loaded
    plan: Plan


@dataclass(frozen=True)
class MonitorResult:
    """The executed mission: ``timeline``, the steps that ran, in mission
    time (a longer step with its longer duration); ``segments``, the plans
    in turn; ``checks``, one per event; ``completed``: the last plan reached
    the goal (False when a re-plan found none, the mission stopped there)."""

    timeline: tuple[PlanStep, ...]
    segments: tuple[Segment, ...]
    checks: tuple[Check, ...]
    completed: bool

    @property
    def end(self) -> float:
        return max((_end(s) for s in self.timeline), default=0.0)

    def log(self) -> dict[str, object]:
        """The JSON log: the events and their checks, the re-planning
        times, and how the mission ended."""
        last = self.checks[-1] if self.checks else None
        return {"completed": self.completed, "end": round(self.end, 3),
                "executed_steps": len(self.timeline),
                "replans": sum(c.replanned for c in self.checks),
                "stopped_at": None if self.completed or last is None else last.at,
                "checks": [c.summary() for c in self.checks],
                "timeline": [{"start": round(s.start or 0.0, 3),
                              "duration": round(s.duration or 0.0, 3),
                              "step": s.label, "agent": s.agent or (s.args[0] if s.args else None)}
                             for s in self.timeline]}


class Monitor:
    """A mission followed event by event (see the module docstring).

    ``budget``: the wall seconds a re-plan may take at each event (the
    search's ``time_limit``); ``config`` and ``seed``: the search's, as
    :func:`planner.api.solve` takes them."""

    def __init__(self, loaded: Loaded, plan: Plan, *, budget: float = BUDGET,
                 config: "GAConfig | None" = None, seed: int = 0,
                 tolerance: float = VAL_TOLERANCE) -> None:
        if not plan.temporal:
            raise PlannerError("planner monitor follows a temporal plan (steps with start "
                               "times and durations): a sequential plan has no mission time")
        check = loaded.validate(plan, tolerance=tolerance)
        if not check.valid:
            raise PlannerError(f"the plan to monitor is not valid: {check.message}")
        from planner.ga import GAConfig

        self.config = config or GAConfig()
        self.budget = budget
        self.seed = seed
        self.tolerance = tolerance
        self.segments: list[Segment] = [Segment(0.0, loaded, plan)]
        self.checks: list[Check] = []
        self.timeline: list[PlanStep] = []
        self.stopped = False

    @property
    def current(self) -> Segment:
        return self.segments[-1]

    def event(self, at: float, event: Event) -> Check:
        """Apply ``event`` at mission time ``at`` (not before the last
        event's), check the plan being executed and re-plan if it no
        longer holds.  Raises PlannerError for an event the mission cannot
        take (before the last, a longer step that is not running then) and
        once the mission has stopped."""
        if self.stopped:
            raise PlannerError(f"the mission stopped at {self.checks[-1].at:g}: no plan "
                               "reached its goal from there, so no event can follow")
        seg = self.current
        local = at - seg.offset
        if local < 0:
            raise PlannerError(f"an event at {at:g} comes before the last one "
                               f"({seg.offset:g}): events go in time order")
        later, longer = self._longer(seg.plan, local, event)
        # the budget is a wall for the whole re-plan: the state, its
        # grounding, the search and the validation
        outcome = replan(seg.loaded, seg.plan, local, event=event, config=self.config,
                         seed=self.seed, tolerance=self.tolerance, later=later,
                         state_file=f"<state at {at:g}>",
                         deadline=time.monotonic() + self.budget)
        ex = outcome.execution
        # what ran until the event (the running steps finish; a longer one
        # with its longer duration), in mission time
        ran = [longer.get((s.name, s.args, s.start), s) for s in ex.finished + ex.running]
        self.timeline.extend(_moved(s, seg.offset) for s in ran)
        plan = outcome.plan
        check = Check(at, event, outcome.unchanged,
                      "" if outcome.unchanged else outcome.rest_reason,
                      outcome.search is not None,
                      0.0 if outcome.unchanged else outcome.seconds,
                      None if outcome.unchanged else outcome.first_plan_seconds,
                      plan, outcome.state_text,
                      delayed=bool(longer) and outcome.unchanged)
        if plan is None:
            check = dataclasses.replace(check, reason="; ".join(
                r.rstrip(".") for r in (check.reason,
                                        f"no plan from the state: {outcome.validation.message}")
                if r))
        self.checks.append(check)
        if plan is None:
            self.stopped = True
        else:
            self.segments.append(Segment(at, outcome.state, plan))
        return check

    def finish(self) -> MonitorResult:
        """The mission run to the end of the plan being executed."""
        if not self.stopped:
            seg = self.current
            self.timeline.extend(_moved(s, seg.offset) for s in seg.plan.steps)
            self.stopped = True
        completed = not self.checks or self.checks[-1].plan is not None
        timeline = tuple(sorted(self.timeline, key=lambda s: (s.start or 0.0)))
        return MonitorResult(timeline, tuple(self.segments), tuple(self.checks), completed)

    def _longer(self, plan: Plan, local: float, event: Event
                ) -> tuple[tuple[tuple[int, float], ...], dict[tuple, PlanStep]]:
        """The event's longer steps as :func:`planner.api.replan` takes them
        (index into ``plan.steps``, the time after the event when each now
        ends), and those steps with their longer durations by (name, args,
        start), for the timeline."""
        _done, running, _rest = split(plan, local, tolerance=self.tolerance)
        longer = {}
        for lg in event.longer:
            s = next((s for s in running if s.name == lg.name and s.args == lg.args), None)
            if s is None:
                raise PDDLSemanticError(
                    f"{lg.label} is not running at {local + self.current.offset:g}: only a "
                    "running step can last longer", lg.span,
                    hint="name a step of the plan being executed that runs at the event's time")
            longer[(s.name, s.args, s.start)] = dataclasses.replace(
                s, duration=(s.duration or 0.0) * lg.factor)
        index = {id(x): k for k, x in enumerate(plan.steps)}
        later = tuple((index[id(s)], _end(longer[(s.name, s.args, s.start)]) - local)
                      for s in running if (s.name, s.args, s.start) in longer)
        return later, longer


def monitor(loaded: Loaded, plan: Plan, events: Iterable[Event], **options: object
            ) -> MonitorResult:
    """The mission of ``plan`` followed through ``events`` (each with its
    ``at``, in time order) to its end; ``options``: :class:`Monitor`'s."""
    m = Monitor(loaded, plan, **options)
    for e in events:
        if e.at is None:
            raise PlannerError("an event to monitor needs its time (Event.at)")
        m.event(e.at, e)
        if m.stopped:
            break
    return m.finish()


def _end(s: PlanStep) -> float:
    return (s.start or 0.0) + (s.duration or 0.0)


def makespan(plan: Plan) -> float:
    """When the last step of a temporal plan ends (0 for an empty plan)."""
    return max((_end(s) for s in plan.steps), default=0.0)


def _moved(s: PlanStep, by: float) -> PlanStep:
    return dataclasses.replace(s, start=(s.start or 0.0) + by) if by else s


def _event_words(e: Event) -> dict[str, object]:
    return {"objects": [o.name for o in e.objects],
            "true": [formula_text(a) for a in e.true],
            "false": [formula_text(a) for a in e.false],
            "changes": [f"({c.op} {fluent_text(c.fluent)} {c.value:g})" for c in e.changes],
            "add_goals": [formula_text(g) for g in e.add_goals],
            "remove_goals": [formula_text(g) for g in e.remove_goals],
            "longer": [f"{lg.label} x{lg.factor:g}" for lg in e.longer]}
