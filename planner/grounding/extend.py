"""Incremental grounding: a grounded task extended by the objects an event adds.

A re-plan's state problem (:mod:`planner.api.replanning`) after an event that adds
an object (a new target) has every object of the old problem and a few more.
Grounding it from scratch costs about half of such a re-plan (see
docs/tuning.md#grounding-measurements), and nearly every binding is one the
old task already grounded.  :func:`extend` grounds only the bindings with at
least one new object and takes the rest from the old task, so that the result is
the task :func:`~planner.grounding.grounder.ground` builds for the new
problem: the same facts, fluents and actions, numbered and ordered the same
(tests/grounding/test_extend.py compares every field).

Why the old part can be reused: a binding over old objects grounds to the
same candidates when the static facts and values over old objects are the
same and no quantifier ranges over a new object; and the grounder keeps the
candidates that fire in the relaxed fixpoint.  So the new task's facts are
the least fixpoint, ignoring deletes, of the old actions (their relaxed
preconditions and adds, :func:`planner.grounding.restate.relaxed_reachable`)
together with the new bindings (grounded as the grounder does, by
:func:`~planner.grounding.fixpoint.relaxed_fixpoint` over rules restricted
to bindings with a new object), from the new initial state.  If every fact
over old objects that this reaches was reached by the old grounding too,
an old binding fires now only if it fired then: the old actions that fire
are the new task's old-object actions, renumbered, with the negative
conditions and deletes on facts no longer reached folded away, as the
grounder folds them.

:func:`extend` answers None (ground the problem instead) when this is not
sound or not known to be:

- no object is added, or an old object is gone or has other types;
- timed initial literals or derived predicates (their grounding depends on
  the problem as a whole), or PDDL 3 ``over all`` preferences (the
  grounder grounds them per action after the actions);
- a conditional effect in the domain (the grounder reaches a conditional
  effect's adds even when it drops the effect, which the old task's
  actions no longer show);
- a quantifier (``forall``/``exists``, in a condition or an effect) over a
  type with a new object (old bindings would ground differently);
- another static fact or static function value over old objects;
- a fact over old objects, initial or reached through the new bindings,
  that the old grounding never reached (old bindings it did not build
  could fire);
- a grounding error or a size limit on the way (the grounder reports it).

The last extension is kept with the old task: when the next one has the
same numbering, reached facts and new objects' statics (a second re-plan
after the same event, at the same or another time), it has the same
actions, and gets the same actions tuple with its own initial state and
goal, so that what is kept per actions tuple (the kernel's arrays,
:func:`planner.grounding.restate.shared`) is reused.
"""

from __future__ import annotations

import dataclasses
from typing import Iterable

import numpy as np

from planner.errors import GroundingError
from planner.grounding import task as T
from planner.grounding.context import Context, GroundingLimits, build_context, fact_text
from planner.grounding.fixpoint import Rule, relaxed_fixpoint
from planner.grounding.grounder import _gc_paused, number_problem, problem_fields
from planner.grounding.linear import Key
from planner.grounding.normalize import DNFTooLarge
from planner.grounding.preferences import has_during
from planner.grounding.numbering import (EMPTY_CONDITION, EMPTY_EFFECT, Numbering,
                                         cand_fluents)
from planner.grounding.restate import (_relaxed, _same, can_reach, keep_for_replans,
                                       relaxed_reachable)
from planner.grounding.schemas import ground_binding, prepare_schema, relaxed_pre, schema_rule
from planner.pddl import model as M


