"""The plan validator: does a plan solve a grounded task, and if not, why.

It executes the plan with the single-state oracle of
:mod:`planner.grounding.semantics` (the same functions the genetic planner's
fitness is tested against) and stops at the first fault, which it explains
in a sentence a student understands.  Its verdicts are those of VAL, the
independent validator of the planning competitions; the tests compare them.

Sequential plans
    Steps run in order; a step applies when one of its variants (see
    :mod:`planner.grounding.task`) holds its condition in the current state.

Temporal plans (PDDL 2.1, as VAL implements it), in phases
    A durative step started at ``t`` with duration ``d`` gives a *start*
    event at ``t`` and an *end* event at ``t + d``; an instantaneous step an
    *instant* event at its time (its ``[d]``, if any, is ignored, as VAL
    does).  Events are grouped into *happenings*, processed in time order::

        happenings: group the events (sorted by time)           _happenings
        for each happening H:
            conditions: every event's condition in the state before H
            (at-start / instant conditions and the duration constraints of
            starts, at-end conditions of ends)                  _conditions
            mutual exclusion: fail with MUTEX if two events of H
            interfere (planner.grounding.interference)          _mutex
            effects: apply every effect of H (they commute, since none
            interferes)                                         _effects
            invariants: the over-all condition of every action running
            across H                                            _invariants

    Bounded fluents (``GroundTask.bounds``, unified-planning's bounded
    types; PDDL has none) are an invariant of every state: the initial
    state, the state after each sequential step and after each happening
    (checked at the end of the effects phase); a state outside a bound
    fails with BOUND, naming the fluent, its value and the bound.

    Over-all conditions hold on the open interval: in the state after the
    start happening and after every happening strictly inside, not at the
    end happening.

    :class:`StepsApply` runs the same phases for the scheduler, which asks
    again and again whether a slowly changing plan still applies: it
    resumes from the state before the first happening that changed.

What VAL does, found by running it (VAL 4, ``Validate -t tol``, default
tolerance 0.01), and mirrored here:

- An event at time ``t`` joins the happening opened by an earlier event at
  ``t0`` when ``t <= t0 + tolerance / 10``, computed in doubles (so the
  tolerance itself is *not* the window, and separation exactly equal to
  the window counts as simultaneous: with ``-t 0.625`` events 0.0625 apart
  are one happening, 0.0626 apart are not; with the default 0.01, ``1.001``
  joins a happening at ``1``, ``1.0011`` does not, and ``0.501`` joins
  ``0.5`` although ``0.501 - 0.5 > 0.001`` in doubles, while an end at
  ``29.06 + 7`` does not join ``36.059``: the test is ``t <= t0 + w``, not
  ``t - t0 <= w``).  The window is measured from the happening's first
  event, not chained (events at 1, 1.0008, 1.0016 make two happenings).
  Events further apart are separate happenings even when closer than the
  tolerance, and VAL then checks no mutex between them.
- Two events interfere when one adds or deletes a fact the other's condition
  mentions (positively or negatively), one adds a fact the other deletes, or
  one changes a fluent the other reads (condition, effect value, duration)
  or assigns.  Two ``increase``/``decrease`` effects on one fluent commute
  and do not interfere; two adds of the same fact do not either.  Over-all
  conditions take no part (an action may start in the happening that makes
  its invariant true, and may end in one that makes it false).
- Conditions are checked before interference: a happening with a failed
  condition and an interference is reported as the failed condition.  When
  another step makes the missing fact true in the same happening, or less
  than the tolerance later, the message says so (the two slips of hand-timed
  plans).
- Duration constraints: ``=`` holds when ``|d - v| < tolerance`` (strict:
  ``[1.5]`` for a duration 1 fails with ``-t 0.5``), ``<=`` when
  ``d <= v + tolerance`` and ``>=`` when ``d >= v - tolerance`` (inclusive).
- A numbered sequential plan (``0: (a)``, ``1: (b)``) is a plan of timed
  instantaneous steps for VAL: equal numbers are simultaneous (see
  :mod:`planner.plans.planfile`, which keeps such files temporal).
- PDDL 2.2 timed initial literals are events of their own (see
  :mod:`planner.plans.timed_events`); derived facts are recomputed from the
  other facts after every happening and in the initial state
  (:func:`planner.grounding.derived.close`), so every condition reads them
  as the rules define them.
- With timed initial literals, step ``k`` of a sequential plan happens at
  time ``k + 1`` (0-based ``k``), as VAL runs it.
- Where VAL and this validator differ on purpose: a sequential plan for a
  durative domain is refused here with PLAN_FORM (VAL gives each step
  duration 0, which fails every ``=`` constraint, so the verdicts agree for
  the benchmark domains).
"""

from __future__ import annotations

import math
from collections.abc import Callable
from dataclasses import dataclass, field
from enum import Enum

import numpy as np

from planner.grounding import semantics
from planner.grounding.bounds import bound_text
from planner.grounding.derived import close
from planner.grounding.interference import (Interference, Part, condition_of, effect_of,
                                            interference, touch)
from planner.grounding.semantics import State
from planner.grounding.task import (DURATION, Condition, Effect, GroundAction,
                                    GroundTask, LinearExpr, NumericCondition)
from planner.plans.plan import Plan, PlanStep
from planner.plans.timed_events import timed_actions

