"""Instantiation of effects: a schema's effects compiled once into templates.

As :mod:`planner.grounding.instantiate` does for conditions: an effect
template is a function of the values (the binding of the schema's
parameters, then those of the enclosing ``forall`` variables) that appends
the effect's leaves (adds, deletes, numeric changes, each with the
conditions of the ``when`` around it) for one binding; :func:`collect`
groups them into one :class:`Eff`.
"""

from __future__ import annotations

from dataclasses import dataclass, field
from typing import Callable

from planner.errors import GroundingError
from planner.grounding.context import Context, fact_text
from planner.grounding.instantiate import (Positions, Values, arg_template, compile_formula,
                                           filler, memoized, num_vars, quantified_values,
                                           raising, resolver, unbound_error, with_variables)
from planner.grounding.linear import linearize
from planner.grounding.normalize import EMPTY, FALSE, TRUE, conjuncts, dnf, g_and, nnf
from planner.pddl import model as M

@dataclass(slots=True)
class Eff:
    """A grounded effect while grounding (fact keys, not yet indices)."""

    add: dict = field(default_factory=dict)      # ordered set of keys
    delete: dict = field(default_factory=dict)
    numeric: list = field(default_factory=list)  # (fluent key, op, Lin, text)
    conditional: dict = field(default_factory=dict)  # tuple[Conj] -> Eff

    def adds_all(self):
        yield from self.add
        for sub in self.conditional.values():
            yield from sub.add


NO_EFFECT = Eff()  # shared by every candidate without leaves: never changed


#: the leaves of a grounded effect by timing ("start"/"end"), each
#: ``(conditions, kind, payload)``: kind "add"/"del" with a fact key, or "num"
#: with ``(key, op, Lin, text)``
Leaves = dict[str, list[tuple]]
EffectTemplate = Callable[[Values, str, tuple, Leaves], None]


