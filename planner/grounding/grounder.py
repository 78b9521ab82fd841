"""Grounding: from the lifted model to a :class:`~planner.grounding.task.GroundTask`.

The steps, in the order they run (Fast Downward's translator does the same
in its ``normalize`` and ``instantiate`` modules, with a Datalog program for
the reachability step)::

    objects by type                       (objects.py)
    static predicates/functions           never changed by an effect -> folded
    per schema:
        conditions to NNF                 (normalize.py)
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
    numbering                             facts, fluents, actions sorted by name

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
import gc
import itertools
import math
import operator
from dataclasses import dataclass, field

import numpy as np

from planner.errors import GroundingError
from planner.grounding import task as T
from planner.grounding.linear import (DURATION_KEY, TOTAL_TIME_KEY, Key, Lin, difference,
                                      linearize)
from planner.grounding.normalize import (EMPTY, FALSE, TRUE, Conj, DNFTooLarge, NumCond,
                                         conjuncts, dnf, g_and, g_or, nnf)
from planner.grounding.fixpoint import Rule, relaxed_fixpoint
from planner.grounding.objects import ObjectTable, build_objects
from planner.grounding.semantics import compare
from planner.pddl import model as M


@dataclass(frozen=True)
class GroundingLimits:
    """Sizes beyond which grounding stops with a :class:`GroundingError`.

    The defaults allow every IPC benchmark of the project and stop well
    before a 2-core, few-GB machine runs out of memory.
    """

    max_actions: int = 2_000_000
    max_facts: int = 2_000_000
    max_candidates_per_schema: int = 50_000_000
    max_dnf_terms: int = 10_000


# ===================================================================== context
@dataclass
class _Context:
    """What every schema's grounding reads: objects, statics, initial values."""

    domain: M.Domain
    problem: M.Problem
    objects: ObjectTable
    fluent_preds: frozenset[str]
    fluent_funcs: frozenset[str]
    static_true: frozenset[Key]          # static facts true in :init
    init_facts: frozenset[Key]           # fluent facts true in :init
    static_values: dict[Key, float]      # static function values
    fluent_init: dict[Key, float]        # fluent function values in :init
    _index: dict = field(default_factory=dict)

    def is_static_pred(self, pred: str) -> bool:
        return pred not in self.fluent_preds

    def static_value(self, key: Key) -> float | None:
        if key[0] in self.fluent_funcs:
            return None
        return self.static_values.get(key, float("nan"))

    def lookup(self, pred: str, free: int, bound: tuple[int, ...],
               values: tuple[str, ...]) -> tuple[str, ...]:
        """Values at position ``free`` of the true static facts of ``pred``
        whose positions ``bound`` hold ``values`` (sorted; index built once)."""
        return self._table(pred, free, bound).get(values, ())

    def fanout(self, pred: str, free: int, bound: tuple[int, ...]) -> int:
        """The largest number of values :meth:`lookup` can return."""
        return max((len(v) for v in self._table(pred, free, bound).values()), default=0)

    def _table(self, pred: str, free: int, bound: tuple[int, ...]) -> dict:
        ikey = (pred, free, bound)
        table = self._index.get(ikey)
        if table is None:
            acc: dict[tuple[str, ...], set[str]] = {}
            for p, args in self.static_true:
                if p == pred and len(args) > max((free,) + bound):
                    acc.setdefault(tuple(args[i] for i in bound), set()).add(args[free])
            table = {k: tuple(sorted(v)) for k, v in acc.items()}
            self._index[ikey] = table
        return table


def _effect_leaves(effects: tuple) -> list:
    out: list = []
    stack = list(effects)
    while stack:
        e = stack.pop()
        if isinstance(e, (M.AddEffect, M.DeleteEffect, M.NumericEffect)):
            out.append(e)
        elif isinstance(e, (M.ConditionalEffect, M.ForallEffect)):
            stack.extend(e.effects)
        elif isinstance(e, M.TimedEffect):
            stack.append(e.effect)
    return out


def build_context(domain: M.Domain, problem: M.Problem) -> _Context:
    """Objects, static predicates and functions, and the initial state."""
    fluent_preds: set[str] = set()
    fluent_funcs: set[str] = set()
    for schema in domain.actions:
        for leaf in _effect_leaves(schema.effects):
            if isinstance(leaf, M.NumericEffect):
                fluent_funcs.add(leaf.fluent.function)
            else:
                fluent_preds.add(leaf.atom.predicate)
    objects = build_objects(domain, problem)
    static_true: set[Key] = set()
    init_facts: set[Key] = set()
    for atom in problem.init:
        key = (atom.predicate, tuple(t.name for t in atom.args))
        (init_facts if atom.predicate in fluent_preds else static_true).add(key)
    static_values: dict[Key, float] = {}
    fluent_init: dict[Key, float] = {}
    for ni in problem.numeric_init:
        key = (ni.fluent.function, tuple(t.name for t in ni.fluent.args))
        (fluent_init if ni.fluent.function in fluent_funcs else static_values)[key] = \
            float(ni.value)
    return _Context(domain, problem, objects, frozenset(fluent_preds),
                    frozenset(fluent_funcs), frozenset(static_true), frozenset(init_facts),
                    static_values, fluent_init)