class FailureReason(Enum):
    """Why a plan is invalid (NONE for a valid plan)."""

    NONE = "none"
    UNKNOWN_ACTION = "unknown action"        # no such grounded action
    PLAN_FORM = "plan form"                  # sequential plan for durative actions, missing duration
    PRECONDITION = "precondition"            # at-start / instantaneous condition false
    INVARIANT = "invariant"                  # over-all condition false inside the interval
    END_CONDITION = "end condition"          # at-end condition false
    GOAL = "goal"                            # the goal does not hold at the end
    MUTEX = "mutex"                          # interfering events in one happening
    DURATION = "duration"                    # duration constraint violated
    NUMERIC = "numeric"                      # undefined fluent, division by zero
    BOUND = "bound"                          # a fluent outside its bounds (UP's bounded types)


@dataclass(frozen=True)
class NumericChange:
    """One fluent changed by one event."""

    fluent: int
    before: float
    after: float


@dataclass(frozen=True)
class TraceEntry:
    """What one event (or one failed over-all check) did.

    Fact lists are fact indices of the task (``task.fact_name(i)`` names
    them); a sequential plan has ``time`` None and one happening per step.

    Attributes
    ----------
    happening: index of the happening (sequential plans: the step index).
    step: index of the plan step (for a timed initial literal, part "timed",
        its index in ``task.timed``).
    time: the happening's time (temporal plans) or None.
    label: ``(name args...)``.
    part: "instant", "start", "end", "overall" (an invariant check) or
        "timed" (a timed initial literal happening).
    required, forbidden: facts the checked condition needs true / false.
    numeric_required: the numeric conditions, as text.
    missing, present: the required facts that were false, the forbidden ones
        that were true (both empty when the condition held).
    numeric_failed: the numeric conditions that failed, with fluent values.
    added, deleted: the facts the event made true / false (adds win).
    numeric: the fluents it changed.
    state_after: the true facts after the happening, or None when the plan
        failed at this entry.
    """

    happening: int
    step: int
    time: float | None
    label: str
    part: Part | str
    required: tuple[int, ...] = ()
    forbidden: tuple[int, ...] = ()
    numeric_required: tuple[str, ...] = ()
    missing: tuple[int, ...] = ()
    present: tuple[int, ...] = ()
    numeric_failed: tuple[str, ...] = ()
    added: tuple[int, ...] = ()
    deleted: tuple[int, ...] = ()
    numeric: tuple[NumericChange, ...] = ()
    state_after: tuple[int, ...] | None = None

    @property
    def satisfied(self) -> bool:
        return not (self.missing or self.present or self.numeric_failed)


@dataclass(frozen=True, eq=False)
class ValidationResult:
    """The verdict on a plan.

    ``final_state`` is the last state reached: after the plan when it ran to
    the end, else the state in which the failing check was made.
    ``metric`` is the value of the task's metric in the final state (with
    total-time = makespan), when the plan ran to its end and the task has a
    metric.  ``makespan`` is the number of steps for a sequential plan and
    the latest end time for a temporal one.
    """

    valid: bool
    reason: FailureReason
    message: str
    step: int | None = None
    time: float | None = None
    metric: float | None = None
    makespan: float = 0.0
    trace: tuple[TraceEntry, ...] = ()
    final_state: State | None = field(default=None, repr=False)
    goal_missing: tuple[int, ...] = ()
    goal_present: tuple[int, ...] = ()

    def __post_init__(self) -> None:
        if self.valid != (self.reason is FailureReason.NONE):
            raise ValueError(f"valid={self.valid} contradicts reason {self.reason.name}")
        if self.valid and self.step is not None:
            raise ValueError("a valid plan has no failing step")
        if self.reason is FailureReason.GOAL and self.step is not None:
            raise ValueError("a goal failure is not the fault of one step")
        if not self.message:
            raise ValueError("a validation result needs a message")
        if self.makespan < 0 and self.valid:
            raise ValueError("a valid plan has a non-negative makespan")


# ------------------------------------------------------------------ helpers
def _fmt_num(x: float) -> str:
    if x != x:
        return "undefined"
    if float(x).is_integer():
        return str(int(x))
    return f"{x:.6g}"


def _fmt_time(t: float) -> str:
    return f"{t:.3f}"


def _step(k: int, label: str, time: float | None = None, *, first: bool = True) -> str:
    """How every message names plan step ``k`` (0-based): 'Step 3, (a b)',
    with ' at time 1.500' when it is timed; 'step ...' inside a sentence."""
    word = "Step" if first else "step"
    return f"{word} {k + 1}, {label}" + ("" if time is None else f" at time {_fmt_time(time)}")


def _fluents_of(expr: LinearExpr) -> list[int]:
    return [int(i) for i in expr.index.tolist() if i >= 0]


def _describe_numeric(task: GroundTask, cond: NumericCondition, values: np.ndarray,
                      duration: float = float("nan")) -> str:
    text = cond.text or f"expression {cond.op} 0"
    parts = []
    for i in dict.fromkeys(_fluents_of(cond.expr)):
        parts.append(f"{task.fluent_name(i)} = {_fmt_num(values[i])}")
    if DURATION in cond.expr.index.tolist() and duration == duration:
        parts.append(f"?duration = {_fmt_num(duration)}")
    return text + (f" (with {', '.join(parts)})" if parts else "")


