"""Re-planning: the mission changed while it ran; a new plan from now on.

The data flow (``planner replan``, :func:`planner.api.replan`, the
unified-planning engine's :meth:`~planner.compare.engine.GeneticPlanner.replan`)::

    old plan, T ──► plans/execute.py: the state at T (finished steps done,
                    running ones finished, or aborted with their start
                    effects kept), the remaining steps shifted by -T
                ──► pddl/event.py: the event's changes (facts, fluents,
                    objects, goals) applied to that state, checked
                ──► pddl/writer.py: the state as a problem file (--state-out),
                    written from the problem that is searched (the writer
                    reads back exactly)
                ──► grounding/restate.py: the old task with the state's facts,
                    values and goal (the same actions, no grounding; its
                    kernel arrays kept for the next re-plans, ga/restated.py)
                    when the event adds no object and changes no static;
                    grounding/extend.py: the old task extended by the
                    bindings of the objects an event adds (the task
                    grounding the state gives, most of it not grounded
                    again); else the state problem grounded
                ──► the remaining steps still valid there? returned unchanged
                    (validated, no search)
                ──► else the genetic search, warm-started (ga/heuristics/seeds.py): the
                    remaining steps and their repair (achiever chains for
                    the goals they miss) evaluated first, a valid one
                    reported at once (anytime), then the population built
                    around them (not at all when the run stops at its
                    first plan)
                ──► steps of an agent still busy with a running step moved
                    after its end; validated; times relative to the state (0 = T)

Times: the new plan's times count from the state file's start (time 0 is
the re-planning time T), which is what VAL checks against the state file:
``Validate DOMAIN STATE NEWPLAN``.  Add T for mission time (the Gantt chart
does).  Running steps that finish are in the state as done (their effects
counted at T, a commitment: their energy is already spent); so that the new
plan stays physically right, no step of their agent starts before their end.
"""

from __future__ import annotations

import dataclasses
import time
from dataclasses import dataclass
from typing import TYPE_CHECKING, Callable

import numpy as np

from planner.api.solving import (CheckedPlan, Loaded, SolveOutcome, load_models, search_support,
                                 solve)
from planner.grounding.bounds import bounded_like
from planner.grounding.extend import extend
from planner.grounding.restate import restate
from planner.pddl.event import Event, apply_event
from planner.pddl.parser import parse_problem
from planner.pddl.writer import formula_text, problem_text
from planner.plans.execute import Execution, execute, pending_ends, state_problem
from planner.plans.plan import Plan, PlanStep
from planner.plans.validate import ValidationResult
from planner.tolerance import VAL_TOLERANCE

if TYPE_CHECKING:
    from planner.api.anytime import PlanImprovement
    from planner.ga import GAConfig

#: seconds between a busy agent's running step's end and its next step
HOLD_EPSILON = 0.01


@dataclass(frozen=True)
class ReplanOutcome(CheckedPlan):
    """A re-plan's answer.

    ``state`` is the state at T as a loaded problem (``state_text`` is its
    file); ``plan`` the new plan from that state when it is valid there
    (``validation``), else None.  ``unchanged``: the old plan's remaining
    steps were still valid, returned without a search.  ``first_plan_seconds``
    counts from the call's start (state, grounding and search included).
    ``notes``: what the numbers alone would hide (T after the plan's end).
    ``rest_reason``: why the old plan's remaining steps did not hold from
    the state (their first failure), empty when they did.
    """

    execution: Execution
    state: Loaded
    state_text: str
    scheduled: Plan
    validation: ValidationResult
    unchanged: bool
    seconds: float
    first_plan_seconds: float | None
    search: SolveOutcome | None = None
    notes: tuple[str, ...] = ()
    rest_reason: str = ""


