"""PDDL 3 preferences, grounded (see :class:`~planner.grounding.task.Preferences`).

Each named preference ``p`` gets a counter fluent ``(is-violated p)``,
initially 0, and the metric reads it as a fluent, so a metric over
preferences is linear like any other.  What increases the counters:

- a *precondition* preference does not restrict where its action applies;
  it is compiled, before grounding, into the effect
  ``(when (not GD) (increase (is-violated p) 1))`` of its action (inside
  the ``forall`` written around it, one count per binding), read in the
  state before the happening, as the precondition is.  VAL counts the same:
  once each time a step is applied with the preference false.  A durative
  action's ``at start`` preference counts at its start, an ``at end`` one
  at its end;
- a durative action's ``over all`` preference is not an effect: it is
  grounded per ground action (:func:`ground_during_preferences`) and
  counted on the plan's trajectory (:func:`during_violations`), as VAL
  counts it: one violation per happening from the step's start to the
  last one before its end whose state breaks it (VAL checks the over-all
  condition on each interval between the happenings inside the step's
  interval; a step with no other happening inside counts at most 1);
- a *goal* preference is one ground instance per binding of the ``forall``
  around it, checked on the final state (:func:`final_violations`); the
  validator and the search add those counts to the counters before the
  metric is evaluated.

Reference: A. Gerevini, D. Long, *Plan constraints and preferences in
PDDL3*, Technical report R.T. 2005-08-47, University of Brescia (2005).
"""

from __future__ import annotations

import itertools
import re
from dataclasses import replace

import numpy as np

from planner.errors import GroundingError
from planner.grounding import task as T
from planner.grounding.context import Context, GroundingLimits
from planner.grounding.instantiate import instantiate
from planner.grounding.normalize import DNFTooLarge, dnf, nnf
from planner.grounding.semantics import State, holds_any
from planner.pddl import model as M
from planner.pddl.checks import preference_names
from planner.pddl.writer import formula_text

__all__ = ["compile_preferences", "final_violations", "ground_goal_preferences",
           "ground_during_preferences", "build_preferences", "during_violations", "has_during",
           "violation_counts", "with_final_violations"]


def counter_ref(name: str) -> M.FluentRef:
    """The fluent ``(is-violated name)``."""
    return M.FluentRef(T.VIOLATED, (M.Constant(name),))


def _counting(p: M.Preference, durative: bool) -> M.Effect:
    """``(forall (vars) (when (not GD) (increase (is-violated p) 1)))``."""
    inc: M.Effect = M.NumericEffect("increase", counter_ref(p.name), M.Number(1.0), p.span)
    if durative:
        when = "start" if p.when == "start" else "end"
        eff: M.Effect = M.ConditionalEffect(
            M.And(()), (M.TimedEffect(when, inc, p.span),),
            (M.TimedFormula(when, M.Not(p.body, p.span), p.span),), p.span)
    else:
        eff = M.ConditionalEffect(M.Not(p.body, p.span), (inc,), (), p.span)
    return M.ForallEffect(p.variables, (eff,), p.span) if p.variables else eff


def compile_preferences(domain: M.Domain, problem: M.Problem) -> tuple[M.Domain, M.Problem]:
    """The domain with its precondition preferences as counting effects, the
    problem with every counter's initial value 0 and ``(is-violated p)`` in
    its metric read as the counter fluent.  Unchanged without preferences."""
    names = sorted(preference_names(domain, problem))
    if not names and not problem.preferences and not any(a.preferences for a in domain.actions):
        return domain, problem
    actions = []
    for a in domain.actions:
        # over all: counted on the trajectory (ground_during_preferences)
        named = tuple(p for p in a.preferences if p.name and p.when != "all")
        if named:
            durative = isinstance(a, M.DurativeAction)
            a = replace(a, effects=a.effects + tuple(_counting(p, durative) for p in named))
        actions.append(a)
    metric = problem.metric
    if metric is not None:
        metric = replace(metric, expr=_counters_in(metric.expr))
    inits = tuple(M.NumericInit(counter_ref(n), 0.0) for n in names)
    return (replace(domain, actions=tuple(actions)),
            replace(problem, numeric_init=problem.numeric_init + inits, metric=metric))