def _names(task: GroundTask, facts: tuple[int, ...]) -> str:
    return ", ".join(task.fact_name(i) for i in facts)


def _why(task: GroundTask, cond: Condition, state: State, duration: float) -> tuple[
        semantics.Unsatisfied, list[str]]:
    """The failing parts of a condition and their descriptions."""
    un = semantics.unsatisfied(cond, state, duration)
    words = []
    if un.missing:
        words.append(("the fact " if len(un.missing) == 1 else "the facts ")
                     + _names(task, un.missing) + (" is false" if len(un.missing) == 1 else " are false"))
    if un.present:
        words.append(("the fact " if len(un.present) == 1 else "the facts ")
                     + _names(task, un.present)
                     + (" is true but must be false" if len(un.present) == 1
                        else " are true but must be false"))
    for c in un.numeric:
        words.append("the condition " + _describe_numeric(task, c, state.values, duration)
                     + " does not hold")
    return un, words


def _sentence(words: list[str]) -> str:
    if len(words) <= 1:
        return "".join(words)
    return ", ".join(words[:-1]) + " and " + words[-1]


def _has_nan(cond: Condition, values: np.ndarray) -> bool:
    return any(any(values[i] != values[i] for i in _fluents_of(c.expr)) for c in cond.numeric)


@dataclass
class _Event:
    step: int
    part: Part
    time: float | None
    variants: list[GroundAction]
    duration: float


_INTERFERENCE = {"adds-tested": "adds {items}, which {other} tests",
                 "deletes-tested": "deletes {items}, which {other} tests",
                 "adds-deleted": "adds {items}, which {other} deletes",
                 "changes-read": "changes {items}, which {other} reads"}


def _interference_words(task: GroundTask, why: Interference) -> str:
    """An :class:`Interference` of two events in words ('the first ...')."""
    if why.kind == "assigns":
        return f"both change {task.fluent_name(why.items[0])} and one of them assigns or scales it"
    names = (", ".join(task.fluent_name(i) for i in why.items) if why.kind == "changes-read"
             else _names(task, why.items))
    first, other = ("the first", "the second") if why.first == 0 else ("the second", "the first")
    return f"{first} " + _INTERFERENCE[why.kind].format(items=names, other=other)


def _duration_ok(action: GroundAction, d: float, values: np.ndarray, tol: float) -> list[str]:
    """The violated duration constraints, described."""
    bad = []
    for dc in action.duration:
        v = semantics.evaluate(dc.value, values)
        if v != v:
            bad.append(f"?duration {dc.op} (undefined value)")
            continue
        ok = (abs(d - v) < tol if dc.op == "=" else
              d <= v + tol if dc.op == "<=" else d >= v - tol)
        if not ok:
            bad.append(f"?duration {dc.op} {_fmt_num(v)}")
    return bad


def _metric(task: GroundTask, state: State, makespan: float) -> float | None:
    if task.metric is None:
        return None
    v = semantics.evaluate(task.metric.expr, state.values, total_time=makespan)
    return None if v != v else v


def _unknown_message(task: GroundTask, step: PlanStep, index: int, time: float | None,
                     diagnose: Callable[[str, tuple[str, ...]], str] | None) -> str:
    base = f"{_step(index, step.label, time)}, is not an action of this problem"
    if diagnose is not None:
        try:
            why = diagnose(step.name, step.args)
        except Exception:  # the diagnosis is a courtesy; never let it hide the verdict
            why = ""
        if why:
            return f"{base}: {why.rstrip('.')}."
    if step.name not in task.schemas:
        return f"{base}: the domain has no action named '{step.name}'."
    params = task.schema_parameters[task.schemas.index(step.name)]
    if len(params) != len(step.args):
        return (f"{base}: '{step.name}' takes {len(params)} argument(s) "
                f"({' '.join(v for v, _ in params)}), the plan gives {len(step.args)}.")
    known = {name for name, _ in task.objects}
    unknown = [a for a in step.args if a not in known]
    if unknown:
        return f"{base}: the problem has no object named {', '.join(map(repr, unknown))}."
    return (f"{base}: with these arguments it can never apply (its static "
            "preconditions are false, or the arguments have the wrong types).")


def _entry(task: GroundTask, ev: _Event, happening: int, action: GroundAction, part: Part,
           state: State, un: semantics.Unsatisfied | None = None) -> TraceEntry:
    cond = condition_of(action, part)
    un = un or semantics.unsatisfied(cond, state, ev.duration)
    return TraceEntry(
        happening=happening, step=ev.step, time=ev.time, label=action.label, part=part,
        required=tuple(int(i) for i in cond.pos), forbidden=tuple(int(i) for i in cond.neg),
        numeric_required=tuple(c.text for c in cond.numeric),
        missing=un.missing, present=un.present,
        numeric_failed=tuple(_describe_numeric(task, c, state.values, ev.duration)
                             for c in un.numeric))


def _with_effects(entry: TraceEntry, effect: Effect, before: State, after_event: State,
                  duration: float) -> TraceEntry:
    parts = semantics.active_parts(effect, before, duration)
    added = sorted({int(i) for p in parts for i in p.add})
    deleted = sorted({int(i) for p in parts for i in p.delete} - set(added))
    fluents = sorted({n.fluent for p in parts for n in p.numeric})
    changes = tuple(NumericChange(i, float(before.values[i]), float(after_event.values[i]))
                    for i in fluents)
    return _replace(entry, added=tuple(added), deleted=tuple(deleted), numeric=changes)