def state_at(loaded: Loaded, plan: Plan, at: float, *, event: Event | None = None,
             abort_running: bool = False, file: str = "<state>",
             tolerance: float = VAL_TOLERANCE, reuse: bool = True,
             later: tuple[tuple[int, float], ...] = ()) -> tuple[Execution, Loaded, str]:
    """The execution of ``plan`` until ``at``, the state there (with the
    event) as a loaded problem, and that problem's PDDL text.

    ``reuse``: the old task with the state's initial facts, values and goal
    (:func:`planner.grounding.restate.restate`: same actions, no grounding)
    when the event allows it, else the old task extended by the event's new
    objects (:func:`planner.grounding.extend.extend`) when that is sound,
    else the state problem grounded; in all
    cases the problem is the one the text is written from (the writer reads
    back exactly, tests/test_replan.py checks it).  ``reuse=False``: the
    text parsed back (under the name ``file``) and grounded, as
    ``planner solve DOMAIN STATE`` would (a cold solve's start).
    ``later``: running steps (index into ``plan.steps``, the time after
    ``at`` when each now ends) whose end facts come then, as timed literals
    (:func:`planner.plans.execute.pending_ends`)."""
    ex = execute(loaded.task, plan, at, abort_running=abort_running, tolerance=tolerance)
    state, pending = ex.state, ()
    if later and not abort_running:
        state, pending = pending_ends(loaded.task, plan, at, dict(later), ex.state,
                                      tolerance=tolerance)
        if event is not None:
            # what the event says of a fact is final: a lost vehicle's
            # motion-free does not come back at its running move's end
            said = {formula_text(a) for a in event.true + event.false}
            pending = tuple(t for t in pending if formula_text(t.atom) not in said)
    problem = state_problem(loaded.problem, loaded.task, state, at=at, pending=pending)
    if event is not None and not event.empty:
        problem = apply_event(loaded.domain, problem, event)
    running = "aborted (start effects kept)" if abort_running else "finished (effects counted)"
    header = (f"The state of problem {loaded.problem.name} at time {at:g} of "
              f"{plan.source or 'a plan'}:\n{len(ex.finished)} step(s) done, "
              f"{len(ex.running)} running {running}, {len(ex.remaining)} remaining."
              + ("\nWith the changes of an event." if event is not None and not event.empty
                 else "")
              + "\nA new plan's times count from this state (time 0 = the re-planning time).")
    text = problem_text(problem, header=header)
    if reuse and (loaded.task.preferences is not None or loaded.task.constraints):
        # PDDL 3: the state's problem grounded, so that its counters start
        # at 0 and its constraints read the shifted times (the old task's
        # are the original problem's); these tasks ground in well under a
        # second
        return ex, _state_notes(load_models(loaded.domain, problem)), text
    if reuse:
        task = restate(loaded.task, loaded.domain, loaded.problem, problem)
        if task is None:
            # new objects: the old task extended by their bindings (the same
            # task as grounding the state); else the state grounded
            grown = bounded_like(extend(loaded.task, loaded.domain, loaded.problem, problem),
                                 loaded.task)
            return ex, _state_notes(load_models(loaded.domain, problem, task=grown)), text
        # the grounder's warnings (dead schemas, unreachable goals) are the
        # old task's; restate checked that the goal is reachable
        d = loaded.domain
        return ex, Loaded(d, problem, task, d.warnings + problem.warnings), text
    reread = parse_problem(text, file, domain=loaded.domain)
    fresh = load_models(loaded.domain, reread)
    if loaded.task.bounds is not None:   # the state file cannot write them either
        fresh = dataclasses.replace(fresh, task=bounded_like(fresh.task, loaded.task))
    return ex, _state_notes(fresh), text


def _state_notes(state: Loaded) -> Loaded:
    """``state`` with what its grounding found (actions a held fact blocks,
    goal atoms out of reach) as notes: the state file is the re-plan's own,
    and the answer says why no plan exists (:func:`_unsolvable_message`);
    the checks' warnings on the files stay warnings."""
    files = set(state.domain.warnings + state.problem.warnings)
    return dataclasses.replace(state, warnings=tuple(
        w if w in files else dataclasses.replace(w, note=True) for w in state.warnings))


@dataclass(frozen=True)
class ReplanOptions:
    """How :func:`replan` re-plans.

    ``event``: what changed at T; ``abort_running``: drop the steps running
    at T (their start effects stay) rather than let them finish;
    ``config``, ``seed``, ``callback``, ``on_plan`` and ``deadline`` are
    :func:`planner.api.solve`'s; ``state_file``: the state problem's name in
    messages; ``tolerance``: the validator's.  ``warm=False`` searches
    without the old plan as seed (a cold solve of the state, for measuring
    the warm start).  ``reuse`` (default: ``warm``): the old task restated
    when the event allows it (:func:`state_at`).  ``started``
    (``time.monotonic()``, default: the call) is what the outcome's and the
    improvements' seconds count from.  ``before_search(execution, state,
    state_text)`` is called when a search is needed, before it starts (the
    command line writes the state file then, so that a run the wall ends
    leaves it beside its plan).  ``later``: running steps that end later than
    planned (index into the plan's steps, the time after T when each now
    ends: a step the world makes last longer, :mod:`planner.api.monitor`):
    what their ends give comes then (:func:`state_at`), their agents are
    busy until then, and the remaining steps hold only with those agents'
    steps moved after them.
    """

    event: Event | None = None
    abort_running: bool = False
    config: "GAConfig | None" = None
    seed: int = 0
    callback: "Callable | None" = None
    on_plan: "Callable[[PlanImprovement], None] | None" = None
    deadline: float | None = None
    state_file: str = "<state>"
    tolerance: float = VAL_TOLERANCE
    warm: bool = True
    reuse: bool | None = None
    started: float | None = None
    before_search: "Callable[[Execution, Loaded, str], None] | None" = None
    later: tuple[tuple[int, float], ...] = ()


