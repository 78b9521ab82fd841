"""Instantiation: a schema's formulas and effects compiled once into templates.

A template is a function of the *values*: a tuple holding the binding of the
schema's parameters, in their order, followed by the values of the enclosing
quantified variables.  Compiling once per schema means the per-binding work
is only the part that depends on the values:

* an atom's arguments are an *argument template* (per argument a position in
  the values, ``int``, or a constant, ``str``), filled by ``itemgetter``;
* static atoms, equality and constant comparisons are decided on the spot
  (``:init`` is known), a fluent atom becomes a :class:`Lit`;
* a numeric part is computed once per distinct value of the positions it
  reads (a memo), which is all it depends on;
* a quantifier (in a condition or an effect) whose body is decided by one
  static atom over the quantified variable, such as airport's
  ``(forall (?s - segment) (when (is-blocked ?s ?t ?s2 ?d2) ...))``, runs
  over the values that make the atom true (an index of ``:init``), not over
  the whole type: every other value gives nothing (``TRUE`` in a ``forall``,
  ``FALSE`` in an ``exists``, a condition that never holds in an effect), so
  the result is the same.

:func:`instantiate` compiles and applies in one call, for the goal and for
explanations.
"""

from __future__ import annotations

import itertools
import operator
from typing import Callable

from planner.errors import GroundingError
from planner.grounding.context import Context, fact_text
from planner.grounding.linear import difference, linearize
from planner.grounding.normalize import (EMPTY, FALSE, TRUE, Conj, GroundFormula, Lit,
                                         NumCond, StaticLit, conjuncts, dnf, g_and, g_or)
from planner.grounding.semantics import compare
from planner.pddl import model as M

Values = tuple[str, ...]
Template = Callable[[Values], GroundFormula]
Positions = dict[str, int]   # variable name -> position in the values


# ======================================================== argument templates
def arg_template(terms, pos_of: Positions) -> tuple | None:
    """Per term its position in the values (int) or a constant's name (str);
    None when a variable is not bound by ``pos_of``."""
    out = []
    for t in terms:
        if isinstance(t, M.Variable):
            if t.name not in pos_of:
                return None
            out.append(pos_of[t.name])
        else:
            out.append(t.name)
    return tuple(out)


def filler(spec: tuple) -> Callable[[Values], tuple[str, ...]]:
    """``values -> ground arguments`` of an argument template."""
    if all(x.__class__ is int for x in spec):
        if not spec:
            return lambda values: ()
        if len(spec) == 1:
            i = spec[0]
            return lambda values: (values[i],)
        return operator.itemgetter(*spec)
    return lambda values: tuple([values[x] if x.__class__ is int else x for x in spec])


def unbound_error(terms, pos_of: Positions) -> GroundingError:
    t = next(t for t in terms if isinstance(t, M.Variable) and t.name not in pos_of)
    return GroundingError(f"variable {t.name} is not bound here "
                          "(not a parameter or quantified variable)", span=t.span)


def raising(error: GroundingError) -> Callable:
    """A template for a term that cannot be grounded: it raises when used."""
    def fail(*_):
        raise error
    return fail


def resolver(pos_of: Positions, values: Values) -> Callable[[object], str]:
    """``term -> object name`` under ``values`` (for :func:`linearize`)."""
    def resolve(term) -> str:
        if isinstance(term, M.Variable):
            i = pos_of.get(term.name)
            if i is None:
                raise unbound_error((term,), pos_of)
            return values[i]
        return term.name
    return resolve


def num_vars(expr, out: set[str]) -> set[str]:
    """The variable names of a numeric expression (or comparison)."""
    if isinstance(expr, M.FluentRef):
        out.update(t.name for t in expr.args if isinstance(t, M.Variable))
    elif isinstance(expr, (M.BinaryOp, M.Comparison)):
        num_vars(expr.lhs, out)
        num_vars(expr.rhs, out)
    elif isinstance(expr, M.Negate):
        num_vars(expr.arg, out)
    return out


def memoized(names: set[str], pos_of: Positions, make: Callable[[Values], object]):
    """``make``, remembered per value of the positions of ``names`` (the only
    ones it reads); ``make`` itself when a name is not bound (it raises)."""
    if any(n not in pos_of for n in names):
        return make
    positions = tuple(sorted(pos_of[n] for n in names))
    memo: dict = {}
    # the key: the values at positions (a bare value for one position)
    key_of = operator.itemgetter(*positions) if positions else (lambda values: ())

    def cached(values: Values):
        key = key_of(values)
        try:
            return memo[key]
        except KeyError:
            value = memo[key] = make(values)
            return value
    cached.positions = positions   # what it reads: the bulk form evaluates it once per value
    return cached