def prepare_effect(e, schema_name: str, timing: str | None = None):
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
        return M.ConditionalEffect(cond, tuple(prepare_effect(x, schema_name, timing)
                                               for x in e.effects), (), span=e.span)
    if isinstance(e, M.ForallEffect):
        return M.ForallEffect(e.variables, tuple(prepare_effect(x, schema_name, timing)
                                                 for x in e.effects), span=e.span)
    if isinstance(e, M.TimedEffect):
        return M.TimedEffect(e.when, prepare_effect(e.effect, schema_name, e.when),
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


def compile_effects(effects, pos_of: Positions, ctx: Context,
                    limit: int) -> Callable[[Values], tuple[Eff, Eff]]:
    """``values -> (start effect, end effect)`` of prepared effects.

    Effects without ``when`` and ``forall`` are compiled further: each
    effect is filled in directly, as :func:`collect` would fill it from the
    leaves.
    """
    plain = _plain_effects(effects, pos_of, ctx)
    if plain is not None:
        return plain
    template = _leaf_templates(effects, pos_of, ctx)

    def grounded(values: Values) -> tuple[Eff, Eff]:
        leaves: Leaves = {"start": [], "end": []}
        template(values, "start", (), leaves)
        return collect(leaves["start"], limit), collect(leaves["end"], limit)
    return grounded


def _plain_effects(effects, pos_of: Positions, ctx: Context) -> "PlainEffects | None":
    """The compiled form of unconditional effects (None when some effect has
    a ``when`` or a ``forall``, or an unbound term)."""
    parts: dict[str, tuple[list, list, list]] = {"start": ([], [], []), "end": ([], [], [])}
    stack = [("start", e) for e in reversed(effects)]
    while stack:
        timing, e = stack.pop()
        if isinstance(e, M.TimedEffect):
            stack.append((e.when, e.effect))
        elif isinstance(e, (M.AddEffect, M.DeleteEffect)):
            spec = arg_template(e.atom.args, pos_of)
            if spec is None:
                return None
            parts[timing][0 if isinstance(e, M.AddEffect) else 1].append(
                (e.atom.predicate, spec))
        elif isinstance(e, M.NumericEffect):
            parts[timing][2].append(_numeric_payload(e, pos_of, ctx))
        else:
            return None
    return PlainEffects(*(tuple(map(tuple, parts[t])) for t in ("start", "end")), ctx=ctx)


class PlainEffects:
    """Unconditional effects, compiled: ``values -> (start Eff, end Eff)``,
    each effect filled in directly, as :func:`collect` would fill it from
    the leaves.  ``start`` and ``end`` hold ``(adds, deletes, numeric)``:
    the literals as ``(predicate, argument template)`` and the numeric
    payload templates, which the bulk form (:mod:`bulk`) also applies."""

    __slots__ = ("start", "end", "_start", "_end", "_intern")

    def __init__(self, start: tuple, end: tuple, ctx: Context) -> None:
        self.start, self.end = start, end

        def fillers(adds, dels, nums):
            return (tuple((p, filler(sp)) for p, sp in adds),
                    tuple((p, filler(sp)) for p, sp in dels), nums)
        self._start, self._end = fillers(*start), fillers(*end)
        self._intern = ctx.keys.setdefault

    def _effect(self, adds, dels, nums, values: Values) -> Eff:
        if not adds and not dels and not nums:
            return NO_EFFECT
        # the parts it has no leaf of are NO_EFFECT's empty (never changed)
        # containers: 64 bytes each, two effects per candidate, 10^5 candidates
        intern = self._intern
        add = {} if adds else NO_EFFECT.add
        for pred, fill in adds:
            k = (pred, fill(values))
            add[intern(k, k)] = None
        delete = {} if dels else NO_EFFECT.delete
        for pred, fill in dels:
            k = (pred, fill(values))
            delete[intern(k, k)] = None
        numeric = [payload(values) for payload in nums] if nums else NO_EFFECT.numeric
        return Eff(add, delete, numeric, NO_EFFECT.conditional)

    def __call__(self, values: Values) -> tuple[Eff, Eff]:
        return self._effect(*self._start, values), self._effect(*self._end, values)


def _numeric_payload(e: M.NumericEffect, pos_of: Positions, ctx: Context):
    """``values -> (fluent key, op, Lin, text)`` of a numeric effect."""
    def make(values: Values):
        resolve = resolver(pos_of, values)
        key = (e.fluent.function, tuple(resolve(t) for t in e.fluent.args))
        value = linearize(e.value, resolve, ctx.static_value)
        return (key, e.op, value, f"({e.op} {fact_text(key)} {value.text})")
    return memoized(num_vars(e.value, num_vars(e.fluent, set())), pos_of, make)


def _leaf_templates(effects, pos_of: Positions, ctx: Context) -> EffectTemplate:
    """The template of prepared effects: ``(values, timing, conditions, out)``
    appends the leaves to ``out[timing]`` (conditions: the ground formulas of
    the enclosing ``when``s)."""
    parts = tuple(_compile_effect(e, pos_of, ctx) for e in effects)

    def effects_template(values: Values, timing: str, conds: tuple, out: list) -> None:
        for part in parts:
            part(values, timing, conds, out)
    return effects_template


def _compile_effect(e, pos_of: Positions, ctx: Context) -> EffectTemplate:
    if isinstance(e, (M.AddEffect, M.DeleteEffect)):
        kind = "add" if isinstance(e, M.AddEffect) else "del"
        pred = e.atom.predicate
        spec = arg_template(e.atom.args, pos_of)
        if spec is None:
            return raising(unbound_error(e.atom.args, pos_of))
        fill = filler(spec)
        intern = ctx.keys.setdefault

        def literal(values, timing, conds, out):
            k = (pred, fill(values))
            out[timing].append((conds, kind, intern(k, k)))
        return literal
    if isinstance(e, M.NumericEffect):
        payload = _numeric_payload(e, pos_of, ctx)

        def numeric(values, timing, conds, out):
            out[timing].append((conds, "num", payload(values)))
        return numeric
    if isinstance(e, M.ConditionalEffect):
        condition = compile_formula(e.condition, pos_of, ctx)
        body = _leaf_templates(e.effects, pos_of, ctx)

        def when(values, timing, conds, out):
            g = condition(values)
            if g is FALSE:
                return
            body(values, timing, conds if g is TRUE else conds + (g,), out)
        return when
    if isinstance(e, M.ForallEffect):
        inner = with_variables(pos_of, e.variables)
        body = _leaf_templates(e.effects, inner, ctx)
        # a value that makes a static conjunct of the (single) when false gives nothing
        decisive = ()
        if len(e.effects) == 1 and isinstance(e.effects[0], M.ConditionalEffect):
            decisive = [p for p in conjuncts(e.effects[0].condition)
                        if isinstance(p, M.Atom)]
        values_of = quantified_values(e.variables, decisive, pos_of, inner, ctx)

        def forall(values, timing, conds, out):
            for extra in values_of(values):
                body(values + extra, timing, conds, out)
        return forall
    if isinstance(e, M.TimedEffect):
        body = _compile_effect(e.effect, pos_of, ctx)
        when_ = e.when

        def timed(values, timing, conds, out):
            body(values, when_, conds, out)
        return timed
    raise GroundingError(f"unsupported effect {type(e).__name__}",
                         span=getattr(e, "span", None))


def collect(leaves: list[tuple], limit: int) -> Eff:
    """Leaves as one effect, conditional ones grouped by the DNF of their
    conditions."""
    if not leaves:
        return NO_EFFECT
    eff = Eff()
    for conds, kind, payload in leaves:
        target = eff
        if conds:
            alts = tuple(dnf(g_and(list(conds)), limit))
            if not alts:
                continue
            if alts != (EMPTY,):
                target = eff.conditional.setdefault(alts, Eff())
        if kind == "add":
            target.add[payload] = None
        elif kind == "del":
            target.delete[payload] = None
        else:
            target.numeric.append(payload)
    return eff