def replan(loaded: Loaded, plan: Plan, at: float, options: ReplanOptions | None = None,
           **fields: object) -> ReplanOutcome:
    """Re-plan ``plan`` at time ``at`` (see the module docstring), as
    ``options`` says; ``fields``: any of :class:`ReplanOptions`' fields by
    keyword, over ``options`` (``replan(loaded, plan, at, event=ev,
    seed=1)``).  ``on_plan`` receives each better valid plan as the search
    finds it (anytime, as :func:`planner.api.solve`), with the busy agents'
    steps held as in the answer: with a warm start the first one comes from
    the old plan's rest, before the population is built.  ``deadline`` (a
    ``time.monotonic()`` instant) bounds the search as in
    :func:`~planner.api.solve`.
    """
    o = dataclasses.replace(options or ReplanOptions(), **fields)
    event, tolerance, warm = o.event, o.tolerance, o.warm
    started = time.monotonic() if o.started is None else o.started
    ex, state, text = state_at(loaded, plan, at, event=event, abort_running=o.abort_running,
                               file=o.state_file, tolerance=tolerance,
                               reuse=warm if o.reuse is None else o.reuse, later=o.later)
    rest = ex.remaining
    holds = tuple((_agent(plan.steps[k]), end) for k, end in o.later)
    busy = ex.busy + holds
    verdict = state.validate(rest, tolerance=tolerance)
    if not verdict.valid and holds:
        # the rest may hold once the agents of the longer steps wait for them
        moved, check = _held(state, rest, verdict, busy, tolerance, force=True)
        if check.valid:
            rest, verdict = moved, check
    notes = after_end(plan, ex, verdict.valid and (event is None or event.empty), tolerance)
    if verdict.valid:
        seconds = time.monotonic() - started
        return ReplanOutcome(ex, state, text, rest, verdict, True, seconds, seconds, notes=notes)
    refusal = search_support(state)
    if refusal is not None:
        raise refusal
    if state.unsolvable:
        seconds = time.monotonic() - started
        rest_reason = verdict.message
        verdict = dataclasses.replace(verdict, message=_unsolvable_message(loaded, ex, state))
        return ReplanOutcome(ex, state, text, rest, verdict, False, seconds, None, notes=notes,
                             rest_reason=rest_reason)
    rest_reason = verdict.message
    seeds = None
    if warm and rest.steps:
        order = sorted(rest.steps, key=lambda s: (s.start or 0.0))
        seeds = [[(s.name, s.args) for s in order]]
    if o.before_search is not None:
        o.before_search(ex, state, text)
    held = None
    if o.on_plan is not None:
        def held(improvement: "PlanImprovement") -> None:
            new, verdict = _held(state, improvement.plan, improvement.validation, busy,
                                 tolerance)
            if verdict.valid:
                o.on_plan(dataclasses.replace(improvement, plan=new, validation=verdict))
    outcome = solve(state, o.config, seed=o.seed, callback=o.callback, on_plan=held,
                    anytime=True, deadline=o.deadline, started=started, seeds=seeds)
    new, verdict = _held(state, outcome.scheduled, outcome.validation, busy, tolerance)
    return ReplanOutcome(ex, state, text, new, verdict, False, time.monotonic() - started,
                         outcome.first_plan_seconds, outcome, notes, rest_reason)


def _time(x: float) -> str:
    """A plan time as plan files write it (3 decimals), without trailing zeros."""
    return f"{x:.3f}".rstrip("0").rstrip(".")


def after_end(plan: Plan, ex: Execution, over: bool, tolerance: float = VAL_TOLERANCE
              ) -> tuple[str, ...]:
    """A note when ``ex.at`` is at or after the end of ``plan`` (or after its
    last start): every step is done, so "unchanged, 0 actions" would read as
    a re-plan that found nothing to do; it says when the plan ended.
    ``over``: the goal holds and no event changed the state, so nothing is
    left to re-plan; ``tolerance``: VAL's, within a tenth of which T is the
    end itself."""
    if not plan.steps or ex.remaining.steps:
        return ()
    n = len(plan.steps)
    end = max((s.start or 0.0) + (s.duration or 0.0) for s in plan.steps) if plan.temporal else 0
    if ex.running:
        k = len(ex.running)
        return (f"no step of the plan starts after {_time(ex.at)}: {k} running "
                f"{'were aborted' if ex.aborted else 'finish by ' + _time(end)}, "
                f"the other {n - k} are done.",)
    if plan.temporal:
        at_end = ex.at <= end + tolerance / 10
        when = (f"{_time(ex.at)} is {'at' if at_end else 'after'} the end of the plan "
                f"(its last step ends at {_time(end)})")
    else:
        when = (f"{_time(ex.at)} is {'at' if ex.at < n + 1 else 'past'} the end of the plan "
                f"(it has {n} steps; a sequential plan's T counts the steps done)")
    done = f"all {n} steps are done" if n > 1 else "its step is done"
    return (f"{when}: {done}" + (", and the goal holds: nothing is left to re-plan" if over
                                 else "") + ".",)


