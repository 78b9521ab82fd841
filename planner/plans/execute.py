"""A plan executed up to a time: the state a mission is in when it is re-planned.

At the re-planning time ``T`` a temporal plan's steps fall in three groups:

- *finished*: ended at or before ``T`` (within VAL's window, tolerance / 10);
- *running*: started before ``T``, ending after it.  By default they finish:
  their end effects are part of the state at ``T`` (the mission is committed
  to them), and :attr:`Execution.busy` says until when (relative to ``T``)
  their agent is held.  With ``abort_running`` they are dropped and only
  their start effects stay (a vehicle that stops a move half-way holds what
  the move's start took);
- *remaining*: start at or after ``T``; returned with their times shifted
  by ``-T``, as a plan from the state at ``T``.

The state comes from the validator's own phases (:mod:`planner.plans.validate`)
on the finished and running steps, so it is the state VAL would compute.
:func:`state_problem` turns it into a problem (the original's objects,
statics and metric; the state's facts and fluent values; the timed literals
still to come, shifted) that any planner or VAL can read.
"""

from __future__ import annotations

import dataclasses
from dataclasses import dataclass

import numpy as np

from planner.errors import PlannerError
from planner.grounding.semantics import State
from planner.grounding.task import VIOLATED, GroundTask
from planner.pddl import model as m
from planner.plans.events import init_state
from planner.plans.plan import Plan, PlanStep
from planner.plans.temporal import Run, happenings, run_happenings
from planner.plans.validate import FailureReason, ValidationResult, validate
from planner.tolerance import VAL_TOLERANCE


@dataclass(frozen=True)
class Execution:
    """A plan split at ``at``, with the state reached there.

    ``busy``: per running step kept (not aborted), the agent (or the step's
    first argument) and the time after ``at`` when it ends.
    """

    at: float
    state: State
    finished: tuple[PlanStep, ...]
    running: tuple[PlanStep, ...]
    remaining: Plan
    aborted: bool = False
    busy: tuple[tuple[str | None, float], ...] = ()


def _end(s: PlanStep) -> float:
    return (s.start or 0.0) + (s.duration or 0.0)


def split(plan: Plan, at: float, *, tolerance: float = VAL_TOLERANCE
          ) -> tuple[list[PlanStep], list[PlanStep], list[PlanStep]]:
    """Finished, running and remaining steps of a temporal plan at ``at``.

    A sequential plan's step ``k`` is taken to happen at time ``k`` (VAL's
    numbering without timed literals), so ``at`` counts the steps done.
    """
    w = tolerance / 10
    done: list[PlanStep] = []
    running: list[PlanStep] = []
    rest: list[PlanStep] = []
    for k, s in enumerate(plan.steps):
        if not plan.temporal:
            (done if k < at else rest).append(s)
        elif s.start >= at - w:
            rest.append(s)
        elif _end(s) <= at + w:
            done.append(s)
        else:
            running.append(s)
    return done, running, rest


def execute(task: GroundTask, plan: Plan, at: float, *, abort_running: bool = False,
            tolerance: float = VAL_TOLERANCE, deferred: frozenset[int] = frozenset()
            ) -> Execution:
    """The state of ``task`` at ``at`` when ``plan`` ran until then.

    ``deferred``: indices (into ``plan.steps``) of running steps whose end
    has not happened (:func:`pending_ends`).  Raises :class:`PlannerError`
    when the plan fails before ``at`` (it cannot have been executed; its own
    validation says why).
    """
    if at < 0 or at != at:
        raise PlannerError(f"the re-planning time must be a number >= 0, not {at:g}")
    done, running, rest = split(plan, at, tolerance=tolerance)
    if plan.temporal:
        late = {id(plan.steps[k]) for k in deferred}
        state = _temporal_state(task, done, running, at, abort_running, tolerance,
                                [i for i, s in enumerate(running) if id(s) in late])
    else:
        result = validate(task, Plan(tuple(done), temporal=False), tolerance=tolerance)
        state = _checked(result, at)
    shift = at if plan.temporal else float(len(done))
    remaining = Plan(tuple(dataclasses.replace(s, start=max(0.0, s.start - shift))
                           if plan.temporal else s for s in rest), temporal=plan.temporal)
    busy = () if abort_running else tuple((s.agent or (s.args[0] if s.args else None),
                                           _end(s) - at) for s in running)
    return Execution(at, state, tuple(done), tuple(running), remaining, abort_running, busy)


