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

Durations come from the duration constraints evaluated in that sequential
state at the step's start: the ``=`` value, else the first lower bound
(``>=``), else the first upper bound (``<=``), at least ``epsilon``.  Start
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
from planner.grounding.task import GroundAction, GroundTask, LinearExpr
from planner.plans.plan import Plan, PlanStep

_Q = 1000  # plan-file precision: 3 decimals


def _duration_expr(a: GroundAction) -> LinearExpr | None:
    for op in ("=", ">=", "<="):
        for c in a.duration:
            if c.op == op:
                return c.value
    return None


def reads_writes(task: GroundTask, a: GroundAction) -> tuple[set[int], set[int]]:
    """The facts (``i``) and fluents (``F + i``) an action reads and writes."""
    F = task.num_facts
    r: set[int] = set()
    w: set[int] = set()
    for c in (a.start, a.overall, a.end):
        r.update(c.pos.tolist())
        r.update(c.neg.tolist())
        for nc in c.numeric:
            r.update(F + i for i in nc.expr.index.tolist() if i >= 0)
    for e in (a.start_effect, a.end_effect):
        parts = [e] + [ce.effect for ce in e.conditional]
        for ce in e.conditional:
            for c in ce.condition:
                r.update(c.pos.tolist())
                r.update(c.neg.tolist())
                for nc in c.numeric:
                    r.update(F + i for i in nc.expr.index.tolist() if i >= 0)
        for p in parts:
            w.update(p.add.tolist())
            w.update(p.delete.tolist())
            for ne in p.numeric:
                w.add(F + ne.fluent)
                r.update(F + i for i in ne.value.index.tolist() if i >= 0)
    for c in a.duration:
        r.update(F + i for i in c.value.index.tolist() if i >= 0)
    return r, w


@dataclass(frozen=True)
class Timing:
    """start, duration: float64[n] of each step; makespan."""

    start: np.ndarray
    duration: np.ndarray
    makespan: float


def earliest_start(task: GroundTask, action_indices, *, epsilon: float = 0.01,
                   unit: bool = False) -> Timing:
    """Start times and durations by the rule of the module docstring.

    ``unit``: every step lasts 1 and no epsilon is added (parallel layers of
    an instantaneous plan).
    """
    state = sem.State(np.asarray(task.init, dtype=bool).copy(),
                      np.asarray(task.init_values, dtype=float).copy())
    last_write: dict[int, float] = {}
    last_access: dict[int, float] = {}
    starts, durs = [], []
    makespan = 0.0
    for ai in action_indices:
        a = task.actions[int(ai)]
        if unit:
            d = 1.0
        else:
            expr = _duration_expr(a) if a.durative else None
            d = sem.evaluate(expr, state.values) if expr is not None else 0.0
            if not math.isfinite(d) or d < epsilon:
                d = epsilon if a.durative else 0.0
            d = round(d * _Q) / _Q if a.durative else d
        r, w = reads_writes(task, a)
        t = max([last_write.get(i, -1.0) for i in r] + [last_access.get(i, -1.0) for i in w]
                + [-1.0])
        if t >= 0:
            t = t + (0.0 if unit else epsilon)
            if not unit:
                t = math.ceil(t * _Q - 1e-6) / _Q
        else:
            t = 0.0
        end = t + (d if (unit or a.durative) else 0.0)
        if not unit and not a.durative:
            end = t  # an instantaneous step happens at t
        for i in r:
            last_access[i] = max(last_access.get(i, -1.0), end)
        for i in w:
            last_access[i] = max(last_access.get(i, -1.0), end)
            last_write[i] = max(last_write.get(i, -1.0), end)
        makespan = max(makespan, end)
        starts.append(t)
        durs.append(d)
        if a.durative:
            state = sem.apply(a.end_effect, sem.apply(a.start_effect, state, d), d)
        else:
            state = sem.apply(a.start_effect, state, d)
    return Timing(np.asarray(starts, dtype=float), np.asarray(durs, dtype=float), makespan)


def parallel_layers(task: GroundTask, action_indices) -> int:
    """The makespan of an instantaneous plan: the number of unit layers when
    every step starts right after the steps it interferes with."""
    return int(round(earliest_start(task, action_indices, unit=True).makespan))


def schedule(task: GroundTask, action_indices, agents=None, *, epsilon: float = 0.01) -> Plan:
    """The plan of an action sequence (grounded action indices, in order).

    Parameters
    ----------
    task: the grounded task the indices refer to.
    action_indices: sequence of int, the compressed sequential plan.
    agents: optional sequence of agent names (or None), one per step, stored
        in :attr:`PlanStep.agent`.
    epsilon: separation of interfering steps (VAL's default tolerance 0.01
        treats events more than 0.001 apart as distinct happenings).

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
    tm = earliest_start(task, idx, epsilon=epsilon)
    steps = []
    for i, g, s, d in zip(idx, ags, tm.start.tolist(), tm.duration.tolist()):
        a = task.actions[i]
        steps.append(PlanStep(a.name, a.args, start=float(s),
                              duration=float(d) if a.durative else None, agent=g))
    order = sorted(range(len(steps)), key=lambda k: (steps[k].start, k))
    return Plan(tuple(steps[k] for k in order), temporal=True)
