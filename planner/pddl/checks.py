"""Semantic checks of a lifted model: does every name resolve, and fit?

The grammar only knows the shape of PDDL; this pass knows its meaning.  It
reports, as :class:`~planner.errors.PDDLSemanticError` with the span of the
offending name, breadcrumbs such as ``("action 'stack'", "effect")`` and,
where a near miss exists, a hint ("did you mean 'clear'?"):

* types, predicates, functions, constants, objects that are used but not
  declared, and declarations made twice;
* wrong arity of predicates and functions;
* variables not bound by the action's parameters or a quantifier;
* objects and constants of the wrong type in atoms;
* a numeric effect on a predicate, a predicate used as a function and back;
* ``?duration`` outside a durative action;
* a problem for another domain (``:domain`` differs from the domain's name).

The loaders of :mod:`planner.pddl.parser` run it; code that builds models by
hand can call it too (spans are then ``None`` and messages still name the
thing).  The first fault found is raised: later faults are often
consequences of the first.
"""

from __future__ import annotations

import difflib
import re
from dataclasses import dataclass, replace
from typing import Iterable, Mapping

from planner.errors import PDDLSemanticError, SourceSpan
from planner.pddl import model as m

__all__ = ["check_domain", "check_problem"]


# ------------------------------------------------------------------ helpers
def _hint(name: str, candidates: Iterable[str]) -> str | None:
    close = difflib.get_close_matches(name, sorted(set(candidates)), n=1, cutoff=0.6)
    return f"did you mean '{close[0]}'?" if close else None


def _name_span(span: SourceSpan | None, name: str) -> SourceSpan | None:
    """The span of the first whole-word ``name`` inside ``span``, else ``span``.

    Nodes such as atoms span from their '(' to their ')'; an error about the
    predicate reads better with the caret under the predicate.
    """
    if span is None or span.text is None:
        return span
    lines = span.text.split("\n")
    if not 1 <= span.line <= len(lines):
        return span
    start = sum(len(x) + 1 for x in lines[:span.line - 1]) + span.column - 1
    end_line = span.end_line or span.line
    end_col = span.end_column or (span.column + 1)
    end = sum(len(x) + 1 for x in lines[:end_line - 1]) + end_col - 1
    pattern = re.compile(r"(?<![\w?\-:])" + re.escape(name) + r"(?![\w\-])", re.IGNORECASE)
    found = pattern.search(span.text, start, max(end, start))
    if found is None:
        return span
    pos = found.start()
    line = span.text.count("\n", 0, pos) + 1
    col = pos - (span.text.rfind("\n", 0, pos) + 1) + 1
    return replace(span, line=line, column=col, end_line=line, end_column=col + len(name))


def _type_span(span: SourceSpan | None, type_name: str) -> SourceSpan | None:
    """The span of the type named after a typed name (``?x - blok``)."""
    if span is None or span.text is None:
        return span
    after = replace(span, end_line=None, end_column=None)
    lines = span.text.count("\n") + 1
    found = _name_span(replace(after, end_line=lines, end_column=10**9), type_name)
    return found if found is not None and found.line - span.line <= 3 else span


def _error(message: str, span: SourceSpan | None, context: tuple[str, ...],
           hint: str | None = None, name: str | None = None) -> PDDLSemanticError:
    if name is not None:
        span = _name_span(span, name)
    return PDDLSemanticError(message, span, context, hint)


def _plural(n: int, word: str) -> str:
    return f"{n} {word}" + ("" if n == 1 else "s")


@dataclass(frozen=True)
class _Names:
    """What the formulas of one place may refer to."""

    types: Mapping[str, tuple[str, ...]]          # type -> parents
    predicates: Mapping[str, m.Predicate]
    functions: Mapping[str, m.Function]
    objects: Mapping[str, tuple[str, ...]]        # constants (and objects) -> types
    object_word: str                              # "constant" or "object"

    def ancestors(self, t: str) -> set[str]:
        seen = {t}
        todo = [t]
        while todo:
            for p in self.types.get(todo.pop(), ()):
                if p not in seen:
                    seen.add(p)
                    todo.append(p)
        seen.add(m.OBJECT)
        return seen

    def fits(self, have: tuple[str, ...], want: tuple[str, ...]) -> bool:
        """Can an object of type ``have`` stand where ``want`` is expected?"""
        return all(any(w in self.ancestors(h) for w in want) for h in have)