def _replace(entry: TraceEntry, **kw: object) -> TraceEntry:
    from dataclasses import replace
    return replace(entry, **kw)  # type: ignore[arg-type]


def _true_facts(state: State) -> tuple[int, ...]:
    return tuple(int(i) for i in np.flatnonzero(state.facts))


def _init_state(task: GroundTask) -> State:
    return State(task.init.copy(), task.init_values.astype(np.float64, copy=True))


def _bound_fault(task: GroundTask, state: State) -> tuple[int, str] | None:
    """The fluent of ``state`` outside its bound, and what a message says of
    it (``(counter c1) = 11, outside its bound 0 <= (counter c1) <= 10``),
    or None."""
    k = semantics.outside_bounds(task.bounds, state.values)
    if k < 0:
        return None
    assert task.bounds is not None
    j = int(task.bounds.fluent[k])
    return j, (f"{task.fluent_name(j)} = {_fmt_num(float(state.values[j]))}, outside its "
               f"bound {bound_text(task, k)}")


# --------------------------------------------------------------- validator
def validate(task: GroundTask, plan: Plan, *, tolerance: float = 0.01,
             diagnose: Callable[[str, tuple[str, ...]], str] | None = None) -> ValidationResult:
    """Check a plan against a grounded task, as VAL would.

    Parameters
    ----------
    task:
        The grounded task.
    plan:
        A sequential or temporal plan (see :mod:`planner.plans.planfile`).
    tolerance:
        VAL's ``-t`` value: events within ``tolerance / 10`` of each other are
        simultaneous, and duration constraints hold within ``tolerance``.
    diagnose:
        ``(name, args) -> str``, an explanation of why a step that is not
        among ``task.actions`` can never apply (the grounder knows what was
        pruned); without it a generic reason is given.

    Returns
    -------
    ValidationResult
        With the first fault, its step and time, a message, and the trace up
        to it.
    """
    if tolerance <= 0:
        raise ValueError("tolerance must be positive")
    index = task.action_index()
    bad = _bound_fault(task, _init_state(task))
    if bad is not None:
        return ValidationResult(False, FailureReason.BOUND,
                                f"The initial state has {bad[1]}.", final_state=_init_state(task))
    for k, s in enumerate(plan.steps):
        if (s.name, s.args) not in index:
            time = s.start if plan.temporal else None
            return ValidationResult(False, FailureReason.UNKNOWN_ACTION,
                                    _unknown_message(task, s, k, time, diagnose),
                                    step=k, time=time)
    if not plan.temporal and task.timed is not None and len(task.timed):
        # VAL runs step k of a sequential plan at time k + 1 when the problem
        # has timed initial literals (found by running it)
        from dataclasses import replace
        plan = Plan(tuple(replace(s, start=float(k + 1)) for k, s in enumerate(plan.steps)),
                    temporal=True, source=plan.source)
    if plan.temporal:
        return _validate_temporal(task, plan, index, tolerance)
    return _validate_sequential(task, plan, index)


def _goal_result(task: GroundTask, state: State, trace: list[TraceEntry], makespan: float,
                 time: float | None, *, empty: bool = False,
                 source: str | None = None) -> ValidationResult:
    """The verdict at the end of the plan.  ``empty``: the plan has no
    steps (an empty file, comments only), which the message says first:
    "the goal is not reached after the last step" would hide it; ``source``
    the plan's file, named when there is one."""
    best: tuple[semantics.Unsatisfied, list[str]] | None = None
    for alt in task.goal:
        if semantics.holds(alt, state):
            return ValidationResult(True, FailureReason.NONE,
                                    "The plan is valid: every step applies and the goal holds at the end.",
                                    metric=_metric(task, state, makespan), makespan=makespan,
                                    trace=tuple(trace), final_state=state)
        un, words = _why(task, alt, state, float("nan"))
        if best is None or un.count() < best[0].count():
            best = (un, words)
    if best is None:  # an empty DNF: the goal is unreachable by construction
        best = (semantics.Unsatisfied((), (), ()), ["the goal is false by construction"])
    un, words = best
    when = "after the last step" if time is None else f"at the end of the plan (time {_fmt_time(time)})"
    if time is not None and task.timed is not None and len(task.timed) and \
            task.timed.time[-1] > time:
        when = (f"after the plan and its last timed literal (time "
                f"{_fmt_time(float(task.timed.time[-1]))})")
    msg = f"The goal is not reached {when}: {_sentence(words)}."
    if empty:
        timed = task.timed is not None and len(task.timed) > 0
        when = (f"after the last timed literal (time {_fmt_time(float(task.timed.time[-1]))})"
                if timed else "in the initial state")
        where = f" ({source} holds no step line)" if source and source[0] != "<" else ""
        msg = (f"The plan has no steps{where}, and the goal does not hold {when}: "
               f"{_sentence(words)}.")
    return ValidationResult(False, FailureReason.GOAL, msg, metric=None, makespan=makespan,
                            trace=tuple(trace), final_state=state,
                            goal_missing=un.missing, goal_present=un.present)


