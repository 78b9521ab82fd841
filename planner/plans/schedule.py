"""From an action sequence to a plan: the earliest start that keeps every
interfering pair in order (the paper's Fig. 7: independent agents act in
parallel, non-interfering tasks of one agent overlap).

Rule
----
Walk the sequence in order.  Step ``j`` starts at the latest end of the
earlier steps it interferes with, plus ``epsilon`` (0 if it interferes with
none).  Two steps interfere when one's effects touch a fact or fluent the
other reads (any condition, effect value or duration) or writes;
read/read is fine.  Because every interfering pair keeps its sequence order
and is separated by ``epsilon``, the temporal plan passes through the same
states, for each step, as the sequence executed one step after the other
(the "compressed" plan the genetic planner evaluates), so it is valid when
that sequence is.

Commuting fluents (task parallelism on a shared resource level)
    Steps that touch a commuting fluent ``f``
    (:func:`planner.grounding.interference.commuting_fluents`; an AUV's
    battery, decreased by every task of the vehicle) and interfere in
    nothing else need not wait for one another.  Instead step ``j``'s end
    comes at least ``epsilon`` after the end of every earlier step touching
    ``f`` (the changes of ``f`` happen in sequence order), and no event of
    ``j`` falls within ``epsilon`` of an event of such a step (no mutex).
    Then at ``j``'s start and over its interval the changes of ``f`` already
    applied are a subset of those the sequence applied before ``j`` (so
    every favourable-side condition still holds), and at ``j``'s end they
    are exactly those (so its end condition sees the sequence's value).  As
    a safety net the project's validator checks the steps placed so far
    whenever the relaxation moves a step (the ordered start is used if the
    unordered one fails, the strict start if both do), and :func:`schedule`
    falls back to the strict rule for the whole plan if a step of the
    result fails.  These checks go through
    :class:`planner.plans.validate.StepsApply`, which simulates only from
    the first happening that changed since its previous call (the verdicts
    of :func:`~planner.plans.validate.validate`), so scheduling costs about
    linear time in the plan length; the task's commuting fluents, each
    action's reads and writes and the action index are computed once per
    call, or once for all the calls that share the caller's
    :class:`ScheduleTables`.

Durations come from the duration constraints evaluated in that sequential
state at the step's start: the ``=`` value, else the first lower bound
(``>=``), else the first upper bound (``<=``)
(:func:`planner.grounding.interference.duration_expr`); ``epsilon`` when
there is none or its value is undefined or negative.  A duration the domain
sets to 0 stays 0 (VAL accepts ``[0.000]``; the step's start and end are one
happening, and interfering steps are still separated by ``epsilon``).  Start
times are rounded *up* to a multiple of 0.001 and durations to 0.001, the
precision of plan files, so the written plan keeps the separations.

Instantaneous domains get a sequential plan in order;
:func:`parallel_layers` gives its makespan counted in unit layers.
"""

from __future__ import annotations

import math
from dataclasses import dataclass

import numpy as np

from planner.grounding import semantics as sem
from planner.grounding.interference import commuting_fluents, duration_expr, reads_writes
from planner.grounding.restate import shared
from planner.grounding.task import GroundTask
from planner.grounding.timed import window_start
from planner.plans.plan import Plan, PlanStep
from planner.plans.validate import StepsApply
from planner.tolerance import VAL_TOLERANCE

_Q = 1000  # plan-file precision: 3 decimals


@dataclass(frozen=True)
class Timing:
    """start, duration: float64[n] of each step; makespan."""

    start: np.ndarray
    duration: np.ndarray
    makespan: float


def _up(t: float) -> float:
    return math.ceil(t * _Q - 1e-6) / _Q


def _separate(t: float, span: float, events, epsilon: float) -> float:
    """The earliest ``t' >= t`` whose start ``t'`` and end ``t' + span`` are
    both at least ``epsilon`` away from every event time in ``events``."""
    moved = True
    while moved:
        moved = False
        for ev in events:
            for off in (0.0, span):
                if abs(t + off - ev) < epsilon - sem.TIME_TOLERANCE:
                    t = _up(ev + epsilon - off)
                    moved = True
    return t


