"""Grounding: from the lifted model to a :class:`~planner.grounding.task.GroundTask`.

The steps, in the order they run (Fast Downward's translator does the same
in its ``normalize`` and ``instantiate`` modules, with a Datalog program for
the reachability step)::

    objects by type                       (objects.py)
    static predicates/functions           never changed by an effect -> folded
                                          (context.py)
    per schema:                           (schemas.py)
        conditions to NNF                 (normalize.py)
        conditions and effects compiled   (instantiate.py) templates over the
                                          parameter values
        parameter domains                 each parameter's values from its type,
                                          filtered by the static literals it is
                                          alone in and by static semi-joins
    relaxed reachability, grounding       (fixpoint.py) a semi-naive fixpoint:
    as it goes                            a binding is built only once the
                                          positive atoms of its conditions
                                          (static and dynamic, every time point)
                                          are all reached facts, found by a join
                                          over the facts reached so far
        per binding: conditions to DNF    one candidate per conjunction (variant)
                     effects              when/forall expanded, numeric linear
        per candidate                     fires when all its positive fact
                                          preconditions are reached (deletes and
                                          numbers ignored); its adds are reached
        plain schemas in bulk             (bulk.py) the same templates applied to
                                          all the bindings of a join at once
    numbering                             (numbering.py) facts, fluents,
                                          actions sorted by name

Why reachability drives the grounding: a schema such as depots' ``Lift``
joins several dynamic atoms (``(at ?x ?p) (at ?y ?p) (on ?y ?z)``); pruning
on static predicates alone would build every typed binding (600,000 on IPC
2002 depots instance 1, of which 30,000 can fire).  The result is the same
as building every static binding and then computing reachability: the same
least fixpoint, computed on fewer candidates.

Sizes are checked against :class:`GroundingLimits` before anything large is
built: the number of bindings a schema can have is estimated from its
parameter domains (after static filtering) before any is enumerated, and the
candidates are counted as they are built.
"""

from __future__ import annotations

import contextlib
import dataclasses
import functools
import gc
import math
from typing import Callable

import numpy as np

from planner.errors import GroundingError
from planner.grounding import task as T
from planner.grounding.bulk import Block, FactTables, Ranks, bulk_form
from planner.grounding.constraints import constraint_alternatives, ground_constraints
from planner.grounding.context import Context, GroundingLimits, build_context, fact_text
from planner.grounding.derived import build_rules, close, rule_schemas
from planner.grounding.fixpoint import relaxed_fixpoint
from planner.grounding.instantiate import instantiate, resolver
from planner.grounding.linear import Key, linearize
from planner.grounding.normalize import DNFTooLarge, dnf, nnf
from planner.grounding.numbering import Numbering, lin_keys
from planner.grounding.packed import CandStore
from planner.grounding.schemas import (Schema, ground_binding, prepare_schema, relaxed_pre,
                                       schema_rule)
from planner.grounding.preferences import (build_preferences, compile_preferences,
                                           ground_during_preferences, ground_goal_preferences)
from planner.grounding.semantics import State
from planner.grounding.timed import timed_adds, timed_literals
from planner.pddl import model as M
from planner.pddl.strata import derived_strata

