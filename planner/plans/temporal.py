"""The temporal validator's phases (PDDL 2.1 as VAL implements it; the
rules are listed in :mod:`planner.plans.validate`'s docstring)::

    happenings: group the events (sorted by time)           happenings
    for each happening H:                                   run_happenings
        conditions        every event's condition before H  _conditions
        mutual exclusion  no two events of H interfere      _mutex
        effects           every effect of H applied         _effects
        invariants        over-all conditions across H      _invariants

:class:`Run` carries a validation between its phases; :class:`StepsApply`
runs the same phases for the scheduler, resuming from the first happening
that changed since its previous call; :mod:`planner.plans.execute` runs them
up to a time.
"""

from __future__ import annotations

import math
from collections.abc import Callable
from dataclasses import dataclass, field, replace

from planner.grounding import semantics
from planner.grounding.derived import close
from planner.grounding.interference import Part, condition_of, effect_of, interference, touch
from planner.grounding.preferences import has_during
from planner.grounding.semantics import State
from planner.grounding.task import GroundAction, GroundTask
from planner.plans.events import (StepEvent, best_variant, bound_fault, duration_faults,
                                  goal_result, has_nan, init_state, numeric_fault, trace_entry,
                                  true_facts, with_effects)
from planner.plans.plan import Plan, PlanStep
from planner.plans.timed_events import timed_actions
from planner.plans.constraints import with_constraints
from planner.plans.verdict import FailureReason, TraceEntry, ValidationResult
from planner.plans.wording import (fact_list, fmt_num, fmt_time, interference_words, part_word,
                                   sentence, step_words)
from planner.tolerance import VAL_TOLERANCE


def happenings(task: GroundTask, plan: Plan,
               index: dict[tuple[str, tuple[str, ...]], tuple[int, ...]],
               tolerance: float, ids: list[int] | None = None,
               ) -> tuple[list[list[StepEvent]], float] | ValidationResult:
    """The events of the plan grouped into happenings as VAL groups them,
    and the makespan; a PLAN_FORM failure for a step without its times.
    ``ids``: the step number each event carries, per plan step (default
    its position)."""
    events: list[StepEvent] = []
    makespan = 0.0
    for j, s in enumerate(plan.steps):
        k = j if ids is None else ids[j]
        variants = [task.actions[i] for i in index[(s.name, s.args)]]
        if s.start is None:
            return ValidationResult(False, FailureReason.PLAN_FORM,
                                    f"{step_words(k, s.label)}, has no start time in a temporal plan.",
                                    step=k)
        if variants[0].durative:
            if s.duration is None:
                return ValidationResult(
                    False, FailureReason.PLAN_FORM,
                    f"{step_words(k, s.label, s.start)}, is a durative action but the plan gives it "
                    f"no duration: write '{fmt_time(s.start)}: {s.label} [d]'.",
                    step=k, time=s.start)
            events.append(StepEvent(k, "start", s.start, variants, s.duration))
            events.append(StepEvent(k, "end", s.start + s.duration, variants, s.duration))
            makespan = max(makespan, s.start, s.start + s.duration)
        else:
            events.append(StepEvent(k, "instant", s.start, variants, float("nan")))
            makespan = max(makespan, s.start)
    n = len(plan.steps)  # a timed literal's event has step n + its index
    events.extend(StepEvent(n + k, "instant", t, [a], float("nan"))
                  for k, (t, a) in enumerate(timed_actions(task)))
    window = tolerance / 10
    groups: list[list[StepEvent]] = []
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
class Run:
    """A temporal validation between its phases: the happenings, the state
    before the current one, the trace so far, and per durative step the
    variants still alive and its start/end happenings."""

    task: GroundTask
    plan: Plan
    tolerance: float
    groups: list[list[StepEvent]]
    makespan: float
    state: State
    trace: list[TraceEntry] = field(default_factory=list)
    alive: dict[int, list[GroundAction]] = field(default_factory=dict)
    start_h: dict[int, int] = field(default_factory=dict)
    end_h: dict[int, int] = field(default_factory=dict)
    tracing: bool = True      # False: no trace of the passing events (a verdict only)
    #: the trajectory, (time, state) after each happening, when the task has
    #: PDDL 3 constraints or over-all preferences to check on it (None: not
    #: recorded)
    states: list | None = None
    #: per state of ``states``, how a message names it
    where: list = field(default_factory=lambda: ["in the initial state"])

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

    def timed(self, ev: "StepEvent") -> bool:
        """Whether ``ev`` is a timed initial literal's event."""
        return ev.step >= len(self.plan.steps)

    def who(self, ev: "StepEvent", action: GroundAction, *, first: bool = False) -> str:
        """How a message names the event's step or timed literal."""
        if self.timed(ev):
            return f"{'The' if first else 'the'} timed initial literal {action.label}"
        return step_words(ev.step, action.label, ev.time, first=first)

    def entry(self, ev: "StepEvent", h: int, action: GroundAction, part: Part, state: State,
              un: semantics.Unsatisfied | None = None) -> TraceEntry:
        e = trace_entry(self.task, ev, h, action, part, state, un)
        if self.timed(ev):
            e = replace(e, part="timed", step=ev.step - len(self.plan.steps))
        return e