def _best_variant(task: GroundTask, variants: list[GroundAction], part: Part, state: State,
                  duration: float) -> tuple[GroundAction, semantics.Unsatisfied, list[str]]:
    best = None
    for v in variants:
        un, words = _why(task, condition_of(v, part), state, duration)
        if best is None or un.count() < best[1].count():
            best = (v, un, words)
    assert best is not None
    return best


def _numeric_fault(task: GroundTask, effect: Effect, before: State, after: State,
                   duration: float) -> str | None:
    for p in semantics.active_parts(effect, before, duration):
        for n in p.numeric:
            if after.values[n.fluent] != after.values[n.fluent] or math.isinf(after.values[n.fluent]):
                reads = [i for i in _fluents_of(n.value)] + ([n.fluent] if n.op != "assign" else [])
                undefined = [task.fluent_name(i) for i in dict.fromkeys(reads)
                             if before.values[i] != before.values[i]]
                why = (f"{', '.join(undefined)} {'is' if len(undefined) == 1 else 'are'} undefined"
                       if undefined else "it divides by zero")
                return f"its effect {n.text or task.fluent_name(n.fluent)} cannot be computed: {why}"
    return None


def _validate_sequential(task: GroundTask, plan: Plan,
                         index: dict[tuple[str, tuple[str, ...]], tuple[int, ...]]) -> ValidationResult:
    state = _init_state(task)
    trace: list[TraceEntry] = []
    for k, s in enumerate(plan.steps):
        variants = [task.actions[i] for i in index[(s.name, s.args)]]
        if any(v.durative for v in variants):
            return ValidationResult(
                False, FailureReason.PLAN_FORM,
                f"{_step(k, s.label)}, is a durative action, so this domain needs a temporal plan: "
                f"write each step as 'time: {s.label} [duration]'.",
                step=k, makespan=float(len(plan.steps)), trace=tuple(trace), final_state=state)
        ev = _Event(k, "instant", None, variants, float("nan"))
        chosen = next((v for v in variants if semantics.holds(v.start, state)), None)
        if chosen is None:
            v, un, words = _best_variant(task, variants, "instant", state, float("nan"))
            trace.append(_entry(task, ev, k, v, "instant", state, un))
            reason = FailureReason.NUMERIC if _has_nan(v.start, state.values) and un.numeric \
                else FailureReason.PRECONDITION
            return ValidationResult(
                False, reason,
                f"{_step(k, s.label)}, cannot be applied: its precondition fails because "
                f"{_sentence(words)}.",
                step=k, makespan=float(len(plan.steps)), trace=tuple(trace), final_state=state)
        after = semantics.apply(chosen.start_effect, state)
        entry = _with_effects(_entry(task, ev, k, chosen, "instant", state), chosen.start_effect,
                              state, after, float("nan"))
        fault = _numeric_fault(task, chosen.start_effect, state, after, float("nan"))
        if fault:
            trace.append(entry)
            return ValidationResult(False, FailureReason.NUMERIC,
                                    f"{_step(k, s.label)}, fails: {fault}.", step=k,
                                    makespan=float(len(plan.steps)), trace=tuple(trace),
                                    final_state=state)
        state = close(task.derived, after)
        trace.append(_replace(entry, state_after=_true_facts(state)))
        bad = _bound_fault(task, state)
        if bad is not None:
            return ValidationResult(False, FailureReason.BOUND,
                                    f"{_step(k, s.label)}, leaves {bad[1]}.", step=k,
                                    makespan=float(len(plan.steps)), trace=tuple(trace),
                                    final_state=state)
    return _goal_result(task, state, trace, float(len(plan.steps)), None, empty=not plan.steps,
                        source=plan.source)


def _happenings(task: GroundTask, plan: Plan,
                index: dict[tuple[str, tuple[str, ...]], tuple[int, ...]],
                tolerance: float, ids: list[int] | None = None,
                ) -> tuple[list[list[_Event]], float] | ValidationResult:
    """The events of the plan grouped into happenings as VAL groups them,
    and the makespan; a PLAN_FORM failure for a step without its times.
    ``ids``: the step number each event carries, per plan step (default
    its position)."""
    events: list[_Event] = []
    makespan = 0.0
    for j, s in enumerate(plan.steps):
        k = j if ids is None else ids[j]
        variants = [task.actions[i] for i in index[(s.name, s.args)]]
        if s.start is None:
            return ValidationResult(False, FailureReason.PLAN_FORM,
                                    f"{_step(k, s.label)}, has no start time in a temporal plan.",
                                    step=k)
        if variants[0].durative:
            if s.duration is None:
                return ValidationResult(
                    False, FailureReason.PLAN_FORM,
                    f"{_step(k, s.label, s.start)}, is a durative action but the plan gives it "
                    f"no duration: write '{_fmt_time(s.start)}: {s.label} [d]'.",
                    step=k, time=s.start)
            events.append(_Event(k, "start", s.start, variants, s.duration))
            events.append(_Event(k, "end", s.start + s.duration, variants, s.duration))
            makespan = max(makespan, s.start, s.start + s.duration)
        else:
            events.append(_Event(k, "instant", s.start, variants, float("nan")))
            makespan = max(makespan, s.start)
    n = len(plan.steps)  # a timed literal's event has step n + its index
    events.extend(_Event(n + k, "instant", t, [a], float("nan"))
                  for k, (t, a) in enumerate(timed_actions(task)))
    window = tolerance / 10
    groups: list[list[_Event]] = []
    first_time = -math.inf
    for ev in sorted(events, key=lambda e: e.time):  # stable: plan order within a time
        assert ev.time is not None
        if groups and ev.time <= first_time + window:  # VAL's test, in doubles
            groups[-1].append(ev)
        else:
            groups.append([ev])
            first_time = ev.time
    return groups, makespan


