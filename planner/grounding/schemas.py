"""Schemas prepared for grounding, their reachability rules and their bindings.

Per schema, once: the conditions in NNF, split into the top-level static
literals over the parameters (the *join*, decided before any binding is
built) and the rest; the rest and the effects compiled into templates
(:mod:`instantiate`).  Per binding that reachability produces,
:func:`ground_binding` applies the templates: one candidate per variant.
"""

from __future__ import annotations

import itertools
import math
from dataclasses import dataclass
from typing import Callable

from planner.errors import GroundingError
from planner.grounding.context import Context, GroundingLimits
from planner.grounding.fixpoint import Rule
from planner.grounding.effects import Eff, compile_effects, prepare_effect
from planner.grounding.instantiate import (Positions, Values, arg_template, compile_condition,
                                           filler, memoized, num_vars, resolver)
from planner.grounding.linear import Key, linearize
from planner.grounding.normalize import Conj, conjuncts, nnf
from planner.pddl import model as M

WHENS = ("start", "all", "end")


@dataclass
class Schema:
    """A schema prepared for grounding."""

    index: int
    schema: M.Schema
    durative: bool
    params: tuple[str, ...]
    conditions: dict[str, M.Formula]       # "start"/"all"/"end" -> NNF, full
    join: list[tuple[M.Atom, bool]]        # top-level static literals
    effects: tuple                         # prepared (conditions in NNF)
    residual: dict[str, Callable[[Values], list[Conj]]]  # the rest, as DNF templates
    effect: Callable[[Values], tuple[Eff, Eff]]          # (start, end) template
    duration: tuple[Callable[[Values], tuple], ...]      # (op, Lin) templates

    @property
    def name(self) -> str:
        return self.schema.name

    def context(self) -> tuple[str, ...]:
        kind = "durative action" if self.durative else "action"
        return (f"{kind} '{self.name}'",)

    def release(self) -> None:
        """Drop the templates once every binding is built: their memos (one
        entry per distinct value read, see docs/tuning.md#grounding-measurements) are freed
        before the actions are built, which then reuse that memory."""
        self.residual = self.effect = self.duration = None


def _static_literal(c: M.Formula, ctx: Context, params: set[str]) -> tuple | None:
    """``(atom, positive)`` when ``c`` is a static or equality literal over
    parameters and constants (decided per binding before anything is built)."""
    atom, positive = (c, True) if isinstance(c, M.Atom) else (
        (c.arg, False) if isinstance(c, M.Not) and isinstance(c.arg, M.Atom) else (None, True))
    if (atom is not None and (atom.predicate == "=" or atom.predicate not in ctx.fluent_preds)
            and all(isinstance(t, M.Constant) or t.name in params for t in atom.args)):
        return atom, positive
    return None


def prepare_schema(index: int, schema: M.Schema, ctx: Context,
                   limits: GroundingLimits) -> Schema:
    durative = isinstance(schema, M.DurativeAction)
    if durative:
        by_time: dict[str, list[M.Formula]] = {"start": [], "all": [], "end": []}
        for tf in schema.conditions:
            by_time[tf.when].append(tf.formula)
        conditions = {w: nnf(M.And(tuple(fs))) for w, fs in by_time.items()}
        duration = schema.duration
    else:
        conditions = {"start": nnf(schema.precondition), "all": M.And(()), "end": M.And(())}
        duration = ()
    params = tuple(p.name for p in schema.parameters)
    pos_of: Positions = {p: i for i, p in enumerate(params)}
    join: list[tuple[M.Atom, bool]] = []
    residual = {}
    for when, f in conditions.items():
        rest = []
        for c in conjuncts(f):
            literal = _static_literal(c, ctx, set(params))
            if literal is None:
                rest.append(c)
            else:
                join.append(literal)
        residual[when] = compile_condition(M.And(tuple(rest)), pos_of, ctx,
                                           limits.max_dnf_terms)
    effects = tuple(prepare_effect(e, schema.name) for e in schema.effects)
    return Schema(index, schema, durative, params, conditions, join, effects, residual,
                  compile_effects(effects, pos_of, ctx, limits.max_dnf_terms),
                  tuple(_duration_template(dc, pos_of, ctx) for dc in duration))


def _duration_template(dc: M.DurationConstraint, pos_of: Positions, ctx: Context):
    def make(values: Values) -> tuple:
        return dc.op, linearize(dc.value, resolver(pos_of, values), ctx.static_value)
    return memoized(num_vars(dc.value, set()), pos_of, make)