# ------------------------------------------------------------------- domain
def _check_types(domain: m.Domain) -> dict[str, tuple[str, ...]]:
    ctx = ("types",)
    parents: dict[str, tuple[str, ...]] = {}
    for decl in domain.types:
        if decl.name in parents and not (decl.name == m.OBJECT):
            raise _error(f"type '{decl.name}' declared twice", decl.span, ctx, name=decl.name)
        if decl.name == m.OBJECT:
            if decl.parents != (m.OBJECT,):
                raise _error("type 'object' is the root of every hierarchy and has no parent",
                             decl.span, ctx, name=decl.name)
            continue
        parents[decl.name] = decl.parents
    known = set(parents) | {m.OBJECT}
    for decl in domain.types:
        for p in decl.parents:
            if p not in known:
                raise _error(f"undefined type '{p}' (parent of '{decl.name}')",
                             _type_span(decl.span, p), ctx, _hint(p, known))
    for start in parents:  # cycles: a type that is its own ancestor
        todo, seen = list(parents[start]), set()
        while todo:
            t = todo.pop()
            if t == start:
                decl = next(d for d in domain.types if d.name == start)
                raise _error(f"type '{start}' is its own ancestor", decl.span, ctx,
                             name=start)
            if t not in seen:
                seen.add(t)
                todo.extend(parents.get(t, ()))
    return parents


def _check_typed_list(items: Iterable[m.TypedName], types: Mapping[str, tuple[str, ...]],
                      what: str, ctx: tuple[str, ...]) -> None:
    seen: set[str] = set()
    known = set(types) | {m.OBJECT}
    for item in items:
        if item.name in seen:
            raise _error(f"{what} '{item.name}' declared twice", item.span, ctx,
                         name=item.name)
        seen.add(item.name)
        for t in item.types:
            if t not in known:
                raise _error(f"undefined type '{t}' of {what} '{item.name}'",
                             _type_span(item.span, t), ctx, _hint(t, known))


def _declarations(domain: m.Domain, parents: Mapping[str, tuple[str, ...]]
                  ) -> tuple[dict[str, m.Predicate], dict[str, m.Function]]:
    preds: dict[str, m.Predicate] = {}
    for p in domain.predicates:
        ctx = (f"predicate '{p.name}'",)
        if p.name in preds:
            raise _error(f"predicate '{p.name}' declared twice", p.span, ("predicates",),
                         name=p.name)
        if p.name == "=":
            raise _error("'=' is built in and cannot be declared", p.span, ("predicates",))
        _check_typed_list(p.parameters, parents, "parameter", ctx)
        preds[p.name] = p
    funcs: dict[str, m.Function] = {}
    for f in domain.functions:
        ctx = (f"function '{f.name}'",)
        if f.name in funcs:
            raise _error(f"function '{f.name}' declared twice", f.span, ("functions",),
                         name=f.name)
        if f.name in preds:
            raise _error(f"'{f.name}' is declared both as a predicate and as a function",
                         f.span, ("functions",), name=f.name)
        _check_typed_list(f.parameters, parents, "parameter", ctx)
        funcs[f.name] = f
    return preds, funcs