# ============================================================ instantiation
def _resolver(binding: dict[str, str]):
    def resolve(term) -> str:
        if isinstance(term, M.Variable):
            try:
                return binding[term.name]
            except KeyError:
                raise GroundingError(f"variable {term.name} is not bound here "
                                     "(not a parameter or quantified variable)",
                                     span=term.span) from None
        return term.name
    return resolve


def _fact_text(key: Key) -> str:
    return "(" + " ".join((key[0],) + key[1]) + ")"


def _combos(ctx: _Context, variables: tuple[M.TypedName, ...]):
    domains = [ctx.objects.of_types(v.types) for v in variables]
    names = [v.name for v in variables]
    for combo in itertools.product(*domains):
        yield dict(zip(names, combo))


def instantiate(f: M.Formula, binding: dict[str, str], ctx: _Context,
                keep_static: bool = False) -> tuple:
    """The ground formula of NNF formula ``f`` under ``binding``.

    Static atoms, equality and constant comparisons are evaluated (or, with
    ``keep_static``, kept as static literals for explanations).
    """
    if isinstance(f, M.Atom) or (isinstance(f, M.Not) and isinstance(f.arg, M.Atom)):
        positive = isinstance(f, M.Atom)
        atom = f if positive else f.arg
        try:
            args = tuple(binding[t.name] if isinstance(t, M.Variable) else t.name
                         for t in atom.args)
        except KeyError:
            resolve = _resolver(binding)
            args = tuple(resolve(t) for t in atom.args)  # raises, naming the variable
        key = (atom.predicate, args)
        if atom.predicate == "=":
            value = len(args) == 2 and args[0] == args[1]
        elif atom.predicate not in ctx.fluent_preds:
            value = key in ctx.static_true
        else:
            return ("L", key, positive)
        if keep_static:
            text = _fact_text(key)
            return ("S", text if positive else f"(not {text})", positive, value)
        return TRUE if value == positive else FALSE
    if isinstance(f, M.And):
        parts = []
        for p in f.parts:
            g = instantiate(p, binding, ctx, keep_static)
            if g == FALSE:
                return FALSE
            parts.append(g)
        return g_and(parts)
    if isinstance(f, M.Or):
        parts = []
        for p in f.parts:
            g = instantiate(p, binding, ctx, keep_static)
            if g == TRUE:
                return TRUE
            parts.append(g)
        return g_or(parts)
    if isinstance(f, (M.Exists, M.Forall)):
        parts = [instantiate(f.body, {**binding, **extra}, ctx, keep_static)
                 for extra in _combos(ctx, f.variables)]
        return g_or(parts) if isinstance(f, M.Exists) else g_and(parts)
    if isinstance(f, M.Comparison):
        resolve = _resolver(binding)
        a = linearize(f.lhs, resolve, ctx.static_value)
        b = linearize(f.rhs, resolve, ctx.static_value)
        text = f"({f.op} {a.text} {b.text})"
        lin = difference(a, b)
        if lin.is_constant():
            value = compare(lin.const, f.op)
            if keep_static:
                return ("S", text, True, value)
            return TRUE if value else FALSE
        return ("N", NumCond(f.op, lin, text))
    raise GroundingError(f"unsupported formula {type(f).__name__}",
                         span=getattr(f, "span", None))


# ================================================================== effects
@dataclass
class _Eff:
    """A grounded effect while grounding (fact keys, not yet indices)."""

    add: dict = field(default_factory=dict)      # ordered set of keys
    delete: dict = field(default_factory=dict)
    numeric: list = field(default_factory=list)  # (fluent key, op, Lin, text)
    conditional: dict = field(default_factory=dict)  # tuple[Conj] -> _Eff

    def adds_all(self):
        yield from self.add
        for sub in self.conditional.values():
            yield from sub.add