def validate_temporal(task: GroundTask, plan: Plan,
                      index: dict[tuple[str, tuple[str, ...]], tuple[int, ...]],
                      tolerance: float) -> ValidationResult:
    timed = happenings(task, plan, index, tolerance)
    if isinstance(timed, ValidationResult):
        return timed
    groups, makespan = timed
    run = Run(task, plan, tolerance, groups, makespan, init_state(task))
    if task.constraints or has_during(task):
        run.states = [(0.0, run.state)]
    run.index_happenings()
    fault = run_happenings(run, 0)
    if fault is not None:
        return fault
    result = goal_result(task, run.state, run.trace, makespan, makespan, empty=not plan.steps,
                         source=plan.source)
    steps = [(s.label, s.start, s.start + s.duration) for s in plan.steps
             if s.start is not None and s.duration is not None]
    return with_constraints(task, result, run.states, run.where, steps, tolerance / 10)


def run_happenings(run: Run, first: int,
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

    def __init__(self, task: GroundTask, *, tolerance: float = VAL_TOLERANCE,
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
        timed = happenings(self.task, Plan(tuple(steps[k] for k in order), temporal=True),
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
        state, alive = self._saved[first] if self._saved else (init_state(self.task), {})
        del self._saved[first:]
        run = Run(self.task, Plan(tuple(steps), temporal=True), self.tolerance, groups,
                  makespan, state, alive=dict(alive), tracing=False)
        run.index_happenings()
        self._keys = keys
        fault = run_happenings(run, first,
                               lambda h: self._saved.append((run.state, dict(run.alive))))
        if fault is not None:
            self._failed_at = len(self._saved) - 1
            return False
        self._failed_at = None
        self._saved.append((run.state, dict(run.alive)))
        return True


def _conditions(run: Run, h: int) -> list[tuple[StepEvent, GroundAction]] | ValidationResult:
    """Phase 1: every event's condition (and a start's duration) in the
    state before happening ``h``; the variant each event applies."""
    task, state = run.task, run.state
    chosen: list[tuple[StepEvent, GroundAction]] = []
    for ev in run.groups[h]:
        if run.timed(ev):  # no condition
            chosen.append((ev, ev.variants[0]))
            continue
        s = run.plan.steps[ev.step]
        pool = run.alive.get(ev.step, ev.variants) if ev.part == "end" else ev.variants
        cands = [v for v in pool if semantics.holds(condition_of(v, ev.part), state, ev.duration)]
        if not cands:
            v, un, words = best_variant(task, pool, ev.part, state, ev.duration)
            run.trace.extend(run.entry(e, h, w, e.part, state) for e, w in chosen)
            run.trace.append(trace_entry(task, ev, h, v, ev.part, state, un))
            if un.numeric and has_nan(condition_of(v, ev.part), state.values):
                reason = FailureReason.NUMERIC
            elif ev.part == "end":
                reason = FailureReason.END_CONDITION
            else:
                reason = FailureReason.PRECONDITION
            what = {"start": "cannot start: its at-start condition fails",
                    "end": "cannot end: its at-end condition fails",
                    "instant": "cannot be applied: its precondition fails"}[ev.part]
            return run.fail(reason, f"{step_words(ev.step, s.label, ev.time)}, {what} because "
                                    f"{sentence(words)}.{_hint(run, h, ev, un)}",
                            ev.step, ev.time)
        if ev.part == "start":
            ok = [v for v in cands if not duration_faults(v, ev.duration, state.values, run.tolerance)]
            if not ok:
                bad = duration_faults(cands[0], ev.duration, state.values, run.tolerance)
                run.trace.extend(run.entry(e, h, w, e.part, state) for e, w in chosen)
                run.trace.append(trace_entry(task, ev, h, cands[0], "start", state))
                return run.fail(FailureReason.DURATION,
                                f"{step_words(ev.step, s.label, ev.time)}, has duration "
                                f"{fmt_num(ev.duration)}, but its duration must satisfy "
                                f"{' and '.join(bad)} (within the tolerance {run.tolerance:g}).",
                                ev.step, ev.time)
            cands = ok
            run.alive[ev.step] = cands
        chosen.append((ev, cands[0]))
    return chosen


def _hint(run: Run, h: int, ev: StepEvent, un: semantics.Unsatisfied) -> str:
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
                made = [f"makes {fact_list(run.task, tuple(sorted(fs)))} {word}"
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
                        f"only {fmt_num(round(e.time - ev.time, 6))} later")
                verb = {"start": "start", "end": "end"}.get(ev.part, "apply")
                return (f" Hint: {who} {' and '.join(made)} {when}; {verb} this step at least "
                        f"the tolerance {run.tolerance:g} after it.")
    return ""


def _mutex(run: Run, h: int, chosen: list[tuple[StepEvent, GroundAction]]) -> ValidationResult | None:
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
                     f"only {fmt_num(gap)} apart, which counts as simultaneous "
                     f"(events within tolerance/10 = {fmt_num(run.tolerance / 10)} are one "
                     "happening)")
            one = (run.who(ei, vi) if run.timed(ei) else
                   f"the {part_word(ei.part)} of {run.who(ei, vi)},")
            other = (run.who(ej, vj) if run.timed(ej) else
                     f"the {part_word(ej.part)} of {run.who(ej, vj)},")
            fault = ei if run.timed(ej) else ej
            advice = ("Move the step at least the tolerance "
                      f"{run.tolerance:g} away from the literal's time."
                      if run.timed(ei) or run.timed(ej) else
                      f"Separate them by at least the tolerance {run.tolerance:g}.")
            if run.timed(ei) and run.timed(ej):
                advice = "Two timed literals at one time must not contradict each other."
            return run.fail(FailureReason.MUTEX,
                            f"{one[0].upper() + one[1:]} and {other} happen {apart} and "
                            f"interfere: {interference_words(run.task, why)}. {advice}",
                            fault.step, fault.time)
    return None


def _effects(run: Run, h: int,
             chosen: list[tuple[StepEvent, GroundAction]]) -> ValidationResult | None:
    """Phase 3: apply every effect of happening ``h`` (they commute, since
    no two interfere)."""
    before = new = run.state
    entries = []
    for ev, v in chosen:
        eff = effect_of(v, ev.part)
        one = semantics.apply(eff, before, ev.duration)
        fault = numeric_fault(run.task, eff, before, one, ev.duration)
        if run.tracing or fault:
            entry = with_effects(run.entry(ev, h, v, ev.part, before), eff, before, one,
                                 ev.duration)
        if fault:
            run.trace.extend(entries)
            run.trace.append(entry)
            return run.fail(FailureReason.NUMERIC,
                            f"{step_words(ev.step, run.plan.steps[ev.step].label, ev.time)}, fails: "
                            f"{fault}.", ev.step, ev.time)
        new = semantics.apply(eff, new, ev.duration) if new is not before else one
        if run.tracing:
            entries.append(entry)
    run.state = close(run.task.derived, new)
    if run.states is not None:
        # VAL checks the constraints before an end happening too (its
        # invariant check), in the state before it at the happening's time
        t = run.groups[h][0].time
        words = _state_words(run, chosen)
        if any(ev.part == "end" for ev, _ in chosen):
            run.states.append((t, before))
            run.where.append(f"just before {words}")
        run.states.append((t, run.state))
        run.where.append(f"at {words}")
    if run.tracing:
        after_facts = true_facts(new)
        run.trace.extend(replace(e, state_after=after_facts) for e in entries)
    bad = bound_fault(run.task, run.state)
    if bad is not None:
        # the step to blame: the first event of the happening that changes it
        ev = next((ev for ev, v in chosen
                   if any(n.fluent == bad[0] for n in effect_of(v, ev.part).numeric)),
                  chosen[0][0])
        if run.timed(ev):
            return run.fail(FailureReason.BOUND, f"The happening at time "
                            f"{fmt_time(ev.time or 0.0)} leaves {bad[1]}.", None, ev.time)
        return run.fail(FailureReason.BOUND,
                        f"{step_words(ev.step, run.plan.steps[ev.step].label, ev.time)}, leaves "
                        f"{bad[1]}.", ev.step, ev.time)
    return None


def _state_words(run: Run, chosen: list[tuple[StepEvent, GroundAction]]) -> str:
    """How a message names the state after a happening: by its first step's
    event ("the end of step 2, (drive t l1 l3)"), else its timed literal."""
    for ev, v in chosen:
        if not run.timed(ev):
            what = {"start": "the start of ", "end": "the end of "}.get(ev.part, "")
            return what + step_words(ev.step, v.label, first=False)
    ev, v = chosen[0]
    return f"the timed initial literal {v.label}"


def _invariants(run: Run, h: int) -> ValidationResult | None:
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
        v, un, words = best_variant(run.task, run.alive[k], "overall", run.state, d)
        run.trace.append(trace_entry(run.task, StepEvent(k, "overall", t, run.alive[k], d), h, v,
                                     "overall", run.state, un))
        reason = (FailureReason.NUMERIC if un.numeric and has_nan(v.overall, run.state.values)
                  else FailureReason.INVARIANT)
        assert s.start is not None
        return run.fail(reason,
                        f"{step_words(k, s.label)}, running from {fmt_time(s.start)} to "
                        f"{fmt_time(s.start + d)}, needs its over-all condition throughout, "
                        f"but after time {fmt_time(t)} {sentence(words)}.", k, t)
    return None


__all__ = ["Run", "StepsApply", "happenings", "run_happenings", "validate_temporal"]