def _counters_in(e: M.NumExpr) -> M.NumExpr:
    if isinstance(e, M.IsViolated):
        return M.FluentRef(T.VIOLATED, (M.Constant(e.name),), e.span)
    if isinstance(e, M.BinaryOp):
        return M.BinaryOp(e.op, _counters_in(e.lhs), _counters_in(e.rhs), e.span)
    if isinstance(e, M.Negate):
        return M.Negate(_counters_in(e.arg), e.span)
    return e


def ground_goal_preferences(problem: M.Problem, ctx: Context, limits: GroundingLimits
                            ) -> list[tuple[M.Preference, tuple[str, ...], list]]:
    """Every ground instance of the goal preferences: (preference, the values
    of its forall variables, its ground GD as a DNF of conjunctions), in
    file order and, per preference, in the order of its bindings."""
    out = []
    for p in problem.preferences:
        domains = [ctx.objects.of_types(v.types) for v in p.variables]
        formula = nnf(p.body)
        for values in itertools.product(*domains):
            binding = {v.name: x for v, x in zip(p.variables, values)}
            try:
                alts = dnf(instantiate(formula, binding, ctx), limits.max_dnf_terms)
            except DNFTooLarge as exc:
                raise GroundingError(
                    f"preference '{p.name}' expands into at least {exc.size:,} disjuncts, "
                    f"more than the limit of {limits.max_dnf_terms:,}", span=p.span) from None
            out.append((p, tuple(values), alts))
    return out


def ground_during_preferences(domain: M.Domain, actions: list[T.GroundAction], ctx: Context,
                              num, limits: GroundingLimits) -> tuple[T.GroundPreference, ...]:
    """The named ``over all`` preferences of the durative schemas, one
    instance per ground action of ``actions`` and binding of the ``forall``
    around it, in action order: the GD as a DNF (empty: it never holds),
    the action's label in ``action``."""
    lifted = {i: [p for p in s.preferences if p.when == "all" and p.name]
              for i, s in enumerate(domain.actions)}
    if not any(lifted.values()):
        return ()
    out, seen = [], set()
    for a in actions:
        prefs = lifted.get(a.schema)
        if not prefs or a.label in seen:      # variants of one action share its label
            continue
        seen.add(a.label)
        params = {v.name: x for v, x in zip(domain.actions[a.schema].parameters, a.args)}
        for p in prefs:
            domains = [ctx.objects.of_types(v.types) for v in p.variables]
            formula = nnf(p.body)
            for values in itertools.product(*domains):
                binding = dict(params, **{v.name: x for v, x in zip(p.variables, values)})
                try:
                    alts = dnf(instantiate(formula, binding, ctx), limits.max_dnf_terms)
                except DNFTooLarge as exc:
                    raise GroundingError(
                        f"preference '{p.name}' of action '{a.name}' expands into at least "
                        f"{exc.size:,} disjuncts, more than the limit of "
                        f"{limits.max_dnf_terms:,}", span=p.span) from None
                kept = tuple(num.condition(c, fold_neg=True) for c in alts
                             if all(k in num.reached for k in c.pos))
                out.append(T.GroundPreference(
                    p.name, "precondition", kept, num.fluent_id[(T.VIOLATED, (p.name,))],
                    tuple(values), _text(p, values), when="all", action=a.label))
    return tuple(out)