def _prepare_effect(e, schema_name: str, timing: str | None = None):
    """Effects with their conditions put into NNF once per schema."""
    if isinstance(e, M.ConditionalEffect):
        parts = [e.condition]
        leaf_times = set(_leaf_timings(e.effects)) | ({timing} if timing else set())
        for tf in e.timed_condition:
            if tf.when != "all" and any(t != tf.when for t in leaf_times):
                raise GroundingError(
                    f"a conditional effect whose condition is 'at {tf.when}' but whose "
                    "effect happens at another time is not supported", span=e.span,
                    context=(f"action '{schema_name}'", "effect"))
            parts.append(tf.formula)
        cond = nnf(M.And(tuple(parts), span=e.span))
        return M.ConditionalEffect(cond, tuple(_prepare_effect(x, schema_name, timing)
                                               for x in e.effects), (), span=e.span)
    if isinstance(e, M.ForallEffect):
        return M.ForallEffect(e.variables, tuple(_prepare_effect(x, schema_name, timing)
                                                 for x in e.effects), span=e.span)
    if isinstance(e, M.TimedEffect):
        return M.TimedEffect(e.when, _prepare_effect(e.effect, schema_name, e.when),
                             span=e.span)
    return e


def _leaf_timings(effects) -> list[str]:
    out = []
    for e in effects:
        if isinstance(e, M.TimedEffect):
            out.append(e.when)
        elif isinstance(e, (M.ConditionalEffect, M.ForallEffect)):
            out.extend(_leaf_timings(e.effects))
    return out


def _ground_effects(effects, binding, ctx: _Context, timing: str, conds: tuple,
                    out: dict[str, list], limit: int) -> None:
    """Append ``(timing, condition formulas, kind, payload)`` leaves to ``out``."""
    resolve = _resolver(binding)
    for e in effects:
        if isinstance(e, (M.AddEffect, M.DeleteEffect)):
            key = (e.atom.predicate, tuple(resolve(t) for t in e.atom.args))
            out[timing].append((conds, "add" if isinstance(e, M.AddEffect) else "del", key))
        elif isinstance(e, M.NumericEffect):
            key = (e.fluent.function, tuple(resolve(t) for t in e.fluent.args))
            value = linearize(e.value, resolve, ctx.static_value)
            text = f"({e.op} {_fact_text(key)} {value.text})"
            out[timing].append((conds, "num", (key, e.op, value, text)))
        elif isinstance(e, M.ConditionalEffect):
            g = instantiate(e.condition, binding, ctx)
            if g == FALSE:
                continue
            _ground_effects(e.effects, binding, ctx, timing,
                            conds if g == TRUE else conds + (g,), out, limit)
        elif isinstance(e, M.ForallEffect):
            for extra in _combos(ctx, e.variables):
                _ground_effects(e.effects, {**binding, **extra}, ctx, timing, conds, out,
                                limit)
        elif isinstance(e, M.TimedEffect):
            _ground_effects((e.effect,), binding, ctx, e.when, conds, out, limit)
        else:
            raise GroundingError(f"unsupported effect {type(e).__name__}",
                                 span=getattr(e, "span", None))


def _collect(leaves: list, limit: int) -> _Eff:
    eff = _Eff()
    for conds, kind, payload in leaves:
        target = eff
        if conds:
            alts = tuple(dnf(g_and(list(conds)), limit))
            if not alts:
                continue
            if alts != (EMPTY,):
                target = eff.conditional.setdefault(alts, _Eff())
        if kind == "add":
            target.add[payload] = None
        elif kind == "del":
            target.delete[payload] = None
        else:
            target.numeric.append(payload)
    return eff


# ================================================================== schemas
@dataclass
class _Schema:
    """A schema prepared for grounding."""

    index: int
    schema: M.Schema
    durative: bool
    params: tuple[str, ...]
    conditions: dict[str, M.Formula]       # "start"/"all"/"end" -> NNF, full
    residual: dict[str, M.Formula]         # the same without the join literals
    join: list[tuple[M.Atom, bool]]        # top-level static literals
    effects: tuple
    duration: tuple[M.DurationConstraint, ...]
    fast_conditions: dict | None = None    # when -> (literals, comparisons), see _compile
    fast_effects: dict | None = None       # timing -> (adds, deletes, numeric)
    memo: dict = field(default_factory=dict)  # numeric parts by the arguments they use
    durations: tuple = ()                  # (tag, constraint, positions), see _memo

    @property
    def name(self) -> str:
        return self.schema.name

    def context(self) -> tuple[str, ...]:
        kind = "durative action" if self.durative else "action"
        return (f"{kind} '{self.name}'",)