# ================================================================= formulas
def compile_formula(f: M.Formula, pos_of: Positions, ctx: Context,
                    keep_static: bool = False) -> Template:
    """The template of NNF formula ``f``; ``pos_of`` gives the positions of its
    free variables in the values.

    Static atoms, equality and constant comparisons are evaluated (or, with
    ``keep_static``, kept as :class:`StaticLit` for explanations).
    """
    if isinstance(f, M.Atom) or (isinstance(f, M.Not) and isinstance(f.arg, M.Atom)):
        return _compile_literal(f, pos_of, ctx, keep_static)
    if isinstance(f, (M.And, M.Or)):
        parts = tuple(compile_formula(p, pos_of, ctx, keep_static) for p in f.parts)
        return _junction(parts, isinstance(f, M.And))
    if isinstance(f, (M.Exists, M.Forall)):
        return _compile_quantifier(f, pos_of, ctx, keep_static)
    if isinstance(f, M.Comparison):
        return _compile_comparison(f, pos_of, ctx, keep_static)
    raise GroundingError(f"unsupported formula {type(f).__name__}",
                         span=getattr(f, "span", None))


def _compile_literal(f, pos_of: Positions, ctx: Context, keep_static: bool) -> Template:
    positive = isinstance(f, M.Atom)
    atom = f if positive else f.arg
    pred = atom.predicate
    spec = arg_template(atom.args, pos_of)
    if spec is None:
        return raising(unbound_error(atom.args, pos_of))
    fill = filler(spec)
    if pred in ctx.fluent_preds:
        intern = ctx.keys.setdefault

        def fluent(values: Values) -> Lit:
            k = (pred, fill(values))
            return Lit(intern(k, k), positive)
        return fluent
    static_true = ctx.static_true

    def value(args: tuple[str, ...]) -> bool:
        if pred == "=":
            return len(args) == 2 and args[0] == args[1]
        return (pred, args) in static_true

    if keep_static:
        def kept(values: Values) -> StaticLit:
            args = fill(values)
            text = fact_text((pred, args))
            return StaticLit(text if positive else f"(not {text})", positive, value(args))
        return kept
    return lambda values: TRUE if value(fill(values)) == positive else FALSE


def _junction(parts: tuple[Template, ...], conjunction: bool) -> Template:
    """``and`` (or ``or``) of the parts, stopping at the first FALSE (TRUE)."""
    stop, combine = (FALSE, g_and) if conjunction else (TRUE, g_or)

    def junction(values: Values) -> GroundFormula:
        out = []
        for part in parts:
            g = part(values)
            if g is stop:
                return stop
            out.append(g)
        return combine(out)
    return junction


def _compile_quantifier(f, pos_of: Positions, ctx: Context, keep_static: bool) -> Template:
    inner = with_variables(pos_of, f.variables)
    body = compile_formula(f.body, inner, ctx, keep_static)
    forall = isinstance(f, M.Forall)
    # the static atom that decides the body: false makes a forall's body TRUE
    # (a negative disjunct), an exists' body FALSE (a positive conjunct)
    decisive = None
    if not keep_static:
        if forall:
            decisive = [p.arg for p in _disjuncts(f.body)
                        if isinstance(p, M.Not) and isinstance(p.arg, M.Atom)]
        else:
            decisive = [p for p in conjuncts(f.body) if isinstance(p, M.Atom)]
    values_of = quantified_values(f.variables, decisive or (), pos_of, inner, ctx)
    return _junction_over(body, values_of, forall)


def _junction_over(body: Template, values_of, conjunction: bool) -> Template:
    stop, combine = (FALSE, g_and) if conjunction else (TRUE, g_or)

    def quantifier(values: Values) -> GroundFormula:
        out = []
        for extra in values_of(values):
            g = body(values + extra)
            if g is stop:
                return stop
            out.append(g)
        return combine(out)
    return quantifier


def _disjuncts(f: M.Formula) -> list[M.Formula]:
    if isinstance(f, M.Or):
        return [q for p in f.parts for q in _disjuncts(p)]
    return [f]


def with_variables(pos_of: Positions, variables) -> Positions:
    """``pos_of`` with the quantified ``variables`` at the next positions."""
    base = max(pos_of.values(), default=-1) + 1   # the length of the values
    out = dict(pos_of)
    for i, v in enumerate(variables):
        out[v.name] = base + i
    return out