def _ground_reachable(schemas: list[Schema], ctx: Context, limits: GroundingLimits,
                      extra_facts: frozenset[Key] = frozenset(), n_actions: int | None = None
                      ) -> tuple[CandStore, list[int], dict[int, Block], set[Key]]:
    """The candidates built, the numbers of those that can fire, the schemas
    in bulk form with their bindings, and the facts that can hold (relaxed).  ``extra_facts`` are
    reachable besides the initial ones (timed literals); only the first
    ``n_actions`` schemas (the actions, not the derived rules after them)
    may take the bulk form.

    Grounding is driven by reachability (see :mod:`fixpoint`): a binding is
    built only once its positive precondition facts are all reached.
    """
    rules = [schema_rule(s, ctx, limits) for s in schemas]
    built = [0] * len(schemas)
    total = [0]
    ranks = Ranks(name for name, _ in ctx.objects.objects)
    blocks: dict[int, Block] = {}
    store = CandStore()
    actions = schemas[:n_actions]
    n_actions = len(actions)
    if len({s.name for s in actions}) == len(actions):  # the actions are sorted by name
        for s in actions:
            form = bulk_form(s, ranks)
            if form is not None:
                blocks[s.index] = Block(form, ranks)

    def too_many() -> GroundingError:
        # the schema with the most candidates so far (first in domain order)
        worst = schemas[max(range(len(schemas)), key=lambda i: (built[i], -i))]
        return GroundingError(
            f"grounding makes more than {limits.max_actions:,} actions, "
            f"{built[worst.index]:,} of them from schema '{worst.name}' "
            f"(limit max_actions={limits.max_actions:,})",
            span=worst.schema.span, context=worst.context(),
            hint="raise GroundingLimits.max_actions")

    def produce(si: int, args: tuple[str, ...]) -> list:
        s = schemas[si]
        try:
            cands = ground_binding(s, args)
        except (DNFTooLarge, GroundingError) as exc:
            raise _schema_error(s, exc, limits) from None
        built[si] += len(cands)
        total[0] += len(cands)
        if total[0] > limits.max_actions:
            raise too_many()
        # packed as they come: only the numbers stay (packed.py)
        return [(store.add(c, whole=si >= n_actions), relaxed_pre(c),
                 list(c.start_effect.adds_all()) + list(c.end_effect.adds_all()))
                for c in cands]

    def produce_batch(si: int, bindings: list[tuple[str, ...]]) -> list[Key]:
        block = blocks[si]
        R, mask = block.keep(bindings)
        n = int(mask.sum())
        if total[0] + n > limits.max_actions:
            # counted binding by binding, as they come, up to the one over the limit
            over = limits.max_actions - total[0] + 1
            built[si] += over
            total[0] += over
            raise too_many()
        built[si] += n
        total[0] += n
        try:
            return block.add(bindings, R, mask)
        except GroundingError as exc:
            raise _schema_error(schemas[si], exc, limits) from None

    cands, fired, reached = relaxed_fixpoint(
        rules, sorted(ctx.static_true), ctx.init_facts | extra_facts, produce, produce_batch,
        [i in blocks for i in range(len(schemas))])
    return store, [c for c, f in zip(cands, fired) if f], blocks, reached


def _schema_error(s: Schema, exc: Exception, limits: GroundingLimits) -> GroundingError:
    """A grounding error of a binding of ``s``, naming the schema."""
    if isinstance(exc, DNFTooLarge):
        return GroundingError(
            f"the condition of schema '{s.name}' expands into at least {exc.size:,} "
            f"disjuncts, more than the limit of {limits.max_dnf_terms:,}",
            span=s.schema.span, context=s.context(),
            hint="raise GroundingLimits.max_dnf_terms or simplify the disjunction")
    if not exc.context:
        exc.context = s.context()
    return exc


def _all_facts(reached, goal_alts) -> list[Key]:
    """The task's facts, sorted: those reached and the goal's, kept even when
    unreachable (the goal then names them)."""
    fact_set = set(reached)
    for a in goal_alts:
        fact_set.update(a.pos)
        fact_set.update(a.neg)
    return sorted(fact_set)


def _all_fluents(fluent_set: set[Key], goal_alts, metric_lin) -> list[Key]:
    """The task's fluents, sorted: ``fluent_set`` (the initial values' and the
    actions') and those the goal's numeric conditions and the metric read."""
    for a in goal_alts:
        for n in a.num:
            fluent_set.update(lin_keys(n.lin))
    if metric_lin is not None:
        fluent_set.update(lin_keys(metric_lin))
    return sorted(fluent_set)


def initial_facts(num: Numbering, ctx: Context) -> np.ndarray:
    """bool[F]: the facts of the initial state, numbered by ``num``."""
    init = np.zeros(len(num.fact_id), dtype=bool)
    for k in ctx.init_facts:
        init[num.fact_id[k]] = True
    return init


# ============================================================ the tail
# What a problem adds to the actions grounded for it: its goal, the facts and
# fluents numbered, its initial state and metric.  The grounder and the
# incremental grounder (extend.py) both end with it, so a task grounded
# either way is numbered the same.
@dataclasses.dataclass(frozen=True)
class ProblemNumbering:
    """A problem's facts and fluents, numbered, with its goal's alternatives
    and its metric (linear, before numbering)."""

    num: Numbering
    facts: list[Key]
    fluents: list[Key]
    goal_alts: list
    metric_lin: object | None
    constraints: list = dataclasses.field(default_factory=list)  # LiftedGround, PDDL 3
    #: the goal preferences' ground instances (grounding/preferences.py)
    preferences: list = dataclasses.field(default_factory=list)