def prepare_schema(index: int, schema: M.Schema, ctx: _Context) -> _Schema:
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
    pset = set(params)
    join: list[tuple[M.Atom, bool]] = []
    residual: dict[str, M.Formula] = {}
    for when, f in conditions.items():
        rest = []
        for c in conjuncts(f):
            atom, positive = (c, True) if isinstance(c, M.Atom) else (
                (c.arg, False) if isinstance(c, M.Not) and isinstance(c.arg, M.Atom)
                else (None, True))
            if (atom is not None and (atom.predicate == "=" or
                                      atom.predicate not in ctx.fluent_preds)
                    and all(isinstance(t, M.Constant) or t.name in pset
                            for t in atom.args)):
                join.append((atom, positive))
            else:
                rest.append(c)
        residual[when] = M.And(tuple(rest))
    effects = tuple(_prepare_effect(e, schema.name) for e in schema.effects)
    pos_of = {p: i for i, p in enumerate(params)}
    fast_conditions: dict | None = {}
    for when, f in residual.items():
        compiled = _compile_conjunction(f, pos_of, ctx)
        if compiled is None:
            fast_conditions = None
            break
        fast_conditions[when] = compiled
    durations = tuple((object(), dc, _memo_key(_num_vars(dc.value, set()), pos_of))
                      for dc in duration)
    return _Schema(index, schema, durative, params, conditions, residual, join, effects,
                   duration, fast_conditions, _compile_effects(effects, pos_of),
                   durations=durations)


def _spec(args, pos_of) -> tuple | None:
    """Argument template: a parameter's position (int) or a constant (str)."""
    out = []
    for t in args:
        if isinstance(t, M.Variable):
            if t.name not in pos_of:
                return None
            out.append(pos_of[t.name])
        else:
            out.append(t.name)
    return tuple(out)


def _filler(spec: tuple):
    """``args -> ground arguments`` of an argument template, compiled once."""
    if all(x.__class__ is int for x in spec):
        if not spec:
            return lambda args: ()
        if len(spec) == 1:
            i = spec[0]
            return lambda args: (args[i],)
        return operator.itemgetter(*spec)
    return lambda args: tuple([args[x] if x.__class__ is int else x for x in spec])


def _num_vars(expr, out: set[str]) -> set[str]:
    """The variable names of a numeric expression (or comparison)."""
    if isinstance(expr, M.FluentRef):
        out.update(t.name for t in expr.args if isinstance(t, M.Variable))
    elif isinstance(expr, (M.BinaryOp, M.Comparison)):
        _num_vars(expr.lhs, out)
        _num_vars(expr.rhs, out)
    elif isinstance(expr, M.Negate):
        _num_vars(expr.arg, out)
    return out


def _memo_key(names: set[str], pos_of: dict[str, int]) -> tuple[int, ...] | None:
    """The parameter positions a numeric part depends on, or None when it
    uses a variable that is not a parameter (grounding it names the error)."""
    if any(n not in pos_of for n in names):
        return None
    return tuple(sorted(pos_of[n] for n in names))


def _compile_conjunction(f: M.Formula, pos_of: dict[str, int], ctx: _Context):
    """A conjunction of fluent literals and comparisons over the parameters as
    templates ``(literals, comparisons)``, or None when it needs the general
    instantiation (quantifiers, disjunctions, static or equality literals).

    A comparison is kept with the parameter positions it depends on, so that
    its grounding is computed once per distinct value of those (memo)."""
    lits = []
    comps = []
    for c in conjuncts(f):
        if isinstance(c, M.Comparison):
            comps.append((object(), c, _memo_key(_num_vars(c, set()), pos_of)))
            continue
        positive = isinstance(c, M.Atom)
        atom = c if positive else (c.arg if isinstance(c, M.Not) else None)
        if not isinstance(atom, M.Atom) or atom.predicate not in ctx.fluent_preds:
            return None
        spec = _spec(atom.args, pos_of)
        if spec is None:
            return None
        lits.append((atom.predicate, _filler(spec), positive))
    return tuple(lits), tuple(comps)


def _compile_effects(effects, pos_of: dict[str, int]):
    """Plain (unconditional, unquantified) effects as templates per timing, or
    None when some effect needs the general grounding."""
    out: dict[str, tuple[list, list, list]] = {"start": ([], [], []), "end": ([], [], [])}
    stack = [("start", e) for e in reversed(effects)]
    while stack:
        timing, e = stack.pop()
        if isinstance(e, M.TimedEffect):
            stack.append((e.when, e.effect))
        elif isinstance(e, (M.AddEffect, M.DeleteEffect)):
            spec = _spec(e.atom.args, pos_of)
            if spec is None:
                return None
            out[timing][0 if isinstance(e, M.AddEffect) else 1].append(
                (e.atom.predicate, _filler(spec)))
        elif isinstance(e, M.NumericEffect):
            names = _num_vars(e.fluent, set())
            _num_vars(e.value, names)
            out[timing][2].append((object(), e, _memo_key(names, pos_of)))
        else:
            return None
    return out


def _memo(memo: dict, tag: object, positions: tuple[int, ...] | None, args, make):
    """``make()``, remembered per ``tag`` and the values of ``args`` at ``positions``."""
    if positions is None:
        return make()
    key = (tag, tuple([args[i] for i in positions]))
    try:
        return memo[key]
    except KeyError:
        value = memo[key] = make()
        return value


_ALWAYS = [EMPTY]