def extend(task: T.GroundTask, domain: M.Domain, old: M.Problem, new: M.Problem,
           limits: GroundingLimits | None = None) -> T.GroundTask | None:
    """The task of ``new`` (a problem with ``old``'s objects and more),
    built from ``task`` (grounded from ``domain`` and ``old``) by grounding
    only the bindings with a new object; None when that may differ from
    grounding ``new`` (see the module docstring: then ground it)."""
    limits = limits or GroundingLimits()
    if (old.timed_init or new.timed_init or domain.derived or task.timed is not None
            or task.derived is not None or has_during(task)):
        return None
    c_old, c_new = build_context(domain, old), build_context(domain, new)
    if c_old.objects.objects != task.objects:
        return None
    types_old = dict(c_old.objects.objects)
    added = {n for n, _ in c_new.objects.objects if n not in types_old}
    if not added or any(c_new.objects.types_of.get(n) != t for n, t in types_old.items()):
        return None
    if not _schemas_allow(domain, c_new, added):
        return None

    def is_old(key: Key) -> bool:
        return not any(a in added for a in key[1])

    if {k for k in c_new.static_true if is_old(k)} != c_old.static_true:
        return None
    olds = {k: v for k, v in c_new.static_values.items() if is_old(k)}
    if olds.keys() != c_old.static_values.keys() or any(
            not _same(v, c_old.static_values[k]) for k, v in olds.items()):
        return None
    try:
        with _gc_paused():      # as the grounder: many small objects, all kept
            return _extend(task, domain, new, c_new, added, is_old, limits)
    except (GroundingError, DNFTooLarge):
        return None            # the grounder raises it with its context


def _schemas_allow(domain: M.Domain, ctx: Context, added: set[str]) -> bool:
    """No conditional effect, and no quantifier over a type with an added object."""
    stack: list = list(domain.actions)
    while stack:
        x = stack.pop()
        if isinstance(x, M.ConditionalEffect):
            return False
        if isinstance(x, (M.Exists, M.Forall, M.ForallEffect)):
            if any(o in added for v in x.variables for o in ctx.objects.of_types(v.types)):
                return False
        if isinstance(x, tuple):
            stack.extend(x)
        elif hasattr(x, "__dataclass_fields__") and not isinstance(x, (M.Atom, M.TypedName)):
            stack.extend(getattr(x, f) for f in x.__dataclass_fields__ if f != "span")
    return True


def _restricted(rule: Rule, added: set[str]) -> list[Rule]:
    """``rule`` split into rules whose bindings have a new object, disjointly:
    the k-th has old objects before parameter k, a new one at k."""
    out = []
    for k in range(rule.n_params):
        at_k = rule.domains[k] & added
        if not at_k:
            continue
        domains = tuple(d - added if j < k else (at_k if j == k else d)
                        for j, d in enumerate(rule.domains))
        if any(not d for d in domains):
            continue
        free = tuple((i, tuple(v for v in vals if v in domains[i])) for i, vals in rule.free)
        out.append(Rule(rule.n_params, rule.atoms, rule.dynamic, domains, free, rule.accept))
    return out