def held(loaded: Loaded, ex: Execution
         ) -> list[tuple[PlanStep, tuple[str, ...], tuple[str, ...]]]:
    """What each aborted step holds at ``ex.at``: per step, the facts its
    start deleted and its end would have added back (still false: a
    vehicle's ``(motion-free auv1)``), and those its start added and its end
    would have deleted (still true); steps that hold nothing are left out."""
    if not ex.aborted:
        return []
    task = loaded.task
    index = task.action_index()
    out = []
    for s in ex.running:
        variants = index.get((s.name, s.args), ())
        if not variants:
            continue
        a = task.actions[variants[0]]
        taken = [int(i) for i in np.intersect1d(a.start_effect.delete, a.end_effect.add)
                 if not ex.state.facts[int(i)]]
        kept = [int(i) for i in np.intersect1d(a.start_effect.add, a.end_effect.delete)
                if ex.state.facts[int(i)]]
        if taken or kept:
            out.append((s, tuple(task.fact_name(i) for i in taken),
                        tuple(task.fact_name(i) for i in kept)))
    return out


def _unsolvable_message(loaded: Loaded, ex: Execution, state: Loaded) -> str:
    """Why the state at T has no plan; after aborted steps, what they hold
    first (the grounder's reason alone, a goal atom out of reach, does not
    say that the abort took a vehicle's freedom to move)."""
    assert state.unsolvable is not None
    holding = held(loaded, ex)
    if not holding:
        return state.unsolvable
    parts = []
    for s, taken, kept in holding:
        agent = _agent(s)
        whose = f"{agent}'s " if agent else ""
        facts = ", ".join(taken + tuple(f"{f} (true)" for f in kept))
        parts.append(f"{s.label} holds {whose}{facts}")
    give_back = " ".join(dict.fromkeys(f for _, taken, _ in holding for f in taken))
    n = len(ex.running)
    return (f"unsolvable after aborting {n} running step{'s' if n != 1 else ''} at {ex.at:g}: "
            "an aborted step keeps what its start took and only its end gives back: "
            + ", ".join(parts) + f"; so {state.unsolvable.removeprefix('unsolvable: ')}. "
            "Let the running steps finish (no abort)"
            + (f", or give the facts back with an event: (:event {give_back})" if give_back
               else "") + ".")


def _agent(s: PlanStep) -> str | None:
    return s.agent or (s.args[0] if s.args else None)


def _held(state: Loaded, plan: Plan, verdict: ValidationResult,
          busy: tuple[tuple[str | None, float], ...], tolerance: float, *,
          force: bool = False) -> tuple[Plan, ValidationResult]:
    """``plan`` with every step of an agent still busy (a running step that
    finishes) moved so that the agent's first step starts after the busy
    step's end; if that breaks the plan (agents that depend on each other),
    the whole plan moved by the longest hold, which keeps it valid.
    ``force``: try so even when ``plan`` is not valid as it is (a longer
    step's agent starting before its end)."""
    if (not verdict.valid and not force) or not plan.temporal or not busy:
        return plan, verdict
    until: dict[str | None, float] = {}
    for agent, end in busy:
        until[agent] = max(until.get(agent, 0.0), end + HOLD_EPSILON)
    first: dict[str | None, float] = {}
    for s in plan.steps:
        a = _agent(s)
        first[a] = min(first.get(a, float("inf")), s.start or 0.0)
    delay = {a: max(0.0, until[a] - first[a]) for a in until if a in first}
    if not any(delay.values()):
        return plan, verdict
    moved = Plan(tuple(sorted((dataclasses.replace(s, start=(s.start or 0.0)
                                                   + delay.get(_agent(s), 0.0))
                               for s in plan.steps), key=lambda s: s.start)),
                 temporal=True, source=plan.source)
    check = state.validate(moved, tolerance=tolerance)
    if check.valid:
        return moved, check
    shift = max(delay.values())
    moved = Plan(tuple(dataclasses.replace(s, start=(s.start or 0.0) + shift)
                       for s in plan.steps), temporal=True, source=plan.source)
    return moved, state.validate(moved, tolerance=tolerance)