def number_problem(problem: M.Problem, ctx: Context, reached: set[Key], limits: GroundingLimits,
                   action_fluents: Callable[[], set[Key]]) -> ProblemNumbering:
    """Number the facts (``reached`` and the goal's) and the fluents (the
    initial values', those ``action_fluents()`` names, the goal's and the
    metric's) of ``problem``.  ``action_fluents`` is called after the goal
    and the metric are read (their errors come first).

    Raises GroundingError for a goal or a fact count over ``limits``, or a
    metric that is not linear."""
    try:
        goal_alts = dnf(instantiate(nnf(problem.goal), {}, ctx), limits.max_dnf_terms)
    except DNFTooLarge as exc:
        raise GroundingError(f"the goal expands into at least {exc.size:,} disjuncts, more than "
                             f"the limit of {limits.max_dnf_terms:,}",
                             span=problem.goal.span) from None
    constraints = ground_constraints(problem.constraints, ctx, limits) \
        if ctx.domain.constraints or problem.constraints else []
    named = goal_alts + constraint_alternatives(constraints)
    facts = _all_facts(reached, named)
    if len(facts) > limits.max_facts:
        raise _too_many_facts(facts, limits)
    metric_lin = None
    if problem.metric is not None:
        metric_lin = linearize(problem.metric.expr, resolver({}, ()), ctx.static_value)
    fluent_set: set[Key] = set(ctx.fluent_init)
    fluent_set.update(action_fluents())
    fluents = _all_fluents(fluent_set, named, metric_lin)
    return ProblemNumbering(Numbering(facts, fluents, reached), facts, fluents, goal_alts,
                            metric_lin, constraints, ground_goal_preferences(problem, ctx, limits))


def _too_many_facts(facts: list[Key], limits: GroundingLimits) -> GroundingError:
    counts: dict[str, int] = {}
    for p, _ in facts:
        counts[p] = counts.get(p, 0) + 1
    worst = max(sorted(counts), key=lambda p: counts[p])
    return GroundingError(
        f"grounding produces {len(facts):,} facts, more than the limit of "
        f"{limits.max_facts:,} (predicate '{worst}' has {counts[worst]:,})",
        hint="raise GroundingLimits.max_facts")


def problem_fields(problem: M.Problem, ctx: Context, pn: ProblemNumbering,
                   init: np.ndarray | None = None) -> dict:
    """The :class:`GroundTask` fields of ``problem``'s state in numbering
    ``pn``: its name, initial facts (``init`` when given, else the
    context's), initial values, goal and metric."""
    num = pn.num
    if init is None:
        init = initial_facts(num, ctx)
    metric = None
    if pn.metric_lin is not None:
        metric = T.Metric(problem.metric.sense, num.lin(pn.metric_lin),
                          f"({problem.metric.sense} {pn.metric_lin.text})")
    return dict(
        problem_name=problem.name, init=T.readonly(init),
        init_values=T.readonly(np.array([ctx.fluent_init.get(k, math.nan) for k in pn.fluents],
                                        dtype=np.float64)),
        goal=tuple(num.condition(a, fold_neg=False) for a in pn.goal_alts), metric=metric,
        constraints=tuple(
            T.GroundConstraint(g.op, tuple(tuple(num.condition(a, fold_neg=False) for a in f)
                                           for f in g.alts),
                               g.times, g.text, g.preference, g.source)
            for g in pn.constraints),
        preferences=build_preferences(ctx.domain, problem, pn.preferences, num))


# ==================================================================== ground
def ground(domain: M.Domain, problem: M.Problem,
           limits: GroundingLimits | None = None) -> T.GroundTask:
    """Ground a problem of a domain into a :class:`GroundTask`.

    Parameters
    ----------
    domain, problem:
        The lifted model (from the parser or built in code).
    limits:
        Size limits; :class:`GroundingLimits` defaults when None.

    Returns
    -------
    GroundTask
        Facts, fluents and actions numbered in sorted order, so that the same
        input always gives the same arrays.

    Raises
    ------
    GroundingError
        When a limit is exceeded (naming the schema and the size), or for a
        numeric expression that is not linear, with its source span.
    """
    with _gc_paused():
        return _ground(domain, problem, limits or GroundingLimits())