def _fast_conj(compiled, args, binding, ctx: _Context, memo: dict) -> list[Conj]:
    lits, comps = compiled
    if not lits and not comps:
        return _ALWAYS
    pos = []
    neg = []
    for pred, fill, positive in lits:
        (pos if positive else neg).append((pred, fill(args)))
    num = []
    for tag, c, positions in comps:
        g = _memo(memo, tag, positions, args, lambda: instantiate(c, binding(), ctx))
        if g == FALSE:
            return []
        if g != TRUE:
            num.append(g[1])
    pos_s = frozenset(pos)
    neg_s = frozenset(neg)
    if not pos_s.isdisjoint(neg_s):
        return []
    if not pos and not neg and not num:
        return [EMPTY]
    return [Conj(pos_s, neg_s, tuple(dict.fromkeys(num)))]


def _ground_numeric_effect(e: M.NumericEffect, binding: dict[str, str], ctx: _Context):
    resolve = _resolver(binding)
    key = (e.fluent.function, tuple(resolve(t) for t in e.fluent.args))
    value = linearize(e.value, resolve, ctx.static_value)
    return (key, e.op, value, f"({e.op} {_fact_text(key)} {value.text})")


_NO_EFFECT = _Eff()  # shared: never changed after grounding


def _fast_effect(compiled, args, binding, ctx: _Context, memo: dict) -> _Eff:
    adds, dels, nums = compiled
    if not adds and not dels and not nums:
        return _NO_EFFECT
    eff = _Eff()
    for pred, fill in adds:
        eff.add[(pred, fill(args))] = None
    for pred, fill in dels:
        eff.delete[(pred, fill(args))] = None
    for tag, e, positions in nums:
        eff.numeric.append(_memo(memo, tag, positions, args,
                                 lambda: _ground_numeric_effect(e, binding(), ctx)))
    return eff


def _static_domains(s: _Schema, ctx: _Context, limits: GroundingLimits):
    """Each parameter's values and the static literals left to check, or None
    when a ground static literal of ``s`` is false (it can never apply).

    Values for each parameter come from its type, filtered by the unary static
    literals and by the positive static literals it occurs in (a semi-join);
    the literals over two or more parameters are returned as checks.  Raises
    when the number of bindings these allow (an upper bound, estimated from a
    join's fan-out) exceeds the limit, before anything is enumerated.
    """
    params = s.params
    n = len(params)
    pos_of = {p: i for i, p in enumerate(params)}
    domains = [list(ctx.objects.of_types(p.types)) for p in s.schema.parameters]
    checks: list[tuple[str, tuple, bool]] = []
    gens: list = [None] * n

    def spec(atom):
        return tuple(("v", pos_of[t.name]) if isinstance(t, M.Variable) else ("c", t.name)
                     for t in atom.args)

    for atom, positive in s.join:
        sp = spec(atom)
        var_pos = sorted({i for k, i in sp if k == "v"})
        if not var_pos:                         # ground literal: decide once
            args = tuple(x for _, x in sp)
            if atom.predicate == "=":
                value = len(args) == 2 and args[0] == args[1]
            else:
                value = (atom.predicate, args) in ctx.static_true
            if value != positive:
                return None
            continue
        if atom.predicate != "=" and positive:
            # semi-join: each variable's values must occur at its positions
            for j, (k, i) in enumerate(sp):
                if k == "v":
                    seen = {args[j] for p, args in ctx.static_true
                            if p == atom.predicate and len(args) == len(sp)}
                    domains[i] = [v for v in domains[i] if v in seen]
        depth = var_pos[-1]
        if len(var_pos) == 1 and atom.predicate != "=":
            args_fixed = [x for _, x in sp]
            keep = []
            for v in domains[depth]:
                args = tuple(v if k == "v" else x for (k, _), x in zip(sp, args_fixed))
                if ((atom.predicate, args) in ctx.static_true) == positive:
                    keep.append(v)
            domains[depth] = keep
            continue
        checks.append((atom.predicate, sp, positive))
        if positive and gens[depth] is None and atom.predicate != "=":
            free = next(j for j, (k, i) in enumerate(sp) if k == "v" and i == depth)
            bound = tuple(j for j, (k, i) in enumerate(sp) if not (k == "v" and i == depth))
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


def _start_add_predicates(effects, timing: str = "start") -> set[str]:
    """Predicates that an effect of the schema may add at its start."""
    out: set[str] = set()
    for e in effects:
        if isinstance(e, M.AddEffect):
            if timing == "start":
                out.add(e.atom.predicate)
        elif isinstance(e, (M.ConditionalEffect, M.ForallEffect)):
            out |= _start_add_predicates(e.effects, timing)
        elif isinstance(e, M.TimedEffect):
            out |= _start_add_predicates((e.effect,), e.when)
    return out