def _checked(result: ValidationResult, at: float) -> State:
    if result.valid or result.reason is FailureReason.GOAL:
        assert result.final_state is not None
        return result.final_state
    raise PlannerError(f"the plan fails before the re-planning time {at:g}, so it cannot "
                       f"have run until then: {result.message}")


def _temporal_state(task: GroundTask, done: list[PlanStep], running: list[PlanStep],
                    at: float, abort: bool, tolerance: float,
                    deferred: list[int] | None = None) -> State:
    """Run the validator's phases on the happenings up to ``at`` (and the
    running steps' ends, unless aborted; never those of ``deferred``, indices
    into ``running``)."""
    steps = done + running
    late_ids = {id(running[i]) for i in deferred or ()}
    index = task.action_index()
    for k, s in enumerate(steps):
        if (s.name, s.args) not in index:
            raise PlannerError(f"step {k + 1} {s.label} of the plan is not an action of the task")
    plan = Plan(tuple(sorted(steps, key=lambda s: s.start)), temporal=True)
    timed = happenings(task, plan, index, tolerance)
    if isinstance(timed, ValidationResult):
        _checked(timed, at)
        raise AssertionError("unreachable")
    groups, makespan = timed
    n = len(plan.steps)
    w = tolerance / 10
    run_ends = {k for k, s in enumerate(plan.steps) if _end(s) > at + w}
    late = {k for k, s in enumerate(plan.steps) if id(s) in late_ids}

    def keep(ev) -> bool:
        if ev.step >= n:                      # a timed literal: only those before ``at``
            return ev.time <= at + w
        if ev.part == "end" and ev.step in run_ends:
            return not abort and ev.step not in late
        return True

    groups = [g2 for g2 in ([e for e in g if keep(e)] for g in groups) if g2]
    run = Run(task, plan, tolerance, groups, makespan, init_state(task), tracing=False)
    run.index_happenings()
    fault = run_happenings(run, 0)
    if fault is not None:
        _checked(fault, at)
    return run.state


def pending_ends(task: GroundTask, plan: Plan, at: float, later: dict[int, float],
                 full: State, *, tolerance: float = VAL_TOLERANCE
                 ) -> tuple[State, tuple[m.TimedLiteral, ...]]:
    """The state at ``at`` when the running steps ``later`` (index into
    ``plan.steps`` -> the time, after ``at``, when it now ends) have not
    ended yet, and the timed literals that make their ends' facts happen
    then; ``full``: the state at ``at`` with every running step ended
    (:func:`execute`'s, which the caller has).  Their numeric end effects are counted at ``at`` (a commitment, as
    a finished running step's are: the energy is spent).

    Why: a step the world makes last longer (a monitored mission) keeps
    what its end gives back (its vehicle's ``motion-free``) until its new
    end, so that no plan from the state uses it earlier."""
    facts = full.facts.copy()
    timed: list[m.TimedLiteral] = []
    derived = task.derived.derived if task.derived is not None else None
    for k, end in sorted(later.items(), key=lambda kv: kv[1]):
        without = execute(task, plan, at, tolerance=tolerance, deferred=frozenset({k})).state
        for i in np.flatnonzero(without.facts != full.facts):
            if derived is not None and derived[i]:
                continue
            p, args = task.facts[int(i)]
            timed.append(m.TimedLiteral(end, m.Atom(p, tuple(m.Constant(x) for x in args)),
                                        bool(full.facts[i])))
            facts[i] = without.facts[i]
    return State(facts, full.values.copy()), tuple(timed)


