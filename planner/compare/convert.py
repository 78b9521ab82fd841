"""Plans across the border: unified-planning plans <-> the project's plans.

A UP ``SequentialPlan`` is a list of action instances; a
``TimeTriggeredPlan`` a list of ``(start, action instance, duration)`` with
``Fraction`` times.  The project's :class:`~planner.plans.plan.Plan` holds
lower-case names and float times (as a plan file does), which is what both
validators read.  Going back (our plan -> UP plan) needs the UP problem's
action and object *objects*, found by name through a lookup function, since
:class:`~unified_planning.io.PDDLWriter` may have renamed them.
"""

from __future__ import annotations

from fractions import Fraction
from typing import Any, Callable

from planner.plans.plan import Plan, PlanStep


def _param_name(p: Any) -> str:
    if p.is_object_exp():
        return p.object().name.lower()
    return str(p).lower()  # a constant parameter (int, real, bool)


def _step(ai: Any, start: Fraction | None = None, duration: Fraction | None = None) -> PlanStep:
    return PlanStep(ai.action.name.lower(), tuple(_param_name(p) for p in ai.actual_parameters),
                    start=None if start is None else float(start),
                    duration=None if duration is None else float(duration))


def plan_from_up(up_plan: Any) -> Plan:
    """The project's plan of a UP ``SequentialPlan`` or ``TimeTriggeredPlan``.

    Raises
    ------
    TypeError
        For another kind of UP plan (partial-order, hierarchical...), which
        no validator of the project reads.
    """
    from unified_planning.plans import SequentialPlan, TimeTriggeredPlan

    if isinstance(up_plan, SequentialPlan):
        return Plan(tuple(_step(ai) for ai in up_plan.actions), temporal=False)
    if isinstance(up_plan, TimeTriggeredPlan):
        steps = tuple(_step(ai, start, dur) for start, ai, dur in up_plan.timed_actions)
        return Plan(steps, temporal=True)
    raise TypeError(f"cannot convert a {type(up_plan).__name__} to a plan file")


def _fraction(x: float, decimals: int = 6) -> Fraction:
    """A float time as the short fraction it was written as (0.1 -> 1/10)."""
    return Fraction(round(x * 10 ** decimals), 10 ** decimals)


def plan_to_up(plan: Plan, lookup: Callable[[str], Any], problem: Any) -> Any:
    """The UP plan of one of our plans, for the UP ``problem`` it solves.

    ``lookup(name)`` returns the UP action or object written under ``name``
    (lower-case, as our plans hold names).  A sequential plan becomes a
    ``SequentialPlan``; a temporal one a ``TimeTriggeredPlan`` with
    ``Fraction`` times (rounded to microseconds) and ``None`` durations for
    instantaneous steps.
    """
    from unified_planning.plans import ActionInstance, SequentialPlan, TimeTriggeredPlan

    env = problem.environment
    instances = []
    for s in plan.steps:
        action = lookup(s.name)
        params = tuple(env.expression_manager.ObjectExp(lookup(a)) for a in s.args)
        instances.append(ActionInstance(action, params))
    if not plan.temporal:
        return SequentialPlan(instances, environment=env)
    timed = [(_fraction(s.start or 0.0), ai, None if s.duration is None else _fraction(s.duration))
             for s, ai in zip(plan.steps, instances)]
    return TimeTriggeredPlan(timed, environment=env)