def _rule(s: _Schema, ctx: _Context, limits: GroundingLimits) -> Rule | None:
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
    self_added = _start_add_predicates(s.effects) if s.durative else set()
    atoms: list[tuple[str, tuple]] = []
    for when in ("start", "all", "end"):
        for c in conjuncts(s.conditions[when]):
            if not isinstance(c, M.Atom) or c.predicate == "=":
                continue
            dynamic = c.predicate in ctx.fluent_preds
            if when != "start" and dynamic and c.predicate in self_added:
                continue
            sp = _spec(c.args, pos_of)
            if sp is not None and (c.predicate, sp) not in atoms:
                atoms.append((c.predicate, sp))
    covered = {x for _, sp in atoms for x in sp if x.__class__ is int}
    # negative static literals and (in)equalities; positive ones are body atoms
    tests = [(pred, tuple(x if k == "v" else x for k, x in sp),
              tuple(k == "v" for k, _ in sp), positive)
             for pred, sp, positive in checks if pred == "=" or not positive]
    static_true = ctx.static_true

    def accept(args: tuple[str, ...]) -> bool:
        for pred, sp, is_var, positive in tests:
            vals = tuple([args[x] if v else x for x, v in zip(sp, is_var)])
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


@dataclass
class _Cand:
    """One candidate ground action (one variant) before numbering."""

    schema: int
    name: str
    args: tuple[str, ...]
    start: Conj
    overall: Conj
    end: Conj
    start_effect: _Eff
    end_effect: _Eff
    duration: tuple  # ((op, Lin), ...)


def ground_binding(s: _Schema, args: tuple[str, ...], ctx: _Context,
                   limits: GroundingLimits) -> list[_Cand]:
    """The candidate ground actions (variants) of one binding of ``s``.

    The binding must satisfy the schema's static join literals (they are not
    checked again here).  Raises :class:`DNFTooLarge` for a condition whose
    DNF is too large; the caller names the schema.
    """
    dlimit = limits.max_dnf_terms
    memo = s.memo
    full: list[dict[str, str]] = []

    def binding() -> dict[str, str]:
        if not full:
            full.append(dict(zip(s.params, args)))
        return full[0]

    fast_conditions, fast_effects = s.fast_conditions, s.fast_effects
    alts = []
    for when in ("start", "all", "end"):
        if fast_conditions is not None:
            d = _fast_conj(fast_conditions[when], args, binding, ctx, memo)
        else:
            g = instantiate(s.residual[when], binding(), ctx)
            d = dnf(g, dlimit) if g != TRUE else [EMPTY]
        if not d:
            return []
        alts.append(d)
    if fast_effects is not None:
        start_eff = _fast_effect(fast_effects["start"], args, binding, ctx, memo)
        end_eff = _fast_effect(fast_effects["end"], args, binding, ctx, memo)
    else:
        leaves: dict[str, list] = {"start": [], "end": []}
        _ground_effects(s.effects, binding(), ctx, "start", (), leaves, dlimit)
        start_eff = _collect(leaves["start"], dlimit)
        end_eff = _collect(leaves["end"], dlimit)
    duration = tuple(
        _memo(memo, tag, positions, args,
              lambda: (dc.op, linearize(dc.value, _resolver(binding()), ctx.static_value)))
        for tag, dc, positions in s.durations)
    if len(alts[0]) == len(alts[1]) == len(alts[2]) == 1:
        return [_Cand(s.index, s.name, args, alts[0][0], alts[1][0], alts[2][0], start_eff,
                      end_eff, duration)]
    return [_Cand(s.index, s.name, args, a, b, c, start_eff, end_eff, duration)
            for a, b, c in itertools.product(*alts)]


def _relaxed_pre(c: _Cand) -> list[Key]:
    """The facts that must be reached before ``c`` can fire, sorted.

    Deletes, negative and numeric conditions are ignored (an
    over-approximation); the over-all and at-end conditions an action
    achieves itself at its start are not required before it starts.
    """
    pre = set(c.start.pos)
    if c.overall.pos or c.end.pos:
        pre |= (c.overall.pos | c.end.pos) - set(c.start_effect.add)
    return sorted(pre)