def quantified_values(variables, decisive, pos_of: Positions, inner: Positions,
                       ctx: Context) -> Callable[[Values], object]:
    """``values -> the tuples of quantified values to visit``, in type order.

    With one variable and a static atom in ``decisive`` that holds it once,
    beside bound terms only, the visit is limited to the values that make
    the atom true (looked up in an index of ``:init``, kept in type order).
    """
    domains = [ctx.objects.of_types(v.types) for v in variables]
    if len(variables) == 1:
        position = inner[variables[0].name]
        for atom in decisive:
            if atom.predicate == "=" or atom.predicate in ctx.fluent_preds:
                continue
            spec = arg_template(atom.args, inner)
            if spec is None or spec.count(position) != 1:
                continue
            free = spec.index(position)
            bound = tuple(j for j in range(len(spec)) if j != free)
            index = ctx.static_index(atom.predicate, free, bound)
            rank = {v: i for i, v in enumerate(domains[0])}
            table = {k: tuple((v,) for v in sorted((v for v in vs if v in rank),
                                                   key=rank.__getitem__))
                     for k, vs in index.items()}
            key_of = filler(tuple(spec[j] for j in bound))
            return lambda values: table.get(key_of(values), ())
    if len(domains) == 1:
        single = tuple((v,) for v in domains[0])
        return lambda values: single
    return lambda values: itertools.product(*domains)


def _compile_comparison(f: M.Comparison, pos_of: Positions, ctx: Context,
                        keep_static: bool) -> Template:
    def make(values: Values) -> GroundFormula:
        resolve = resolver(pos_of, values)
        a = linearize(f.lhs, resolve, ctx.static_value)
        b = linearize(f.rhs, resolve, ctx.static_value)
        text = f"({f.op} {a.text} {b.text})"
        lin = difference(a, b)
        if lin.is_constant():
            value = compare(lin.const, f.op)
            if keep_static:
                return StaticLit(text, True, value)
            return TRUE if value else FALSE
        n = NumCond(f.op, lin, text)
        return intern(n, n)
    intern = ctx.numconds.setdefault
    return memoized(num_vars(f, set()), pos_of, make)


def instantiate(f: M.Formula, binding: dict[str, str], ctx: Context,
                keep_static: bool = False) -> GroundFormula:
    """The ground formula of NNF formula ``f`` under ``binding`` (compiled and
    applied once; see :func:`compile_formula`)."""
    pos_of = {name: i for i, name in enumerate(binding)}
    return compile_formula(f, pos_of, ctx, keep_static)(tuple(binding.values()))


def compile_condition(f: M.Formula, pos_of: Positions, ctx: Context,
                      limit: int) -> Callable[[Values], list[Conj]]:
    """``values -> the DNF of f`` (one conjunction per action variant).

    A conjunction of fluent literals, the most common condition by far, is
    compiled further into a :class:`PlainCondition`.
    """
    if isinstance(f, M.And) and not f.parts:
        return PlainCondition((), ctx)
    lits = _fluent_literals(conjuncts(f), pos_of, ctx)
    if lits is None:
        template = compile_formula(f, pos_of, ctx)
        return lambda values: dnf(template(values), limit)
    return PlainCondition(lits, ctx)


class PlainCondition:
    """A conjunction of fluent literals, compiled: ``values -> [Conj]``, its
    one conjunction built directly from the argument templates, as
    :func:`dnf` would build it from the literals (none when a fact is both
    required and excluded).  ``pos`` and ``neg`` hold the literals as
    ``(predicate, argument template)``: the bulk form (:mod:`bulk`) applies
    the same templates to arrays of bindings."""

    __slots__ = ("pos", "neg", "_pos", "_neg", "_intern")

    def __init__(self, lits, ctx: Context) -> None:
        self.pos = tuple((pred, spec) for pred, spec, positive in lits if positive)
        self.neg = tuple((pred, spec) for pred, spec, positive in lits if not positive)
        self._pos = tuple((pred, filler(spec)) for pred, spec in self.pos)
        self._neg = tuple((pred, filler(spec)) for pred, spec in self.neg)
        self._intern = ctx.keys.setdefault

    def _keys(self, templates, values: Values) -> frozenset:
        intern = self._intern
        out = []
        for pred, fill in templates:
            k = (pred, fill(values))
            out.append(intern(k, k))
        return frozenset(out)

    def __call__(self, values: Values) -> list[Conj]:
        if not self.pos and not self.neg:
            return [EMPTY]
        p = self._keys(self._pos, values)
        if not self._neg:
            return [Conj(p)]
        n = self._keys(self._neg, values)
        return [Conj(p, n)] if p.isdisjoint(n) else []


def _fluent_literals(parts, pos_of: Positions, ctx: Context) -> list | None:
    """``(predicate, argument template, positive)`` per part when every part
    is a literal on a fluent predicate with its terms bound, else None."""
    out = []
    for c in parts:
        positive = isinstance(c, M.Atom)
        atom = c if positive else (c.arg if isinstance(c, M.Not) else None)
        if not isinstance(atom, M.Atom) or atom.predicate not in ctx.fluent_preds:
            return None
        spec = arg_template(atom.args, pos_of)
        if spec is None:
            return None
        out.append((atom.predicate, spec, positive))
    return out