def build_preferences(domain: M.Domain, problem: M.Problem, ground_goals: list, num
                      ) -> T.Preferences | None:
    """The task's :class:`~planner.grounding.task.Preferences` (None without any)."""
    names = tuple(sorted(preference_names(domain, problem)))
    if not names and not ground_goals:
        return None
    counter = np.array([num.fluent_id[(T.VIOLATED, (n,))] for n in names], dtype=np.int32)
    goal = []
    for p, values, alts in ground_goals:
        # a conjunction needing a fact that can never hold is left out
        kept = tuple(num.condition(a, fold_neg=True) for a in alts
                     if all(k in num.reached for k in a.pos))
        goal.append(T.GroundPreference(
            p.name or "", "goal", kept,
            num.fluent_id[(T.VIOLATED, (p.name,))] if p.name else -1, values,
            _text(p, values)))
    return T.Preferences(names, T.readonly(counter), goal=tuple(goal))


def _text(p: M.Preference, values: tuple[str, ...]) -> str:
    """The ground source form of a goal preference instance, for messages."""
    text = formula_text(p.body)
    for v, x in zip(p.variables, values):
        text = _replace_var(text, v.name, x)
    return text


def _replace_var(text: str, var: str, value: str) -> str:
    return re.sub(re.escape(var) + r"(?![\w\-])", value, text)


# ------------------------------------------------------------- evaluation
def final_violations(task: T.GroundTask, facts: np.ndarray, values: np.ndarray
                     ) -> list[T.GroundPreference]:
    """The goal preference instances the final state ``facts``, ``values`` violates."""
    prefs = task.preferences
    if prefs is None:
        return []
    state = State(np.asarray(facts, dtype=bool), np.asarray(values, dtype=np.float64))
    return [g for g in prefs.goal if not holds_any(g.condition, state)]


def with_final_violations(task: T.GroundTask, facts: np.ndarray, values: np.ndarray
                          ) -> np.ndarray:
    """``values`` (a copy) with each violated goal preference instance
    counted into its counter: the values the metric is evaluated on."""
    out = np.array(values, dtype=np.float64, copy=True)
    for g in final_violations(task, facts, values):
        if g.counter >= 0:
            out[g.counter] += 1.0
    return out


def has_during(task: T.GroundTask) -> bool:
    """Whether ``task`` has ``over all`` preferences to count on a trajectory."""
    return task.preferences is not None and bool(task.preferences.during)


def during_violations(task: T.GroundTask, states, steps, window: float
                      ) -> list[tuple[int, T.GroundPreference, int]]:
    """The ``over all`` preference instances the plan violates: (the step's
    index in ``steps``, the instance, how many times).  ``states`` is its
    trajectory (``(time, state)``, as :mod:`planner.grounding.trajectory`
    makes it: a state before an end happening comes before the one after
    it, at the same time), ``steps`` its ``(label, start, end)``; events
    ``window`` apart are one happening.
    A step counts each happening from its start to the last one before its
    end whose state after it breaks the preference (VAL's count)."""
    if not has_during(task):
        return []
    by_action: dict[str, list[T.GroundPreference]] = {}
    for g in task.preferences.during:
        by_action.setdefault(g.action, []).append(g)
    times = [t for t, _ in states]
    # the state after each happening: the last one at its time
    after = [i for i in range(len(times)) if i + 1 == len(times) or times[i + 1] != times[i]]
    out = []
    for k, (label, start, end) in enumerate(steps):
        found = by_action.get(label)
        if not found:
            continue
        inside = [states[i][1] for i in after if start - window <= times[i] < end - window]
        for g in found:
            n = sum(not holds_any(g.condition, s) for s in inside)
            if n:
                out.append((k, g, n))
    return out


def violation_counts(task: T.GroundTask, values: np.ndarray) -> dict[str, int]:
    """name -> violations, read from the counters of ``values`` (after
    :func:`with_final_violations`)."""
    prefs = task.preferences
    if prefs is None:
        return {}
    return {n: int(round(float(values[i]))) for n, i in zip(prefs.names, prefs.counter.tolist())}