def _ground_reachable(schemas: list[_Schema], ctx: _Context,
                      limits: GroundingLimits) -> tuple[list[_Cand], set[Key]]:
    """The candidates that can fire and the facts that can hold (relaxed).

    Grounding is driven by reachability (see :mod:`fixpoint`): a binding is
    built only once its positive precondition facts are all reached.
    """
    rules = [_rule(s, ctx, limits) for s in schemas]
    built = [0] * len(schemas)
    total = [0]

    def produce(si: int, args: tuple[str, ...]) -> list:
        s = schemas[si]
        try:
            cands = ground_binding(s, args, ctx, limits)
        except DNFTooLarge as exc:
            raise GroundingError(
                f"the condition of schema '{s.name}' expands into at least {exc.size:,} "
                f"disjuncts, more than the limit of {limits.max_dnf_terms:,}",
                span=s.schema.span, context=s.context(),
                hint="raise GroundingLimits.max_dnf_terms or simplify the disjunction"
            ) from None
        except GroundingError as exc:
            if not exc.context:
                exc.context = s.context()
            raise
        built[si] += len(cands)
        total[0] += len(cands)
        if total[0] > limits.max_actions:
            # the schema with the most candidates so far (first in domain order)
            worst = schemas[max(range(len(schemas)), key=lambda i: (built[i], -i))]
            raise GroundingError(
                f"grounding makes more than {limits.max_actions:,} actions, "
                f"{built[worst.index]:,} of them from schema '{worst.name}' "
                f"(limit max_actions={limits.max_actions:,})",
                span=worst.schema.span, context=worst.context(),
                hint="raise GroundingLimits.max_actions")
        return [(c, _relaxed_pre(c), list(c.start_effect.adds_all())
                 + list(c.end_effect.adds_all())) for c in cands]

    cands, fired, reached = relaxed_fixpoint(
        rules, sorted(ctx.static_true),
        ctx.init_facts, produce)
    return [c for c, f in zip(cands, fired) if f], reached


# ================================================================ numbering
class _Numbering:
    """Converts key-based records to index arrays of the task."""

    def __init__(self, facts: list[Key], fluents: list[Key], reached: set[Key]):
        self.fact_id = {k: i for i, k in enumerate(facts)}
        self.fluent_id = {k: i for i, k in enumerate(fluents)}
        self.reached = reached
        self._lin_cache: dict[Lin, T.LinearExpr] = {}
        self._ids_cache: dict[tuple[int, ...], np.ndarray] = {}
        self._num_cache: dict = {}   # equal numeric parts share one (immutable) object

    def ids(self, keys) -> np.ndarray:
        """Sorted fact indices as a read-only int32 array (equal sets share one)."""
        if not keys:
            return T._EMPTY_I
        t = tuple(sorted(map(self.fact_id.__getitem__, keys)))
        arr = self._ids_cache.get(t)
        if arr is None:
            arr = self._ids_cache[t] = T._ro(np.array(t, dtype=np.int32))
        return arr

    def lin(self, lin: Lin) -> T.LinearExpr:
        cached = self._lin_cache.get(lin)
        if cached is None:
            cached = self._lin_cache[lin] = self._make_lin(lin)
        return cached

    def _make_lin(self, lin: Lin) -> T.LinearExpr:
        if not lin.terms:
            return T.LinearExpr(const=lin.const)
        index = []
        for k, _ in lin.terms:
            if k == DURATION_KEY:
                index.append(T.DURATION)
            elif k == TOTAL_TIME_KEY:
                index.append(T.TOTAL_TIME)
            else:
                index.append(self.fluent_id[k])
        return T.LinearExpr(T._ro(np.array(index, dtype=np.int32)),
                            T._ro(np.array([c for _, c in lin.terms], dtype=np.float64)),
                            lin.const)

    def condition(self, c: Conj, fold_neg: bool = True) -> T.Condition:
        if c is EMPTY:
            return _EMPTY_COND
        if not c.neg:
            neg = ()
        else:
            neg = [k for k in c.neg if k in self.reached] if fold_neg else list(c.neg)
        if not c.pos and not neg and not c.num:
            return _EMPTY_COND
        return T.Condition(self.ids(c.pos), self.ids(neg),
                           tuple(map(self._numeric_condition, c.num)) if c.num else ())

    def _numeric_condition(self, n: NumCond) -> T.NumericCondition:
        cached = self._num_cache.get(n)
        if cached is None:
            cached = self._num_cache[n] = T.NumericCondition(self.lin(n.lin), n.op, n.text)
        return cached

    def _numeric_effect(self, payload: tuple) -> T.NumericEffect:
        cached = self._num_cache.get(payload)
        if cached is None:
            key, op, value, text = payload
            cached = self._num_cache[payload] = T.NumericEffect(
                self.fluent_id[key], op, self.lin(value), text)
        return cached

    def effect(self, e: _Eff, top: bool = True) -> T.Effect:
        if e is _NO_EFFECT:
            return _EMPTY_EFFECT
        numeric = tuple(map(self._numeric_effect, e.numeric)) if e.numeric else ()
        conditional = []
        if top and e.conditional:
            for alts, sub in e.conditional.items():
                kept = tuple(self.condition(a) for a in alts
                             if all(k in self.reached for k in a.pos))
                if not kept:
                    continue
                inner = self.effect(sub, top=False)
                if inner.is_empty():
                    continue
                conditional.append(T.ConditionalEffect(kept, inner))
        reached = self.reached
        delete = [k for k in e.delete if k in reached] if e.delete else ()
        if not e.add and not delete and not numeric and not conditional:
            return _EMPTY_EFFECT
        return T.Effect(self.ids(e.add), self.ids(delete), numeric, tuple(conditional))