def state_problem(problem: m.Problem, task: GroundTask, state: State, *, at: float,
                  name: str | None = None,
                  pending: tuple[m.TimedLiteral, ...] = ()) -> m.Problem:
    """``problem`` with its initial state replaced by ``state`` (the facts
    and fluents the task grounds; the statics and what the grounder left
    out as it was), its timed literals after ``at`` shifted by ``-at``, and
    the timed literals ``pending`` (times after ``at`` already: :func:`pending_ends`)."""
    facts = {(p, args) for p, args in task.facts}
    derived = task.derived.derived if task.derived is not None else None
    init = [a for a in problem.init if (a.predicate, tuple(t.name for t in a.args)) not in facts]
    for i in np.flatnonzero(state.facts):
        if derived is not None and derived[i]:
            continue
        p, args = task.facts[int(i)]
        init.append(m.Atom(p, tuple(m.Constant(x) for x in args)))
    fluents = {(f, args) for f, args in task.fluents}
    numeric = [n for n in problem.numeric_init
               if (n.fluent.function, tuple(t.name for t in n.fluent.args)) not in fluents]
    for i, (f, args) in enumerate(task.fluents):
        if f == VIOLATED:
            # a PDDL 3 counter is no function of the domain: the state's
            # problem counts the violations from T on (those before are spent)
            continue
        value = float(state.values[i])
        if value == value:
            numeric.append(m.NumericInit(m.FluentRef(f, tuple(m.Constant(x) for x in args)),
                                         value))
    timed = tuple(dataclasses.replace(t, time=t.time - at) for t in problem.timed_init
                  if t.time > at) + pending
    return dataclasses.replace(problem, name=name or problem.name, init=tuple(init),
                               numeric_init=tuple(numeric), timed_init=timed, warnings=(),
                               constraints=shift_constraints(problem.constraints, at))


def shift_constraints(constraints: tuple[m.ConstraintGD, ...], at: float
                      ) -> tuple[m.ConstraintGD, ...]:
    """PDDL 3 state-trajectory constraints of a problem for the state at
    ``at``, whose clock starts at 0 there: the times of ``within``,
    ``hold-after`` and ``hold-during`` moved by ``-at`` (a window already
    open starts at 0: ``hold-during`` asks its formula of the state at
    ``at``); a ``within`` whose deadline, or a ``hold-during`` whose window,
    has passed is left out, as the executed part decided it.  Every other
    operator reads the new trajectory alone (docs/design.md: re-planning a
    PDDL 3 problem); ``always-within``'s time is a delay, not a clock time."""
    out: list[m.ConstraintGD] = []
    for c in constraints:
        d = _shifted(c, at)
        if d is not None:
            out.append(d)
    return tuple(out)


def _shifted(c: m.ConstraintGD, at: float) -> m.ConstraintGD | None:
    if isinstance(c, m.ConstraintForall):
        body = _shifted(c.body, at)
        return None if body is None else dataclasses.replace(c, body=body)
    if isinstance(c, m.ConstraintPreference):
        parts = tuple(p for p in (_shifted(x, at) for x in c.parts) if p is not None)
        if parts:
            return dataclasses.replace(c, parts=parts)
        # every part decided by the history: the name stays (the metric
        # names it) with nothing to violate, (always (or f (not f))) of a
        # left-out part's formula (VAL's metric is wrong with an empty (and))
        f = _formula_of(c.parts[0])
        return dataclasses.replace(c, parts=(m.Trajectory("always", (m.Or((f, m.Not(f))),)),))
    assert isinstance(c, m.Trajectory)
    if not at or c.op not in ("within", "hold-after", "hold-during"):
        return c
    times = tuple(t - at for t in c.times)
    if c.op == "within" and times[0] < 0:
        return None
    if c.op == "hold-during":
        if times[1] <= 0:
            return None
        times = (max(times[0], 0.0), times[1])
    if c.op == "hold-after":
        times = (max(times[0], 0.0),)
    return dataclasses.replace(c, times=times)


def _formula_of(c: m.ConstraintGD) -> m.Formula:
    """A formula of constraint ``c`` (under its ``forall``, a ``forall``
    formula over the same variables)."""
    if isinstance(c, m.ConstraintForall):
        return m.Forall(c.variables, _formula_of(c.body))
    if isinstance(c, m.ConstraintPreference):
        return _formula_of(c.parts[0])
    return c.formulas[0]
