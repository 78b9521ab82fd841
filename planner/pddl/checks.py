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
* a problem for another domain (``:domain`` differs from the domain's name);
* a variable whose type no argument of the predicate can take, as in
  ``(in ?r ?l)`` with the arguments swapped (VAL refuses it too).

What real files do and VAL or Fast Downward accept is accepted, and
returned as :class:`~planner.errors.PlannerWarning`: a parent type never
declared (it becomes a subtype of ``object``), a type declared twice (its
parents are the union), an object declared twice (it is of every type
given), a predicate whose parameters repeat a name, a variable of a wider
type than the predicate takes (Fast Downward grounds it, VAL refuses it), a
feature used without its requirement (``not`` in a precondition without
``:negative-preconditions``), once per feature at its first use.

The loaders of :mod:`planner.pddl.parser` run it; code that builds models by
hand can call it too (spans are then ``None`` and messages still name the
thing).  The first fault found is raised: later faults are often
consequences of the first.
"""

from __future__ import annotations

import difflib
import re
from dataclasses import dataclass, replace
from functools import cached_property
from typing import Iterable, Mapping

from planner.errors import PDDLSemanticError, PlannerWarning, SourceSpan
from planner.pddl import model as m
from planner.pddl.strata import derived_strata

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


#: features that need a requirement: feature -> (what the user wrote, the
#: requirements that allow it; the first is named in the warning)
_FEATURES: dict[str, tuple[str, tuple[str, ...]]] = {
    "typing": ("a typed name ('- type')", ("typing", "adl")),
    "not": ("'not' in a condition",
            ("negative-preconditions", "disjunctive-preconditions", "adl")),
    "or": ("'or' or 'imply' in a condition", ("disjunctive-preconditions", "adl")),
    "exists": ("'exists' in a condition",
               ("existential-preconditions", "quantified-preconditions", "adl")),
    "forall": ("'forall' in a condition",
               ("universal-preconditions", "quantified-preconditions", "adl")),
    "=": ("'=' in a condition", ("equality", "adl")),
    "when": ("a conditional effect ('when' or 'forall')", ("conditional-effects", "adl")),
    "durative": ("a durative action", ("durative-actions",)),
    "inequality": ("a duration inequality", ("duration-inequalities",)),
    "numeric": ("a numeric function", ("numeric-fluents", "fluents", "action-costs")),
    "derived": ("a derived predicate (:derived)", ("derived-predicates",)),
    "timed": ("a timed initial literal ('(at t ...)' in :init)", ("timed-initial-literals",)),
}


class _Report:
    """What one check collects besides errors: warnings, and where each
    feature is first used (for the requirement warnings)."""

    def __init__(self) -> None:
        self.warnings: list[PlannerWarning] = []
        self.first_use: dict[str, tuple[SourceSpan | None, tuple[str, ...]]] = {}
        self._said: set[tuple] = set()

    def warn(self, message: str, span: SourceSpan | None, context: tuple[str, ...],
             key: tuple | None = None) -> None:
        """Add a warning, once per ``key`` when one is given."""
        if key is not None:
            if key in self._said:
                return
            self._said.add(key)
        self.warnings.append(PlannerWarning(message, span, context))

    def use(self, feature: str, span: SourceSpan | None, context: tuple[str, ...]) -> None:
        self.first_use.setdefault(feature, (span, context))

    def requirement_warnings(self, declared: Iterable[str]) -> None:
        """A warning for each feature used without a requirement that allows it."""
        have = set(declared)
        if "quantified-preconditions" in have or "adl" in have:
            have.add("existential-preconditions")
            have.add("universal-preconditions")
        for feature, (span, context) in self.first_use.items():
            what, allowed = _FEATURES[feature]
            if have.isdisjoint(allowed):
                others = " or ".join(":" + r for r in allowed[1:])
                also = f" (or {others})" if others else ""
                self.warn(f"{what} needs :{allowed[0]}{also} in :requirements; accepted "
                          "without it", span, context, key=("requirement", feature))


@dataclass(frozen=True)
class _Names:
    """What the formulas of one place may refer to."""

    types: Mapping[str, tuple[str, ...]]          # type -> parents
    predicates: Mapping[str, m.Predicate]
    functions: Mapping[str, m.Function]
    objects: Mapping[str, tuple[str, ...]]        # constants (and objects) -> types
    # (an object is of every type it is declared with, as the grounder reads it)
    object_word: str                              # "constant" or "object"
    derived: frozenset[str] = frozenset()         # predicates defined by :derived rules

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

    @cached_property
    def _descendants(self) -> dict[str, set[str]]:
        out: dict[str, set[str]] = {m.OBJECT: {m.OBJECT}}
        for t in self.types:
            for a in self.ancestors(t):
                out.setdefault(a, {a}).add(t)
        out[m.OBJECT].update(self.types)
        return out

    def fits(self, have: tuple[str, ...], want: tuple[str, ...]) -> bool:
        """Can an object of type ``have`` stand where ``want`` is expected?"""
        return all(any(w in self.ancestors(h) for w in want) for h in have)

    def overlaps(self, have: tuple[str, ...], want: tuple[str, ...]) -> bool:
        """Can *some* object of type ``have`` stand where ``want`` is expected?

        True when a type of ``have`` and one of ``want`` have a common
        subtype, so that some bindings of a variable of type ``have`` fit.
        """
        desc = self._descendants
        return any(desc.get(h, {h}) & desc.get(w, {w}) for h in have for w in want)


def _type_text(types: tuple[str, ...]) -> str:
    return types[0] if len(types) == 1 else f"(either {' '.join(types)})"


def _signature(params: tuple[m.TypedName, ...]) -> str:
    return "(" + " ".join(f"{p.name} - {_type_text(p.types)}" for p in params) + ")"


# ------------------------------------------------------------------- domain
def _check_types(domain: m.Domain, report: _Report) -> dict[str, tuple[str, ...]]:
    """type -> parents (the union over its declarations; undeclared parents
    are subtypes of ``object``).  Refuses only a cycle or a parent of
    ``object``."""
    ctx = ("types",)
    parents: dict[str, tuple[str, ...]] = {}
    for decl in domain.types:
        if decl.name == m.OBJECT:
            if decl.parents != (m.OBJECT,):
                raise _error("type 'object' is the root of every hierarchy and has no parent",
                             decl.span, ctx, name=decl.name)
            continue
        if decl.name in parents:
            old = parents[decl.name]
            new = tuple(p for p in decl.parents if p not in old)
            if new:
                union = old + new
                parents[decl.name] = union
                report.warn(f"type '{decl.name}' declared twice, with the parents "
                            f"{' and '.join(repr(p) for p in union)}: it is a subtype of "
                            "both", _name_span(decl.span, decl.name), ctx)
            else:
                report.warn(f"type '{decl.name}' declared twice",
                            _name_span(decl.span, decl.name), ctx)
            continue
        parents[decl.name] = decl.parents
    known = set(parents) | {m.OBJECT}
    for decl in domain.types:
        for p in decl.parents:
            if p not in known:
                report.warn(f"type '{p}' (parent of '{decl.name}') is not declared: it is "
                            "taken as a subtype of 'object'", _type_span(decl.span, p), ctx,
                            key=("parent", p))
                parents[p] = (m.OBJECT,)
                known.add(p)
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
                      what: str, ctx: tuple[str, ...], report: _Report,
                      twice_ok: str | None = None) -> None:
    """Undefined types and names declared twice; ``twice_ok`` (a reason)
    makes a repeated name a warning instead of an error."""
    seen: set[str] = set()
    known = set(types) | {m.OBJECT}
    for item in items:
        if item.name in seen:
            if twice_ok is None:
                raise _error(f"{what} '{item.name}' declared twice", item.span, ctx,
                             name=item.name)
            report.warn(f"{what} '{item.name}' declared twice ({twice_ok})",
                        _name_span(item.span, item.name), ctx)
        seen.add(item.name)
        for t in item.types:
            if t not in known:
                raise _error(f"undefined type '{t}' of {what} '{item.name}'",
                             _type_span(item.span, t), ctx, _hint(t, known))
            if t != m.OBJECT:
                report.use("typing", item.span, ctx)


def _declarations(domain: m.Domain, parents: Mapping[str, tuple[str, ...]], report: _Report
                  ) -> tuple[dict[str, m.Predicate], dict[str, m.Function]]:
    preds: dict[str, m.Predicate] = {}
    for p in domain.predicates:
        ctx = (f"predicate '{p.name}'",)
        if p.name in preds:
            raise _error(f"predicate '{p.name}' declared twice", p.span, ("predicates",),
                         name=p.name)
        if p.name == "=":
            raise _error("'=' is built in and cannot be declared", p.span, ("predicates",))
        _check_typed_list(p.parameters, parents, "parameter", ctx, report,
                          twice_ok=f"'{p.name}' still takes "
                                   f"{_plural(len(p.parameters), 'argument')}")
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
        _check_typed_list(f.parameters, parents, "parameter", ctx, report,
                          twice_ok=f"'{f.name}' still takes "
                                   f"{_plural(len(f.parameters), 'argument')}")
        report.use("numeric", f.span, ctx)
        funcs[f.name] = f
    return preds, funcs


class _Checker:
    """Walks formulas, expressions and effects of one scope of names."""

    def __init__(self, names: _Names, ctx: tuple[str, ...], report: _Report,
                 durative: bool = False, metric: bool = False) -> None:
        self.names = names
        self.ctx = ctx
        self.report = report
        self.durative = durative
        self.metric = metric

    def at(self, *crumbs: str) -> "_Checker":
        return _Checker(self.names, self.ctx + crumbs, self.report, self.durative,
                        self.metric)

    def use(self, feature: str, span: SourceSpan | None) -> None:
        self.report.use(feature, span, self.ctx)

    # ------------------------------------------------------------- terms
    def terms(self, args: tuple[m.Term, ...], scope: Mapping[str, tuple[str, ...]],
              want: tuple[tuple[str, ...], ...] | None, owner: str, span: SourceSpan | None,
              params: tuple[m.TypedName, ...] = ()) -> None:
        for i, t in enumerate(args):
            if isinstance(t, m.Variable):
                if t.name not in scope:
                    raise _error(f"unbound variable '{t.name}'", t.span or span, self.ctx,
                                 _hint(t.name, scope) or
                                 "declare it in :parameters or a forall/exists",
                                 name=None if t.span else t.name)
                if want is not None:
                    self._variable_type(t, scope[t.name], want[i], i, owner, span, params)
            else:
                if t.name not in self.names.objects:
                    word = self.names.object_word
                    raise _error(f"undefined {word} '{t.name}'", t.span or span, self.ctx,
                                 _hint(t.name, self.names.objects),
                                 name=None if t.span else t.name)
                if want is not None:
                    have = self.names.objects[t.name]
                    if not any(self.names.fits((h,), want[i]) for h in have):
                        raise _error(
                            f"'{t.name}' of type '{' '.join(have)}' cannot be argument "
                            f"{i + 1} of '{owner}', which takes '{' '.join(want[i])}'",
                            t.span or span, self.ctx, name=None if t.span else t.name)

    def _variable_type(self, v: m.Variable, have: tuple[str, ...], want: tuple[str, ...],
                       i: int, owner: str, span: SourceSpan | None,
                       params: tuple[m.TypedName, ...]) -> None:
        """A variable where a predicate or function argument of type ``want``
        stands.  No binding fits: refused (VAL refuses it, and the atom can
        hold for no object the typed :init may name).  Some bindings fit:
        accepted, as Fast Downward grounds it, with a warning (VAL refuses)."""
        if self.names.fits(have, want):
            return
        where = v.span or span
        text = (f"'{v.name}' of type '{_type_text(have)}' {{}} argument {i + 1} of "
                f"'{owner}', which takes '{_type_text(want)}'")
        if not self.names.overlaps(have, want):
            raise _error(text.format("cannot be"), where, self.ctx,
                         f"'{owner}' takes {_signature(params)}; are the arguments in the "
                         "right order?" if params else None,
                         name=None if v.span else v.name)
        self.report.warn(text.format("may not fit") + "; accepted (as Fast Downward "
                         "does, VAL refuses it): the bindings that do not fit never hold",
                         where, self.ctx, key=("wide", self.ctx[:1], owner, i, v.name))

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
                   a.span, pred.parameters)

    def formula(self, f: m.Formula, scope: Mapping[str, tuple[str, ...]]) -> None:
        if isinstance(f, m.Atom):
            if f.predicate == "=":
                self.use("=", f.span)
            self.atom(f, scope)
        elif isinstance(f, m.Not):
            # "(not (= ?a ?b))" is how :equality domains say "different"
            if not (isinstance(f.arg, m.Atom) and f.arg.predicate == "="):
                self.use("not", f.span)
            self.formula(f.arg, scope)
        elif isinstance(f, (m.And, m.Or)):
            if isinstance(f, m.Or):
                self.use("or", f.span)
            for p in f.parts:
                self.formula(p, scope)
        elif isinstance(f, m.Imply):
            self.use("or", f.span)
            self.formula(f.antecedent, scope)
            self.formula(f.consequent, scope)
        elif isinstance(f, (m.Exists, m.Forall)):
            self.use("exists" if isinstance(f, m.Exists) else "forall", f.span)
            self.formula(f.body, self.bind(f.variables, scope))
        elif isinstance(f, m.Comparison):
            self.use("numeric", f.span)
            self.expr(f.lhs, scope)
            self.expr(f.rhs, scope)
        else:  # a code-built model with something else in it
            raise _error(f"not a formula: {type(f).__name__}", getattr(f, "span", None),
                         self.ctx)

    def bind(self, variables: tuple[m.TypedName, ...], scope: Mapping[str, tuple[str, ...]]
             ) -> dict[str, tuple[str, ...]]:
        _check_typed_list(variables, self.names.types, "variable", self.ctx, self.report)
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
        self.terms(f.args, scope, tuple(p.types for p in func.parameters), f.function, f.span,
                   func.parameters)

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
            if e.atom.predicate in self.names.derived:
                raise _error(f"'{e.atom.predicate}' is a derived predicate: an effect cannot "
                             "change it", e.span, self.ctx,
                             "its truth follows from its :derived rules; change the facts "
                             "they read", name=e.atom.predicate)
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
            self.use("when", e.span)
            self.formula(e.condition, scope)
            for t in e.timed_condition:
                self.formula(t.formula, scope)
            for x in e.effects:
                self.effect(x, scope, timed)
        elif isinstance(e, m.ForallEffect):
            self.use("when", e.span)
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


def _check_action(a: m.Schema, names: _Names, report: _Report) -> None:
    durative = isinstance(a, m.DurativeAction)
    kind = "durative action" if durative else "action"
    base = _Checker(names, (f"{kind} '{a.name}'",), report, durative=durative)
    _check_typed_list(a.parameters, names.types, "parameter", base.at("parameters").ctx,
                      report)
    scope = {p.name: p.types for p in a.parameters}
    if isinstance(a, m.Action):
        base.at("precondition").formula(a.precondition, scope)
        chk = base.at("effect")
        for e in a.effects:
            chk.effect(e, scope)
        return
    base.use("durative", a.span)
    chk = base.at("duration")
    if len(a.duration) > 1 or any(d.op != "=" for d in a.duration):
        chk.use("inequality", a.duration[0].span if a.duration else a.span)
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


def _domain_names(domain: m.Domain, report: _Report) -> _Names:
    parents = _check_types(domain, report)
    if domain.types:
        report.use("typing", domain.types[0].span, ("types",))
    preds, funcs = _declarations(domain, parents, report)
    _check_typed_list(domain.constants, parents, "constant", ("constants",), report)
    consts = {c.name: c.types for c in domain.constants}
    return _Names(parents, preds, funcs, consts, "constant",
                  frozenset(r.predicate for r in domain.derived))


def _check_derived(rule: m.DerivedRule, names: _Names, report: _Report) -> None:
    """A rule's head names a declared predicate over distinct variables, and
    its body is a formula over them."""
    ctx = (f"derived predicate '{rule.predicate}'",)
    report.use("derived", rule.span, ctx)
    pred = names.predicates.get(rule.predicate)
    if pred is None:
        raise _error(f"undefined predicate '{rule.predicate}' (head of a :derived rule)",
                     rule.span, ctx, _hint(rule.predicate, names.predicates)
                     or "declare it in :predicates", name=rule.predicate)
    chk = _Checker(names, ctx, report)
    chk._arity("predicate", rule.predicate, pred.parameters, len(rule.parameters), rule.span)
    _check_typed_list(rule.parameters, names.types, "variable", ctx, report)
    scope = {v.name: v.types for v in rule.parameters}
    chk.terms(tuple(m.Variable(v.name, v.span) for v in rule.parameters), scope,
              tuple(p.types for p in pred.parameters), rule.predicate, rule.span,
              pred.parameters)
    chk.at("body").formula(rule.body, scope)


def check_domain(domain: m.Domain) -> tuple[PlannerWarning, ...]:
    """Check that a domain is meaningful; raise the first fault found.

    Returns
    -------
    tuple of PlannerWarning
        What is accepted but doubtful, in the order found.

    Raises
    ------
    PDDLSemanticError
        With the span of the offending name, breadcrumbs and a hint.
    """
    report = _Report()
    names = _domain_names(domain, report)
    seen: set[str] = set()
    for a in domain.actions:
        if a.name in seen:
            raise _error(f"action '{a.name}' declared twice", a.span, ("actions",),
                         name=a.name)
        seen.add(a.name)
        _check_action(a, names, report)
    for r in domain.derived:
        _check_derived(r, names, report)
    if domain.derived:
        derived_strata(domain)
    report.requirement_warnings(domain.requirements)
    return tuple(report.warnings)


# ------------------------------------------------------------------ problem
def _check_timed(t: m.TimedLiteral, names: _Names, report: _Report) -> None:
    """A timed initial literal: a ground atom of a predicate that is not
    derived, at a time that is not negative (PDDL 2.2)."""
    ctx = ("init", f"timed literal at {t.time:g}")
    report.use("timed", t.span, ctx[:1])
    if not t.time >= 0:  # NaN too
        raise _error(f"a timed initial literal at the negative time {t.time:g}", t.span, ctx,
                     "a timed literal happens at a time >= 0 (0 is the start of the plan)")
    a = t.atom
    if a.predicate == "=":
        raise _error("'=' is built in and cannot be set by a timed literal", a.span, ctx)
    if any(isinstance(x, m.Variable) for x in a.args):
        raise _error("variables cannot appear in a timed literal", a.span, ctx)
    _Checker(names, ctx, report).atom(a, {})
    if a.predicate in names.derived:
        raise _error(f"'{a.predicate}' is a derived predicate: a timed literal cannot set it",
                     a.span, ctx, "its truth follows from its :derived rules",
                     name=a.predicate)


def check_problem(domain: m.Domain, problem: m.Problem) -> tuple[PlannerWarning, ...]:
    """Check a problem against its domain; raise the first fault found.

    The domain itself is assumed checked (the loaders check it first); its
    declarations are re-read here, which costs little, and the domain's
    warnings are not repeated.  Returns the problem's own warnings.
    """
    dnames = _domain_names(domain, _Report())
    report = _Report()
    if problem.domain_name and problem.domain_name != domain.name:
        raise _error(f"problem '{problem.name}' is for domain '{problem.domain_name}', "
                     f"not '{domain.name}'", problem.domain_span or problem.span,
                     ("problem", ":domain"), "give the domain file this problem was written for")
    ctx = ("objects",)
    _check_typed_list(problem.objects, dnames.types, "object", ctx, report,
                      twice_ok="it is of all the types given")
    objects = dict(dnames.objects)
    mine: dict[str, tuple[str, ...]] = {}
    for o in problem.objects:
        if o.name in dnames.objects and set(dnames.objects[o.name]) != set(o.types):
            raise _error(f"object '{o.name}' is a constant of the domain with type "
                         f"'{' '.join(dnames.objects[o.name])}'", o.span, ctx, name=o.name)
        old = mine.get(o.name, ())
        mine[o.name] = old + tuple(t for t in o.types if t not in old)
    objects.update(mine)
    names = _Names(dnames.types, dnames.predicates, dnames.functions, objects, "object",
                   dnames.derived)

    chk = _Checker(names, ("init",), report)
    for a in problem.init:
        if a.predicate == "=":
            raise _error("'=' is built in and cannot be set in :init", a.span, chk.ctx)
        if any(isinstance(t, m.Variable) for t in a.args):
            raise _error("variables cannot appear in :init", a.span, chk.ctx)
        chk.atom(a, {})
        if a.predicate in names.derived:
            raise _error(f"'{a.predicate}' is a derived predicate: :init cannot set it", a.span,
                         chk.ctx, "its truth follows from its :derived rules",
                         name=a.predicate)
    for t in problem.timed_init:
        _check_timed(t, names, report)
    values: dict[m.FluentRef, m.NumericInit] = {}
    for n in problem.numeric_init:
        chk.fluent(n.fluent, {})
        earlier = values.get(n.fluent)
        if earlier is not None and earlier.value != n.value:
            raise _error(f"'{n.fluent.function}' given two values, {earlier.value:g} and "
                         f"{n.value:g}", n.span, chk.ctx, name=n.fluent.function)
        values[n.fluent] = n
    _Checker(names, ("goal",), report).formula(problem.goal, {})
    if problem.metric is not None:
        _Checker(names, ("metric",), report, metric=True).expr(problem.metric.expr, {})
    if domain.types:  # typed objects: the domain's warning, if any, says it
        report.first_use.pop("typing", None)
    report.requirement_warnings(domain.requirements + problem.requirements)
    return tuple(report.warnings)