@dataclass
class _Run:
    """A temporal validation between its phases: the happenings, the state
    before the current one, the trace so far, and per durative step the
    variants still alive and its start/end happenings."""

    task: GroundTask
    plan: Plan
    tolerance: float
    groups: list[list[_Event]]
    makespan: float
    state: State
    trace: list[TraceEntry] = field(default_factory=list)
    alive: dict[int, list[GroundAction]] = field(default_factory=dict)
    start_h: dict[int, int] = field(default_factory=dict)
    end_h: dict[int, int] = field(default_factory=dict)
    tracing: bool = True      # False: no trace of the passing events (a verdict only)

    def index_happenings(self) -> None:
        self.start_h.clear()
        self.end_h.clear()
        for h, group in enumerate(self.groups):
            for ev in group:
                if ev.part == "start":
                    self.start_h[ev.step] = h
                elif ev.part == "end":
                    self.end_h[ev.step] = h

    def fail(self, reason: FailureReason, msg: str, step: int | None,
             time: float | None) -> ValidationResult:
        if step is not None and step >= len(self.plan.steps):
            step = None  # a timed literal is not a step of the plan
        return ValidationResult(False, reason, msg, step=step, time=time, makespan=self.makespan,
                                trace=tuple(self.trace), final_state=self.state)

    def timed(self, ev: "_Event") -> bool:
        """Whether ``ev`` is a timed initial literal's event."""
        return ev.step >= len(self.plan.steps)

    def who(self, ev: "_Event", action: GroundAction, *, first: bool = False) -> str:
        """How a message names the event's step or timed literal."""
        if self.timed(ev):
            return f"{'The' if first else 'the'} timed initial literal {action.label}"
        return _step(ev.step, action.label, ev.time, first=first)

    def entry(self, ev: "_Event", h: int, action: GroundAction, part: Part, state: State,
              un: semantics.Unsatisfied | None = None) -> TraceEntry:
        e = _entry(self.task, ev, h, action, part, state, un)
        if self.timed(ev):
            e = _replace(e, part="timed", step=ev.step - len(self.plan.steps))
        return e


def _validate_temporal(task: GroundTask, plan: Plan,
                       index: dict[tuple[str, tuple[str, ...]], tuple[int, ...]],
                       tolerance: float) -> ValidationResult:
    timed = _happenings(task, plan, index, tolerance)
    if isinstance(timed, ValidationResult):
        return timed
    groups, makespan = timed
    run = _Run(task, plan, tolerance, groups, makespan, _init_state(task))
    run.index_happenings()
    fault = _run_happenings(run, 0)
    if fault is not None:
        return fault
    return _goal_result(task, run.state, run.trace, makespan, makespan, empty=not plan.steps,
                        source=plan.source)


def _run_happenings(run: _Run, first: int,
                    before: Callable[[int], None] | None = None) -> ValidationResult | None:
    """The four phases for happenings ``first`` onwards; the first fault or
    None.  ``before(h)`` is called before happening ``h``.  A step is
    dropped from ``run.alive`` after its end happening (no phase looks at
    it again), so the invariant phase costs the steps running, not all."""
    for h in range(first, len(run.groups)):
        if before is not None:
            before(h)
        chosen = _conditions(run, h)
        if isinstance(chosen, ValidationResult):
            return chosen
        fault = _mutex(run, h, chosen) or _effects(run, h, chosen) or _invariants(run, h)
        if fault is not None:
            return fault
        for k in [k for k in run.alive if run.end_h.get(k, -1) <= h]:
            del run.alive[k]
    return None


class StepsApply:
    """Whether every step of a temporal plan applies (:func:`validate`'s
    verdict is valid or GOAL), for a plan checked again and again as it
    grows or as a few steps move, as the scheduler does.

    Each call groups the events as :func:`validate` does, and simulates
    only from the first happening that differs from the previous call's,
    starting from the state kept before it; a call whose happenings agree
    with the previous one's up to its failure fails again there.  No trace
    is built.  The verdict is that of ``validate(task, Plan(sorted steps))``
    (the tests compare them); the steps are given in a fixed order (the
    scheduler's sequence order) and carry that number as their identity.
    """

    def __init__(self, task: GroundTask, *, tolerance: float = 0.01,
                 index: dict[tuple[str, tuple[str, ...]], tuple[int, ...]] | None = None) -> None:
        if tolerance <= 0:
            raise ValueError("tolerance must be positive")
        self.task = task
        self.tolerance = tolerance
        self.index = task.action_index() if index is None else index
        self._keys: list[tuple] = []     # per happening of the last call: its events
        self._saved: list[tuple[State, dict[int, list[GroundAction]]]] = []  # state before it
        self._failed_at: int | None = None

    def __call__(self, steps: list[PlanStep]) -> bool:
        """``steps``: timed plan steps, in their fixed order."""
        order = sorted(range(len(steps)), key=lambda k: (steps[k].start, k))
        for s in steps:
            if (s.name, s.args) not in self.index:
                return False
        timed = _happenings(self.task, Plan(tuple(steps[k] for k in order), temporal=True),
                            self.index, self.tolerance, ids=order)
        if isinstance(timed, ValidationResult):
            return False
        groups, makespan = timed
        n = len(steps)  # events from n on are timed literals, the same on every call
        keys = [tuple((e.step, e.part, e.time, e.duration)
                      + ((steps[e.step].name, steps[e.step].args) if e.step < n else ())
                      for e in g) for g in groups]
        same = 0
        while same < min(len(keys), len(self._keys)) and keys[same] == self._keys[same]:
            same += 1
        if self._failed_at is not None and same > self._failed_at:
            return False
        first = min(same, len(self._saved) - 1) if self._saved else 0
        state, alive = self._saved[first] if self._saved else (_init_state(self.task), {})
        del self._saved[first:]
        run = _Run(self.task, Plan(tuple(steps), temporal=True), self.tolerance, groups,
                   makespan, state, alive=dict(alive), tracing=False)
        run.index_happenings()
        self._keys = keys
        fault = _run_happenings(run, first,
                                lambda h: self._saved.append((run.state, dict(run.alive))))
        if fault is not None:
            self._failed_at = len(self._saved) - 1
            return False
        self._failed_at = None
        self._saved.append((run.state, dict(run.alive)))
        return True