@contextlib.contextmanager
def _gc_paused():
    """Pause CPython's cyclic garbage collector, and restore it on exit.

    Grounding allocates hundreds of thousands of small acyclic objects (fact
    keys, conjunctions, effects) and keeps them; the collector would rescan
    all of them again and again as they accumulate (at times more than half
    of grounding's time, see docs/tuning.md#grounding-measurements).  Reference counting
    still frees everything that is not kept; the collector's state is put
    back as it was, errors included.  On the way out the survivors are moved
    to the oldest generation (``freeze`` + ``unfreeze``, only when nothing
    else has frozen objects): otherwise the first young-generation collection
    after grounding would scan all of them at once.
    """
    was_enabled = gc.isenabled()
    gc.disable()
    try:
        yield
    finally:
        if was_enabled:
            if gc.get_freeze_count() == 0:
                gc.freeze()
                gc.unfreeze()
            gc.enable()


def _ground(domain: M.Domain, problem: M.Problem, limits: GroundingLimits) -> T.GroundTask:
    # PDDL 3: precondition preferences become counting effects (preferences.py)
    domain, problem = compile_preferences(domain, problem)
    ctx = build_context(domain, problem)
    n_actions = len(domain.actions)
    # derived rules ground as pseudo schemas after the actions (derived.py)
    lifted = list(domain.actions) + rule_schemas(domain)
    schemas = [prepare_schema(i, s, ctx, limits) for i, s in enumerate(lifted)]
    store, kept, blocks, reached = _ground_reachable(schemas, ctx, limits,
                                                     frozenset(timed_adds(problem)), n_actions)
    ranks = next(iter(blocks.values())).ranks if blocks else None
    for s in schemas:
        if s.index not in blocks:      # a bulk form still applies its templates
            s.release()
    rule_cands = [store.whole(i) for i in kept if store.schema[i] >= n_actions]
    kept = [i for i in kept if store.schema[i] < n_actions]
    names, args = [s.name for s in schemas], store.args
    kept.sort(key=lambda i: (names[store.schema[i]], args[i]))  # stable: variants keep their order

    pn = number_problem(problem, ctx, reached, limits,
                        functools.partial(_action_fluents, store, kept, blocks, schemas, limits))
    actions = store.actions(kept, pn.num, schemas)
    del store, kept
    if blocks:
        actions = _with_blocks(actions, blocks, schemas, FactTables(pn.num, ranks))
    init = initial_facts(pn.num, ctx)
    derived = None
    if domain.derived:
        derived = build_rules(
            [(c.schema - n_actions, c.args, pn.num.fact_id[next(iter(c.start_effect.add))],
              pn.num.condition(c.start)) for c in rule_cands],
            derived_strata(domain), domain, len(pn.facts))
        init = close(derived, State(init, np.zeros(0))).facts
    fields = problem_fields(problem, ctx, pn, init)
    during = ground_during_preferences(domain, actions, ctx, pn.num, limits)
    if during:
        fields["preferences"] = dataclasses.replace(fields["preferences"], during=during)
    return T.GroundTask(
        domain_name=domain.name,
        facts=tuple(pn.facts),
        fluents=tuple(pn.fluents),
        actions=T.Actions(actions),
        objects=ctx.objects.objects,
        schemas=tuple(s.name for s in domain.actions),
        schema_parameters=tuple(tuple((p.name, p.types) for p in s.parameters)
                                for s in domain.actions),
        durative=any(isinstance(s, M.DurativeAction) for s in domain.actions),
        static_facts=tuple(sorted(fact_text(k) for k in ctx.static_true)),
        timed=timed_literals(problem, pn.num.fact_id),
        derived=derived,
        **fields,
    )


def _action_fluents(store: CandStore, kept: list[int], blocks: dict[int, Block],
                    schemas: list[Schema], limits: GroundingLimits) -> set[Key]:
    """The fluents the kept candidates and the bulk schemas' actions read or
    change (the bulk forms finished first)."""
    out: set[Key] = set()
    for i in kept:
        out.update(store.fluents(i))
    for si, block in blocks.items():
        try:
            block.finish()
        except GroundingError as exc:
            raise _schema_error(schemas[si], exc, limits) from None
        out.update(block.fluent_keys())
    return out


def _with_blocks(actions: list[T.GroundAction], blocks: dict[int, Block],
                 schemas: list[Schema], tables: FactTables) -> list[T.GroundAction]:
    """``actions`` with the bulk schemas' actions, sorted by (name, args):
    each schema's actions are sorted by args, and the names differ (the
    bulk form is used only then)."""
    by_schema: dict[int, list[T.GroundAction]] = {}
    for a in actions:
        by_schema.setdefault(a.schema, []).append(a)
    for si, block in blocks.items():
        by_schema[si] = block.actions(tables.num, tables)
    return [a for s in sorted(schemas, key=lambda s: s.name) for a in by_schema.get(s.index, ())]