def _extend(task: T.GroundTask, domain: M.Domain, new: M.Problem, ctx: Context,
            added: set[str], is_old, limits: GroundingLimits) -> T.GroundTask | None:
    r = _relaxed(task)
    reachable = can_reach(task)
    fact_id = {k: i for i, k in enumerate(task.facts)}
    init_old = np.zeros(task.num_facts, dtype=bool)
    init_new: list[Key] = []
    for k in ctx.init_facts:
        if not is_old(k):
            init_new.append(k)
            continue
        i = fact_id.get(k)
        if i is None or not reachable[i]:
            return None
        init_old[i] = True

    schemas = [prepare_schema(i, s, ctx, limits) for i, s in enumerate(domain.actions)]
    rules: list[Rule] = []
    of_rule: list[int] = []
    for s in schemas:
        rule = schema_rule(s, ctx, limits)
        for part in ([] if rule is None else _restricted(rule, added)):
            rules.append(part)
            of_rule.append(s.index)

    got = _fixpoint(task, reachable, ctx, rules, [schemas[i] for i in of_rule], init_old,
                    init_new, is_old)
    if got is None:
        return None
    cands, fired, reached, reached_old = got
    kept_new = [c for c, f in zip(cands, fired) if f]
    kept_old = [i for i, pre in enumerate(r.pre) if all(reached_old[p] for p in pre)]
    if len(kept_new) + len(kept_old) > limits.max_actions:
        return None

    def action_fluents() -> set[Key]:
        out: set[Key] = set()
        for c in kept_new:
            out.update(cand_fluents(c))
        if not all(k in out or k in ctx.fluent_init for k in task.fluents):
            out.update(task.fluents[j] for j in _fluents_of(task.actions[i] for i in kept_old))
        return out

    pn = number_problem(new, ctx, reached, limits, action_fluents)
    num, facts, fluents = pn.num, pn.facts, pn.fluents
    state = problem_fields(new, ctx, pn)
    # the actions are decided by the numbering, the reached facts and the
    # new objects' statics: the same as last time, the same actions tuple
    # (and what is kept for it: the kernel's arrays, grounding/restate.shared)
    key = (tuple(facts), tuple(fluents), frozenset(reached), ctx.objects.objects,
           frozenset(k for k in ctx.static_true if not is_old(k)),
           frozenset((k, v) for k, v in ctx.static_values.items() if not is_old(k)))
    tables = T.tables_of(task)
    if tables.grown is not None and tables.grown[0] == key:
        return dataclasses.replace(tables.grown[1], **state)    # its actions, its tables

    renumber = _Renumber(task, num)
    actions = [renumber.action(task.actions[i]) for i in kept_old]
    kept_new.sort(key=lambda c: (c.name, c.args))      # stable: variants keep their order
    actions += [num.action(c, schemas[c.schema].durative) for c in kept_new]
    actions.sort(key=lambda a: (a.name, a.args))      # no binding is old and new
    out = T.GroundTask(
        domain_name=task.domain_name, facts=tuple(facts), fluents=tuple(fluents),
        actions=T.Actions(actions), objects=ctx.objects.objects, schemas=task.schemas,
        schema_parameters=task.schema_parameters, durative=task.durative,
        static_facts=tuple(sorted(fact_text(k) for k in ctx.static_true)), **state)
    tables.grown = (key, out)
    keep_for_replans(out)
    return out


def _fixpoint(task: T.GroundTask, reachable: np.ndarray, ctx: Context, rules: list[Rule],
              rule_schema: list, init_old: np.ndarray, init_new: list[Key], is_old) -> tuple | None:
    """The old actions' relaxed fixpoint and the new bindings' (``rules``,
    ``rule_schema[i]`` the schema of rule i), in turn, until neither reaches
    more (the new bindings seldom add a fact over old objects): the new
    candidates, which of them fire, the facts reached and the old facts
    reached (bool[F] of ``task``); None when an old binding not grounded
    before may fire.  ``init_old`` grows to the old facts reached."""
    fact_id = {k: i for i, k in enumerate(task.facts)}

    def produce(ri: int, args: tuple[str, ...]) -> list:
        return [(c, relaxed_pre(c), list(c.start_effect.adds_all())
                 + list(c.end_effect.adds_all()))
                for c in ground_binding(rule_schema[ri], args)]

    while True:
        reached_old = relaxed_reachable(task, init_old)
        old_facts = [task.facts[i] for i in np.flatnonzero(reached_old).tolist()]
        cands, fired, reached = relaxed_fixpoint(
            rules, sorted(ctx.static_true), old_facts + init_new, produce)
        more = False
        for k in reached:
            if is_old(k):
                i = fact_id.get(k)
                if i is None or not reachable[i]:
                    return None
                if not reached_old[i]:
                    init_old[i] = more = True
        if not more:
            return cands, fired, reached, reached_old