def _conditions(run: _Run, h: int) -> list[tuple[_Event, GroundAction]] | ValidationResult:
    """Phase 1: every event's condition (and a start's duration) in the
    state before happening ``h``; the variant each event applies."""
    task, state = run.task, run.state
    chosen: list[tuple[_Event, GroundAction]] = []
    for ev in run.groups[h]:
        if run.timed(ev):  # no condition
            chosen.append((ev, ev.variants[0]))
            continue
        s = run.plan.steps[ev.step]
        pool = run.alive.get(ev.step, ev.variants) if ev.part == "end" else ev.variants
        cands = [v for v in pool if semantics.holds(condition_of(v, ev.part), state, ev.duration)]
        if not cands:
            v, un, words = _best_variant(task, pool, ev.part, state, ev.duration)
            run.trace.extend(run.entry(e, h, w, e.part, state) for e, w in chosen)
            run.trace.append(_entry(task, ev, h, v, ev.part, state, un))
            if un.numeric and _has_nan(condition_of(v, ev.part), state.values):
                reason = FailureReason.NUMERIC
            elif ev.part == "end":
                reason = FailureReason.END_CONDITION
            else:
                reason = FailureReason.PRECONDITION
            what = {"start": "cannot start: its at-start condition fails",
                    "end": "cannot end: its at-end condition fails",
                    "instant": "cannot be applied: its precondition fails"}[ev.part]
            return run.fail(reason, f"{_step(ev.step, s.label, ev.time)}, {what} because "
                                    f"{_sentence(words)}.{_hint(run, h, ev, un)}",
                            ev.step, ev.time)
        if ev.part == "start":
            ok = [v for v in cands if not _duration_ok(v, ev.duration, state.values, run.tolerance)]
            if not ok:
                bad = _duration_ok(cands[0], ev.duration, state.values, run.tolerance)
                run.trace.extend(run.entry(e, h, w, e.part, state) for e, w in chosen)
                run.trace.append(_entry(task, ev, h, cands[0], "start", state))
                return run.fail(FailureReason.DURATION,
                                f"{_step(ev.step, s.label, ev.time)}, has duration "
                                f"{_fmt_num(ev.duration)}, but its duration must satisfy "
                                f"{' and '.join(bad)} (within the tolerance {run.tolerance:g}).",
                                ev.step, ev.time)
            cands = ok
            run.alive[ev.step] = cands
        chosen.append((ev, cands[0]))
    return chosen


def _hint(run: _Run, h: int, ev: _Event, un: semantics.Unsatisfied) -> str:
    """Where VAL users stumble: a fact the failing event needs is made so by
    another step in the same happening (whose events all see the state
    before it), or by one less than the tolerance later."""
    need_true, need_false = set(un.missing), set(un.present)
    if not (need_true or need_false):
        return ""
    assert ev.time is not None
    for g in range(h, len(run.groups)):
        group = run.groups[g]
        if g > h and group[0].time > ev.time + run.tolerance:
            break
        for e in group:
            if e.step == ev.step:
                continue
            pool = run.alive.get(e.step, e.variants) if e.part == "end" else e.variants
            for w in pool:
                t = touch(w, e.part)
                made = [f"makes {_names(run.task, tuple(sorted(fs)))} {word}"
                        for fs, word in ((t.adds & need_true, "true"),
                                         (t.dels & need_false, "false")) if fs]
                if not made:
                    continue
                who = run.who(e, w)
                if e.part != "instant":
                    who = f"the {e.part} of {who},"
                assert e.time is not None
                when = ("in the same happening, and the events of a happening all see the state "
                        "before it" if g == h else
                        f"only {_fmt_num(round(e.time - ev.time, 6))} later")
                verb = {"start": "start", "end": "end"}.get(ev.part, "apply")
                return (f" Hint: {who} {' and '.join(made)} {when}; {verb} this step at least "
                        f"the tolerance {run.tolerance:g} after it.")
    return ""