# ============================================================ reachability
def _static_domains(s: Schema, ctx: Context, limits: GroundingLimits):
    """Each parameter's values and the static literals left to check, or None
    when a ground static literal of ``s`` is false (it can never apply).

    Values for each parameter come from its type, filtered by the unary static
    literals and by the positive static literals it occurs in (a semi-join);
    the literals over two or more parameters are returned as checks.  Raises
    when the number of bindings these allow (an upper bound, estimated from a
    join's fan-out) exceeds the limit, before anything is enumerated.
    """
    pos_of = {p: i for i, p in enumerate(s.params)}
    domains = [list(ctx.objects.of_types(p.types)) for p in s.schema.parameters]
    checks: list[tuple[str, tuple, bool]] = []
    gens: list = [None] * len(s.params)

    for atom, positive in s.join:
        sp = arg_template(atom.args, pos_of)
        var_pos = sorted({x for x in sp if x.__class__ is int})
        if not var_pos:                         # ground literal: decide once
            if atom.predicate == "=":
                value = len(sp) == 2 and sp[0] == sp[1]
            else:
                value = (atom.predicate, sp) in ctx.static_true
            if value != positive:
                return None
            continue
        if atom.predicate != "=" and positive:
            # semi-join: each variable's values must occur at its positions
            for j, x in enumerate(sp):
                if x.__class__ is int:
                    seen = {args[j] for p, args in ctx.static_true
                            if p == atom.predicate and len(args) == len(sp)}
                    domains[x] = [v for v in domains[x] if v in seen]
        depth = var_pos[-1]
        if len(var_pos) == 1 and atom.predicate != "=":
            keep = []
            for v in domains[depth]:
                args = tuple(v if x.__class__ is int else x for x in sp)
                if ((atom.predicate, args) in ctx.static_true) == positive:
                    keep.append(v)
            domains[depth] = keep
            continue
        checks.append((atom.predicate, sp, positive))
        if positive and gens[depth] is None and atom.predicate != "=":
            free = sp.index(depth)
            bound = tuple(j for j, x in enumerate(sp) if x != depth)
            gens[depth] = (atom.predicate, free, bound)

    # an upper bound: a parameter fed by a join has at most the index's
    # largest fan-out values per binding of the parameters before it
    estimate = math.prod(min(len(d), ctx.fanout(*gens[i])) if gens[i] else len(d)
                         for i, d in enumerate(domains))
    if estimate > limits.max_candidates_per_schema:
        raise GroundingError(
            f"schema '{s.name}' has about {estimate:,} parameter bindings after static "
            f"filtering, more than the limit of {limits.max_candidates_per_schema:,}",
            span=s.schema.span, context=s.context(),
            hint="raise GroundingLimits.max_candidates_per_schema, or add static "
                 "preconditions (types, static predicates) that restrict the parameters")
    return domains, checks


def start_add_predicates(effects, timing: str = "start") -> set[str]:
    """Predicates that an effect of the schema may add at its start."""
    out: set[str] = set()
    for e in effects:
        if isinstance(e, M.AddEffect):
            if timing == "start":
                out.add(e.atom.predicate)
        elif isinstance(e, (M.ConditionalEffect, M.ForallEffect)):
            out |= start_add_predicates(e.effects, timing)
        elif isinstance(e, M.TimedEffect):
            out |= start_add_predicates((e.effect,), e.when)
    return out


def schema_rule(s: Schema, ctx: Context, limits: GroundingLimits) -> Rule | None:
    """The schema as a rule of the reachability fixpoint (None: never applies).

    The body is every positive top-level atom of its conditions over
    parameters and constants.  An over-all or at-end atom that the schema may
    add itself at its start stays out: the action need not wait for it.
    """
    found = _static_domains(s, ctx, limits)
    if found is None:
        return None
    domains, checks = found
    pos_of = {p: i for i, p in enumerate(s.params)}
    self_added = start_add_predicates(s.effects) if s.durative else set()
    atoms: list[tuple[str, tuple]] = []
    for when in WHENS:
        for c in conjuncts(s.conditions[when]):
            if not isinstance(c, M.Atom) or c.predicate == "=":
                continue
            dynamic = c.predicate in ctx.fluent_preds
            if when != "start" and dynamic and c.predicate in self_added:
                continue
            sp = arg_template(c.args, pos_of)
            if sp is not None and (c.predicate, sp) not in atoms:
                atoms.append((c.predicate, sp))
    covered = {x for _, sp in atoms for x in sp if x.__class__ is int}
    # negative static literals and (in)equalities; positive ones are body atoms
    tests = [(pred, filler(sp), positive)
             for pred, sp, positive in checks if pred == "=" or not positive]
    static_true = ctx.static_true

    def accept(args: tuple[str, ...]) -> bool:
        for pred, fill, positive in tests:
            vals = fill(args)
            if pred == "=":
                value = len(vals) == 2 and vals[0] == vals[1]
            else:
                value = (pred, vals) in static_true
            if value != positive:
                return False
        return True

    return Rule(n_params=len(s.params), atoms=tuple(atoms),
                dynamic=tuple(p in ctx.fluent_preds for p, _ in atoms),
                domains=tuple(frozenset(d) for d in domains),
                free=tuple((i, tuple(d)) for i, d in enumerate(domains) if i not in covered),
                accept=accept if tests else None)


# ================================================================ bindings
@dataclass(slots=True)
class Cand:
    """One candidate ground action (one variant) before numbering."""

    schema: int
    name: str
    args: tuple[str, ...]
    start: Conj
    overall: Conj
    end: Conj
    start_effect: Eff
    end_effect: Eff
    duration: tuple  # ((op, Lin), ...)


def ground_binding(s: Schema, args: tuple[str, ...]) -> list[Cand]:
    """The candidate ground actions (variants) of one binding of ``s``.

    The binding must satisfy the schema's static join literals (they are not
    checked again here).  Raises :class:`DNFTooLarge` for a condition whose
    DNF is too large; the caller names the schema.
    """
    alts = []
    for when in WHENS:
        d = s.residual[when](args)
        if not d:
            return []
        alts.append(d)
    start_eff, end_eff = s.effect(args)
    duration = tuple(d(args) for d in s.duration)
    return [Cand(s.index, s.name, args, a, b, c, start_eff, end_eff, duration)
            for a, b, c in itertools.product(*alts)]


def relaxed_pre(c: Cand) -> list[Key]:
    """The facts that must be reached before ``c`` can fire, sorted.

    Deletes, negative and numeric conditions are ignored (an
    over-approximation); the over-all and at-end conditions an action
    achieves itself at its start are not required before it starts.
    """
    pre = set(c.start.pos)
    if c.overall.pos or c.end.pos:
        pre |= (c.overall.pos | c.end.pos) - set(c.start_effect.add)
    return sorted(pre)