def _fluents_of(actions: Iterable[T.GroundAction]) -> set[int]:
    """The fluent numbers the actions read or change (each shared numeric
    part looked at once)."""
    seen: set[int] = set()
    parts: list[np.ndarray] = []
    for a in actions:
        for item in (*a.start.numeric, *a.overall.numeric, *a.end.numeric,
                     *a.start_effect.numeric, *a.end_effect.numeric, *a.duration):
            if id(item) in seen:
                continue
            seen.add(id(item))
            if isinstance(item, T.NumericEffect):
                parts.append(np.array([item.fluent], dtype=np.int32))
                parts.append(item.value.index)
            else:
                parts.append((item.expr if isinstance(item, T.NumericCondition)
                              else item.value).index)
    if not parts:
        return set()
    flat = np.concatenate(parts)
    return set(np.unique(flat[flat >= 0]).tolist())


class _Renumber:
    """Old actions in a new numbering (facts and fluents by their keys),
    negative conditions and deletes on facts not reached left out, as
    :class:`~planner.grounding.numbering.Numbering` leaves them out.  Equal
    arrays of the old task give one new array (memoized by identity)."""

    def __init__(self, task: T.GroundTask, num: Numbering) -> None:
        F = len(num.fact_id)
        self.fact = np.array([num.fact_id.get(k, -1) for k in task.facts], dtype=np.int32)
        reached = np.zeros(F + 1, dtype=bool)      # index -1: not a fact of the new task
        for k in num.reached:
            reached[num.fact_id[k]] = True
        self.reached = reached
        self.fluent = np.array([num.fluent_id.get(k, -1) for k in task.fluents] + [-2, -1],
                               dtype=np.int32)    # DURATION (-1), TOTAL_TIME (-2) kept
        self.same_fluents = tuple(num.fluent_id) == task.fluents
        self._arrays: tuple[dict, dict] = ({}, {})      # by id: kept as is, folded
        self._numeric: dict = {}

    def _ids(self, a: np.ndarray, fold: bool) -> np.ndarray:
        if not len(a):
            return T.EMPTY_INDEX
        memo = self._arrays[fold]
        got = memo.get(id(a))
        if got is None:
            b = self.fact[a]
            if fold:
                b = b[self.reached[b]]
            got = memo[id(a)] = T.EMPTY_INDEX if not len(b) else T.readonly(b)
        return got

    def _lin(self, e: T.LinearExpr) -> T.LinearExpr:
        if self.same_fluents or not len(e.index):
            return e
        got = self._numeric.get(id(e))
        if got is None:
            got = self._numeric[id(e)] = T.LinearExpr(
                T.readonly(self.fluent[e.index]), e.coef, e.const)
        return got

    def _num(self, n):
        if self.same_fluents:
            return n
        got = self._numeric.get(id(n))
        if got is None:
            if isinstance(n, T.NumericCondition):
                got = T.NumericCondition(self._lin(n.expr), n.op, n.text)
            else:
                got = T.NumericEffect(int(self.fluent[n.fluent]), n.op, self._lin(n.value),
                                      n.text)
            self._numeric[id(n)] = got
        return got

    def condition(self, c: T.Condition) -> T.Condition:
        if c is EMPTY_CONDITION:
            return c
        pos, neg = self._ids(c.pos, False), self._ids(c.neg, True)
        numeric = tuple(map(self._num, c.numeric))
        if not len(pos) and not len(neg) and not numeric:
            return EMPTY_CONDITION
        return T.bulk_condition(pos, neg, numeric)

    def effect(self, e: T.Effect) -> T.Effect:
        if e is EMPTY_EFFECT:
            return e
        add, delete = self._ids(e.add, False), self._ids(e.delete, True)
        numeric = tuple(map(self._num, e.numeric))
        if not len(add) and not len(delete) and not numeric:
            return EMPTY_EFFECT
        return T.bulk_effect(add, delete, numeric, ())

    def action(self, a: T.GroundAction) -> T.GroundAction:
        return T.bulk_action(
            a.name, a.args, a.schema, a.durative, self.condition(a.start),
            self.condition(a.overall), self.condition(a.end), self.effect(a.start_effect),
            self.effect(a.end_effect),
            a.duration if self.same_fluents else tuple(
                T.DurationConstraint(d.op, self._lin(d.value)) for d in a.duration))