def _mutex(run: _Run, h: int, chosen: list[tuple[_Event, GroundAction]]) -> ValidationResult | None:
    """Phase 2: no two events of happening ``h`` (of different steps) may
    interfere."""
    if len({ev.step for ev, _ in chosen}) < 2:
        return None
    touches = [touch(v, ev.part) for ev, v in chosen]
    for i in range(len(chosen)):
        for j in range(i + 1, len(chosen)):
            (ei, vi), (ej, vj) = chosen[i], chosen[j]
            if ei.step == ej.step:
                continue
            why = interference(touches[i], touches[j])
            if why is None:
                continue
            run.trace.append(run.entry(ei, h, vi, ei.part, run.state))
            run.trace.append(run.entry(ej, h, vj, ej.part, run.state))
            gap = abs((ej.time or 0.0) - (ei.time or 0.0))
            apart = ("at the same time" if gap == 0 else
                     f"only {_fmt_num(gap)} apart, which counts as simultaneous "
                     f"(events within tolerance/10 = {_fmt_num(run.tolerance / 10)} are one "
                     "happening)")
            one = (run.who(ei, vi) if run.timed(ei) else
                   f"the {_part_word(ei.part)} of {run.who(ei, vi)},")
            other = (run.who(ej, vj) if run.timed(ej) else
                     f"the {_part_word(ej.part)} of {run.who(ej, vj)},")
            fault = ei if run.timed(ej) else ej
            advice = ("Move the step at least the tolerance "
                      f"{run.tolerance:g} away from the literal's time."
                      if run.timed(ei) or run.timed(ej) else
                      f"Separate them by at least the tolerance {run.tolerance:g}.")
            if run.timed(ei) and run.timed(ej):
                advice = "Two timed literals at one time must not contradict each other."
            return run.fail(FailureReason.MUTEX,
                            f"{one[0].upper() + one[1:]} and {other} happen {apart} and "
                            f"interfere: {_interference_words(run.task, why)}. {advice}",
                            fault.step, fault.time)
    return None


def _effects(run: _Run, h: int,
             chosen: list[tuple[_Event, GroundAction]]) -> ValidationResult | None:
    """Phase 3: apply every effect of happening ``h`` (they commute, since
    no two interfere)."""
    before = new = run.state
    entries = []
    for ev, v in chosen:
        eff = effect_of(v, ev.part)
        one = semantics.apply(eff, before, ev.duration)
        fault = _numeric_fault(run.task, eff, before, one, ev.duration)
        if run.tracing or fault:
            entry = _with_effects(run.entry(ev, h, v, ev.part, before), eff, before, one,
                                  ev.duration)
        if fault:
            run.trace.extend(entries)
            run.trace.append(entry)
            return run.fail(FailureReason.NUMERIC,
                            f"{_step(ev.step, run.plan.steps[ev.step].label, ev.time)}, fails: "
                            f"{fault}.", ev.step, ev.time)
        new = semantics.apply(eff, new, ev.duration) if new is not before else one
        if run.tracing:
            entries.append(entry)
    run.state = close(run.task.derived, new)
    if run.tracing:
        after_facts = _true_facts(new)
        run.trace.extend(_replace(e, state_after=after_facts) for e in entries)
    bad = _bound_fault(run.task, run.state)
    if bad is not None:
        # the step to blame: the first event of the happening that changes it
        ev = next((ev for ev, v in chosen
                   if any(n.fluent == bad[0] for n in effect_of(v, ev.part).numeric)),
                  chosen[0][0])
        if run.timed(ev):
            return run.fail(FailureReason.BOUND, f"The happening at time "
                            f"{_fmt_time(ev.time or 0.0)} leaves {bad[1]}.", None, ev.time)
        return run.fail(FailureReason.BOUND,
                        f"{_step(ev.step, run.plan.steps[ev.step].label, ev.time)}, leaves "
                        f"{bad[1]}.", ev.step, ev.time)
    return None


def _invariants(run: _Run, h: int) -> ValidationResult | None:
    """Phase 4: the over-all condition of every step running across
    happening ``h``, in the state after it."""
    t = run.groups[h][0].time
    assert t is not None
    for k in sorted(run.alive):
        if not run.start_h.get(k, -1) <= h < run.end_h.get(k, -1):
            continue
        s = run.plan.steps[k]
        d = s.duration if s.duration is not None else float("nan")
        keep = [v for v in run.alive[k] if semantics.holds(v.overall, run.state, d)]
        if keep:
            run.alive[k] = keep
            continue
        v, un, words = _best_variant(run.task, run.alive[k], "overall", run.state, d)
        run.trace.append(_entry(run.task, _Event(k, "overall", t, run.alive[k], d), h, v,
                                "overall", run.state, un))
        reason = (FailureReason.NUMERIC if un.numeric and _has_nan(v.overall, run.state.values)
                  else FailureReason.INVARIANT)
        assert s.start is not None
        return run.fail(reason,
                        f"{_step(k, s.label)}, running from {_fmt_time(s.start)} to "
                        f"{_fmt_time(s.start + d)}, needs its over-all condition throughout, "
                        f"but after time {_fmt_time(t)} {_sentence(words)}.", k, t)
    return None


def _part_word(part: Part) -> str:
    return {"start": "start", "end": "end", "instant": "action", "overall": "invariant"}[part]


__all__ = ["FailureReason", "NumericChange", "StepsApply", "TraceEntry", "ValidationResult",
           "validate"]