class _Checker:
    """Walks formulas, expressions and effects of one scope of names."""

    def __init__(self, names: _Names, ctx: tuple[str, ...], durative: bool = False,
                 metric: bool = False) -> None:
        self.names = names
        self.ctx = ctx
        self.durative = durative
        self.metric = metric

    def at(self, *crumbs: str) -> "_Checker":
        return _Checker(self.names, self.ctx + crumbs, self.durative, self.metric)

    # ------------------------------------------------------------- terms
    def terms(self, args: tuple[m.Term, ...], scope: Mapping[str, tuple[str, ...]],
              want: tuple[tuple[str, ...], ...] | None, owner: str, span: SourceSpan | None
              ) -> None:
        for i, t in enumerate(args):
            if isinstance(t, m.Variable):
                if t.name not in scope:
                    raise _error(f"unbound variable '{t.name}'", t.span or span, self.ctx,
                                 _hint(t.name, scope) or
                                 "declare it in :parameters or a forall/exists",
                                 name=None if t.span else t.name)
            else:
                if t.name not in self.names.objects:
                    word = self.names.object_word
                    raise _error(f"undefined {word} '{t.name}'", t.span or span, self.ctx,
                                 _hint(t.name, self.names.objects),
                                 name=None if t.span else t.name)
                if want is not None:
                    have = self.names.objects[t.name]
                    if not self.names.fits(have, want[i]):
                        raise _error(
                            f"'{t.name}' of type '{' '.join(have)}' cannot be argument "
                            f"{i + 1} of '{owner}', which takes '{' '.join(want[i])}'",
                            t.span or span, self.ctx, name=None if t.span else t.name)

    def _arity(self, kind: str, name: str, params: tuple[m.TypedName, ...], n: int,
               span: SourceSpan | None) -> None:
        if len(params) != n:
            raise _error(f"{kind} '{name}' takes {_plural(len(params), 'argument')}, "
                         f"given {n}", span, self.ctx, name=name)

    # ---------------------------------------------------------- formulas
    def atom(self, a: m.Atom, scope: Mapping[str, tuple[str, ...]]) -> None:
        if a.predicate == "=":
            if len(a.args) != 2:
                raise _error(f"'=' takes 2 arguments, given {len(a.args)}", a.span, self.ctx)
            self.terms(a.args, scope, None, "=", a.span)
            return
        pred = self.names.predicates.get(a.predicate)
        if pred is None:
            if a.predicate in self.names.functions:
                raise _error(f"'{a.predicate}' is a function, not a predicate", a.span,
                             self.ctx, "compare it, e.g. (> (f ...) 0)", name=a.predicate)
            raise _error(f"undefined predicate '{a.predicate}'", a.span, self.ctx,
                         _hint(a.predicate, self.names.predicates), name=a.predicate)
        self._arity("predicate", a.predicate, pred.parameters, len(a.args), a.span)
        self.terms(a.args, scope, tuple(p.types for p in pred.parameters), a.predicate,
                   a.span)

    def formula(self, f: m.Formula, scope: Mapping[str, tuple[str, ...]]) -> None:
        if isinstance(f, m.Atom):
            self.atom(f, scope)
        elif isinstance(f, m.Not):
            self.formula(f.arg, scope)
        elif isinstance(f, (m.And, m.Or)):
            for p in f.parts:
                self.formula(p, scope)
        elif isinstance(f, m.Imply):
            self.formula(f.antecedent, scope)
            self.formula(f.consequent, scope)
        elif isinstance(f, (m.Exists, m.Forall)):
            self.formula(f.body, self.bind(f.variables, scope))
        elif isinstance(f, m.Comparison):
            self.expr(f.lhs, scope)
            self.expr(f.rhs, scope)
        else:  # a code-built model with something else in it
            raise _error(f"not a formula: {type(f).__name__}", getattr(f, "span", None),
                         self.ctx)

    def bind(self, variables: tuple[m.TypedName, ...], scope: Mapping[str, tuple[str, ...]]
             ) -> dict[str, tuple[str, ...]]:
        _check_typed_list(variables, self.names.types, "variable", self.ctx)
        inner = dict(scope)
        inner.update((v.name, v.types) for v in variables)
        return inner

    # ------------------------------------------------------- expressions
    def fluent(self, f: m.FluentRef, scope: Mapping[str, tuple[str, ...]]) -> None:
        func = self.names.functions.get(f.function)
        if func is None:
            if f.function in self.names.predicates:
                raise _error(f"'{f.function}' is a predicate, not a function", f.span,
                             self.ctx, name=f.function)
            raise _error(f"undefined function '{f.function}'", f.span, self.ctx,
                         _hint(f.function, self.names.functions), name=f.function)
        self._arity("function", f.function, func.parameters, len(f.args), f.span)
        self.terms(f.args, scope, tuple(p.types for p in func.parameters), f.function, f.span)

    def expr(self, e: m.NumExpr, scope: Mapping[str, tuple[str, ...]]) -> None:
        if isinstance(e, m.Number):
            return
        if isinstance(e, m.FluentRef):
            self.fluent(e, scope)
        elif isinstance(e, m.DurationRef):
            if not self.durative:
                raise _error("'?duration' outside a durative action", e.span, self.ctx)
        elif isinstance(e, m.TotalTime):
            if not self.metric:
                raise _error("'total-time' outside the :metric", e.span, self.ctx)
        elif isinstance(e, m.BinaryOp):
            self.expr(e.lhs, scope)
            self.expr(e.rhs, scope)
        elif isinstance(e, m.Negate):
            self.expr(e.arg, scope)
        else:
            raise _error(f"not a numeric expression: {type(e).__name__}",
                         getattr(e, "span", None), self.ctx)

    # ----------------------------------------------------------- effects
    def effect(self, e: m.Effect, scope: Mapping[str, tuple[str, ...]],
               timed: bool = False) -> None:
        if isinstance(e, (m.AddEffect, m.DeleteEffect)):
            if e.atom.predicate == "=":
                raise _error("'=' cannot be changed by an effect", e.span, self.ctx)
            self.atom(e.atom, scope)
        elif isinstance(e, m.NumericEffect):
            if e.fluent.function in self.names.predicates:
                raise _error(f"numeric effect '{e.op}' on the predicate "
                             f"'{e.fluent.function}'", e.fluent.span, self.ctx,
                             "only functions declared in :functions hold numbers",
                             name=e.fluent.function)
            self.fluent(e.fluent, scope)
            self.expr(e.value, scope)
        elif isinstance(e, m.ConditionalEffect):
            self.formula(e.condition, scope)
            for t in e.timed_condition:
                self.formula(t.formula, scope)
            for x in e.effects:
                self.effect(x, scope, timed)
        elif isinstance(e, m.ForallEffect):
            inner = self.bind(e.variables, scope)
            for x in e.effects:
                self.effect(x, inner, timed)
        elif isinstance(e, m.TimedEffect):
            if not self.durative:
                raise _error("'at start'/'at end' effect outside a durative action", e.span,
                             self.ctx)
            self.effect(e.effect, scope, True)
        else:
            raise _error(f"not an effect: {type(e).__name__}", getattr(e, "span", None),
                         self.ctx)