_EMPTY_COND = T.Condition()
_EMPTY_EFFECT = T.Effect()


def _lin_keys(lin: Lin):
    return (k for k in lin.keys() if k not in (DURATION_KEY, TOTAL_TIME_KEY))


def _cand_fluents(c: _Cand):
    for conj in (c.start, c.overall, c.end):
        for n in conj.num:
            yield from _lin_keys(n.lin)
    for eff in (c.start_effect, c.end_effect):
        for sub in (eff, *eff.conditional.values()):
            for key, _, value, _ in sub.numeric:
                yield key
                yield from _lin_keys(value)
        for alts in eff.conditional:
            for a in alts:
                for n in a.num:
                    yield from _lin_keys(n.lin)
    for _, lin in c.duration:
        yield from _lin_keys(lin)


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
    all of them again and again as they accumulate (on depots instance 1,
    52,540 actions, it was more than half of the time).  Reference counting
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
    ctx = build_context(domain, problem)
    schemas = [prepare_schema(i, s, ctx) for i, s in enumerate(domain.actions)]
    kept, reached = _ground_reachable(schemas, ctx, limits)
    kept.sort(key=lambda c: (c.name, c.args))  # stable: variants keep their order

    # the goal, with its facts kept even when unreachable
    try:
        goal_alts = dnf(instantiate(nnf(problem.goal), {}, ctx), limits.max_dnf_terms)
    except DNFTooLarge as exc:
        raise GroundingError(f"the goal expands into at least {exc.size:,} disjuncts, more than "
                             f"the limit of {limits.max_dnf_terms:,}",
                             span=problem.goal.span) from None
    fact_set = set(reached)
    for a in goal_alts:
        fact_set.update(a.pos)
        fact_set.update(a.neg)
    facts = sorted(fact_set)
    if len(facts) > limits.max_facts:
        counts: dict[str, int] = {}
        for p, _ in facts:
            counts[p] = counts.get(p, 0) + 1
        worst = max(sorted(counts), key=lambda p: counts[p])
        raise GroundingError(
            f"grounding produces {len(facts):,} facts, more than the limit of "
            f"{limits.max_facts:,} (predicate '{worst}' has {counts[worst]:,})",
            hint="raise GroundingLimits.max_facts")

    metric_lin = None
    if problem.metric is not None:
        metric_lin = linearize(problem.metric.expr, _resolver({}), ctx.static_value)
    fluent_set: set[Key] = set(ctx.fluent_init)
    for c in kept:
        fluent_set.update(_cand_fluents(c))
    for a in goal_alts:
        for n in a.num:
            fluent_set.update(_lin_keys(n.lin))
    if metric_lin is not None:
        fluent_set.update(_lin_keys(metric_lin))
    fluents = sorted(fluent_set)

    num = _Numbering(facts, fluents, reached)
    actions = []
    for c in kept:
        actions.append(T.GroundAction(
            name=c.name, args=c.args, schema=c.schema, durative=schemas[c.schema].durative,
            start=num.condition(c.start), overall=num.condition(c.overall),
            end=num.condition(c.end), start_effect=num.effect(c.start_effect),
            end_effect=num.effect(c.end_effect),
            duration=tuple(T.DurationConstraint(op, num.lin(lin)) for op, lin in c.duration)
            if c.duration else ()))

    init = np.zeros(len(facts), dtype=bool)
    for k in ctx.init_facts:
        init[num.fact_id[k]] = True
    init_values = np.array([ctx.fluent_init.get(k, math.nan) for k in fluents],
                           dtype=np.float64)
    metric = None
    if metric_lin is not None:
        metric = T.Metric(problem.metric.sense, num.lin(metric_lin),
                          f"({problem.metric.sense} {metric_lin.text})")
    return T.GroundTask(
        domain_name=domain.name,
        problem_name=problem.name,
        facts=tuple(facts),
        fluents=tuple(fluents),
        init=T._ro(init),
        init_values=T._ro(init_values),
        goal=tuple(num.condition(a, fold_neg=False) for a in goal_alts),
        actions=tuple(actions),
        objects=ctx.objects.objects,
        schemas=tuple(s.name for s in domain.actions),
        schema_parameters=tuple(tuple((p.name, p.types) for p in s.parameters)
                                for s in domain.actions),
        metric=metric,
        durative=any(isinstance(s, M.DurativeAction) for s in domain.actions),
        static_facts=tuple(sorted(_fact_text(k) for k in ctx.static_true)),
    )