@dataclass
class ScheduleTables:
    """What scheduling needs of a task beyond a step: the commuting fluents,
    each action's reads and writes (filled as steps ask for them), its
    duration expression, and the validator's action index.

    Owned by whoever schedules: :func:`schedule` and :func:`earliest_start`
    build one per call (:meth:`of`) unless the caller passes its own, so a
    caller that schedules one task again and again keeps it as long as it
    likes and it goes with the caller.  It holds no reference to the task."""

    soft: frozenset[int]                      # commuting fluents, as F + i
    rw: dict[int, tuple[frozenset[int], frozenset[int]]]
    dur: dict[int, object]
    index: dict | None = None

    @classmethod
    def of(cls, task: GroundTask) -> "ScheduleTables":
        """The tables of ``task``; for a task that re-plans are given again
        those kept with its actions (:func:`planner.grounding.restate.shared`:
        every restated task shares them, and they go with the actions)."""
        per = shared(task)
        if per is not None and "schedule" in per:
            return per["schedule"]
        tables = cls(frozenset(task.num_facts + i for i in commuting_fluents(task)), {}, {})
        if per is not None:
            per["schedule"] = tables
        return tables

    def reads_writes(self, task: GroundTask, ai: int) -> tuple[frozenset[int], frozenset[int]]:
        got = self.rw.get(ai)
        if got is None:
            a = task.actions[ai]
            r, w = reads_writes(task, a)
            got = self.rw[ai] = (frozenset(r), frozenset(w))
            self.dur[ai] = duration_expr(a) if a.durative else None
        return got

    def checker(self, task: GroundTask, epsilon: float) -> StepsApply:
        if self.index is None:
            self.index = task.action_index()
        return StepsApply(task, tolerance=min(VAL_TOLERANCE, epsilon), index=self.index)


def earliest_start(task: GroundTask, action_indices, *,
                   epsilon: float = VAL_TOLERANCE, unit: bool = False,
                   commuting: bool = True, verify: bool = False,
                   tables: ScheduleTables | None = None) -> Timing:
    """Start times and durations by the rule of the module docstring.

    ``unit``: every step lasts 1 and no epsilon is added (parallel layers of
    an instantaneous plan).  ``commuting``: relax the rule for
    :func:`commuting_fluents` (False: the strict rule).  ``verify``: also
    try, for each step sharing a commuting fluent, a start that ignores the
    sequence order of the changes (a short task ending before a long one
    that started earlier), kept only when the project's validator accepts
    the plan so far; when the ordered start fails the validator too (which
    the module docstring's argument rules out for a valid sequence), the
    strict start is used.  ``tables``: the caller's
    :class:`ScheduleTables` of ``task`` (default: built for this call).
    """
    data = ScheduleTables.of(task) if tables is None else tables
    return _earliest(task, [int(i) for i in action_indices], data,
                     data.checker(task, epsilon) if verify else None,
                     epsilon=epsilon, unit=unit, commuting=commuting)


def _earliest(task: GroundTask, idx: list[int], data: ScheduleTables, check: StepsApply | None, *,
              epsilon: float, unit: bool, commuting: bool) -> Timing:
    """:func:`earliest_start`; ``check`` (for ``verify``) tells whether the
    steps placed so far apply."""
    state = sem.State(np.asarray(task.init, dtype=bool).copy(),
                      np.asarray(task.init_values, dtype=float).copy())
    soft = data.soft if commuting and not unit else frozenset()
    last_write: dict[int, float] = {}
    last_access: dict[int, float] = {}
    soft_end: dict[int, float] = {}
    soft_events: dict[int, set[float]] = {}
    starts, durs = [], []
    placed: list[PlanStep] = []     # the steps so far, for ``check``
    makespan = 0.0
    for ai in idx:
        a = task.actions[ai]
        r, w = data.reads_writes(task, ai)
        if unit:
            d = 1.0
        else:
            expr = data.dur[ai]
            d = sem.evaluate(expr, state.values) if expr is not None else math.nan
            if not math.isfinite(d) or d < 0:
                d = epsilon if a.durative else 0.0
            d = round(d * _Q) / _Q if a.durative else d
        mine = (r | w) & soft
        r, w = r - soft, w - soft
        t = max([last_write.get(i, -1.0) for i in r] + [last_access.get(i, -1.0) for i in w]
                + [-1.0])
        if t >= 0:
            t = t + (0.0 if unit else epsilon)
            if not unit:
                t = _up(t)
        else:
            t = 0.0
        span = d if (unit or a.durative) else 0.0
        if mine:
            events = sorted({ev for i in mine for ev in soft_events.get(i, ())})
            prev = max(soft_end.get(i, -math.inf) for i in mine)
            ordered = _separate(max(t, _up(prev + epsilon - span)) if prev > -math.inf else t,
                                span, events, epsilon)
            chosen = ordered
            if check is not None:
                free = _separate(t, span, events, epsilon)
                ok = lambda x: check(placed + [_timed(a, x, d)])  # noqa: E731
                if free < ordered and ok(free):
                    chosen = free
                elif not ok(ordered):
                    strict = max([prev + epsilon] + [t]) if prev > -math.inf else t
                    chosen = _separate(_up(strict), span, events, epsilon)
            t = chosen
        if task.timed is not None and not unit:   # wait for a window of its timed facts
            tw = window_start(task, a, t, span, epsilon, state.facts, last_write)
            t = t if tw is None else tw
        end = t + span
        for i in r:
            last_access[i] = max(last_access.get(i, -1.0), end)
        for i in w:
            last_access[i] = max(last_access.get(i, -1.0), end)
            last_write[i] = max(last_write.get(i, -1.0), end)
        for i in mine:
            soft_end[i] = max(soft_end.get(i, -math.inf), end)
            soft_events.setdefault(i, set()).update((t, end))
        makespan = max(makespan, end)
        starts.append(t)
        durs.append(d)
        if check is not None:
            placed.append(_timed(a, t, d))
        if a.durative:
            state = sem.apply(a.end_effect, sem.apply(a.start_effect, state, d), d)
        else:
            state = sem.apply(a.start_effect, state, d)
    return Timing(np.asarray(starts, dtype=float), np.asarray(durs, dtype=float), makespan)