def _check_action(a: m.Schema, names: _Names) -> None:
    durative = isinstance(a, m.DurativeAction)
    kind = "durative action" if durative else "action"
    base = _Checker(names, (f"{kind} '{a.name}'",), durative=durative)
    _check_typed_list(a.parameters, names.types, "parameter", base.at("parameters").ctx)
    scope = {p.name: p.types for p in a.parameters}
    if isinstance(a, m.Action):
        base.at("precondition").formula(a.precondition, scope)
        chk = base.at("effect")
        for e in a.effects:
            chk.effect(e, scope)
        return
    chk = base.at("duration")
    for d in a.duration:
        chk.expr(d.value, scope)
    chk = base.at("condition")
    for c in a.conditions:
        chk.formula(c.formula, scope)
    chk = base.at("effect")
    for e in a.effects:
        if not isinstance(e, (m.TimedEffect, m.ConditionalEffect, m.ForallEffect)):
            raise _error("an effect of a durative action needs 'at start' or 'at end'",
                         getattr(e, "span", None), chk.ctx)
        chk.effect(e, scope)


def _domain_names(domain: m.Domain) -> _Names:
    parents = _check_types(domain)
    preds, funcs = _declarations(domain, parents)
    _check_typed_list(domain.constants, parents, "constant", ("constants",))
    consts = {c.name: c.types for c in domain.constants}
    return _Names(parents, preds, funcs, consts, "constant")


def check_domain(domain: m.Domain) -> None:
    """Check that a domain is meaningful; raise the first fault found.

    Raises
    ------
    PDDLSemanticError
        With the span of the offending name, breadcrumbs and a hint.
    """
    names = _domain_names(domain)
    seen: set[str] = set()
    for a in domain.actions:
        if a.name in seen:
            raise _error(f"action '{a.name}' declared twice", a.span, ("actions",),
                         name=a.name)
        seen.add(a.name)
        _check_action(a, names)


# ------------------------------------------------------------------ problem
def check_problem(domain: m.Domain, problem: m.Problem) -> None:
    """Check a problem against its domain; raise the first fault found.

    The domain itself is assumed checked (the loaders check it first); its
    declarations are re-read here, which costs little.
    """
    dnames = _domain_names(domain)
    if problem.domain_name and problem.domain_name != domain.name:
        raise _error(f"problem '{problem.name}' is for domain '{problem.domain_name}', "
                     f"not '{domain.name}'", problem.domain_span or problem.span,
                     ("problem", ":domain"), "give the domain file this problem was written for")
    ctx = ("objects",)
    _check_typed_list(problem.objects, dnames.types, "object", ctx)
    objects = dict(dnames.objects)
    for o in problem.objects:
        if o.name in dnames.objects and set(dnames.objects[o.name]) != set(o.types):
            raise _error(f"object '{o.name}' is a constant of the domain with type "
                         f"'{' '.join(dnames.objects[o.name])}'", o.span, ctx, name=o.name)
        objects[o.name] = o.types
    names = _Names(dnames.types, dnames.predicates, dnames.functions, objects, "object")

    chk = _Checker(names, ("init",))
    for a in problem.init:
        if a.predicate == "=":
            raise _error("'=' is built in and cannot be set in :init", a.span, chk.ctx)
        if any(isinstance(t, m.Variable) for t in a.args):
            raise _error("variables cannot appear in :init", a.span, chk.ctx)
        chk.atom(a, {})
    values: dict[m.FluentRef, m.NumericInit] = {}
    for n in problem.numeric_init:
        chk.fluent(n.fluent, {})
        earlier = values.get(n.fluent)
        if earlier is not None and earlier.value != n.value:
            raise _error(f"'{n.fluent.function}' given two values, {earlier.value:g} and "
                         f"{n.value:g}", n.span, chk.ctx, name=n.fluent.function)
        values[n.fluent] = n
    _Checker(names, ("goal",)).formula(problem.goal, {})
    if problem.metric is not None:
        _Checker(names, ("metric",), metric=True).expr(problem.metric.expr, {})