def _timed(a, start: float, d: float, agent=None) -> PlanStep:
    """The plan step of action ``a`` at ``start`` lasting ``d``, as
    :func:`_temporal` writes it."""
    return PlanStep(a.name, a.args, start=float(start),
                    duration=float(d) if a.durative else None, agent=agent)


def parallel_layers(task: GroundTask, action_indices) -> int:
    """The makespan of an instantaneous plan: the number of unit layers when
    every step starts right after the steps it interferes with."""
    return int(round(earliest_start(task, action_indices, unit=True).makespan))


def timed_plan(task: GroundTask, action_indices, agents, start, duration) -> Plan:
    """The temporal plan of steps whose times the genetic planner's snap
    walk gave (:class:`planner.ga.sim.fitness.TimedSteps`: on the plan
    file's grid already), in start order; the validator judges it."""
    ags = list(agents) if agents is not None else [None] * len(action_indices)
    return _sorted([_timed(task.actions[int(i)], s, d, g)
                    for i, g, s, d in zip(action_indices, ags, start, duration)])


def plan_of(task: GroundTask, action_indices, agents=None, start=None, duration=None, *,
            epsilon: float = VAL_TOLERANCE, verify: bool = True) -> Plan:
    """The plan of applied steps: at the times given (:func:`timed_plan`: a
    durative task's snap walk), else scheduled from their order
    (:func:`schedule`)."""
    if start is not None:
        return timed_plan(task, action_indices, agents, start, duration)
    return schedule(task, action_indices, agents, epsilon=epsilon, verify=verify)


def schedule(task: GroundTask, action_indices, agents=None, *,
             epsilon: float = VAL_TOLERANCE, commuting: bool = True, verify: bool = True,
             tables: ScheduleTables | None = None) -> Plan:
    """The plan of an action sequence (grounded action indices, in order).

    Parameters
    ----------
    task: the grounded task the indices refer to.
    action_indices: sequence of int, the compressed sequential plan.
    agents: optional sequence of agent names (or None), one per step, stored
        in :attr:`PlanStep.agent`.
    epsilon: separation of interfering steps (VAL's default tolerance 0.01
        treats events more than 0.001 apart as distinct happenings).
    commuting: let steps that share only :func:`commuting_fluents` overlap
        (checked by the validator; the strict rule if that fails).
    verify: also try the starts that ignore the order of the commuting
        changes (:func:`earliest_start`), each checked by the validator on
        the plan so far: a shorter makespan, at the price of a validation
        per such step (see docs/tuning.md#the-pddl-and-plans-rooms); False: the ordered
        rule, checked once (what an anytime run's intermediate plans use).
    tables: the caller's :class:`ScheduleTables` of ``task``, for a caller
        that schedules one task again and again (default: built for this
        call).

    Returns
    -------
    A temporal :class:`Plan` (start, duration, agent per step) when the task
    is durative, else a sequential one in the given order.
    """
    idx = [int(i) for i in action_indices]
    ags = list(agents) if agents is not None else [None] * len(idx)
    if len(ags) != len(idx):
        raise ValueError("agents must have one entry per action")
    if not task.durative:
        steps = tuple(PlanStep(task.actions[i].name, task.actions[i].args, agent=g)
                      for i, g in zip(idx, ags))
        return Plan(steps, temporal=False)
    data = ScheduleTables.of(task) if tables is None else tables
    check = data.checker(task, epsilon) if commuting else None
    steps = _in_sequence(task, idx, ags, _earliest(task, idx, data, check if verify else None,
                                                   epsilon=epsilon, unit=False,
                                                   commuting=commuting))
    plan = _sorted(steps)
    if check is not None and data.soft:
        strict = _temporal(task, idx, ags, _earliest(task, idx, data, None, epsilon=epsilon,
                                                     unit=False, commuting=False))
        if strict.steps != plan.steps and not check(steps):
            return strict
    return plan


def _temporal(task: GroundTask, idx: list[int], ags: list, tm: Timing) -> Plan:
    return _sorted(_in_sequence(task, idx, ags, tm))


def _in_sequence(task: GroundTask, idx: list[int], ags: list, tm: Timing) -> list[PlanStep]:
    """The timed steps in sequence order (the order :class:`StepsApply`
    numbers them by)."""
    return [_timed(task.actions[i], s, d, g)
            for i, g, s, d in zip(idx, ags, tm.start.tolist(), tm.duration.tolist())]


def _sorted(steps: list[PlanStep]) -> Plan:
    order = sorted(range(len(steps)), key=lambda k: (steps[k].start, k))
    return Plan(tuple(steps[k] for k in order), temporal=True)
