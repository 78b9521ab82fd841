"""Conditional effects compiled into variants.

The genetic planner's fitness applies a step's effect without looking at the
state first, so it cannot represent ``(when c e)``.  This module rewrites a
:class:`GroundTask` into one without conditional effects and with the same
sequential semantics: every action with conditional effects is replaced by
*variants* (see :mod:`planner.grounding.task`), one per way the conditional
effects can fire.  A variant's condition says which fire and which do not;
its unconditional effect is the original one plus the parts that fire.

Concept
-------
For an action with base condition ``B`` and conditional effects
``(when c1 e1) ... (when ck ek)`` (each ``ci`` a DNF)::

    for each choice s in {fire, rest}^k:
        condition = B and (ci if s[i] = fire else not ci, for every i)
        effect    = e0 + (ei for every i with s[i] = fire)

The conditions must *partition* the states where ``B`` holds, so that
exactly one variant applies wherever the original action applies.  A DNF
and its negation are therefore written as disjoint conjunctions::

    c1 or c2 or c3      = c1 | (not c1 and c2) | (not c1 and not c2 and c3)
    not (p and q and n) = (not p) | (p and not q) | (p and q and not n)

and a numeric literal is negated with the complement of
:func:`semantics.compare` (same tolerance): ``>=`` becomes ``<``, ``>``
becomes ``<=``, ``=`` becomes ``<`` or ``>`` (two disjoint conjunctions).
Conjunctions that require and forbid one fact are dropped as they are built.

A conditional effect's condition is read at the time point of its effect
(the grounder refuses other timings), so start effects add to the ``start``
condition and end effects to the ``end`` condition of a durative action; the
variants are the product of the start and the end choices.

Before splitting, resets are made unconditional: ``(when p (not p))`` is
the plain delete of ``p``, and ``(when (not p) p)`` the plain add when
nothing else in the happening deletes ``p`` (see :func:`_fold_trivial`).
IPC ADL domains reset properties this way over every object (schedule:
every old surface and colour; airport: every segment a plane blocked), and
each reset would otherwise double the variants: instance 1 of both needed
more than 64 per action and now needs one.

Known limit: a numeric comparison is false on an undefined (NaN) fluent, and
so is its complement, so where a conditional effect's numeric condition reads
an undefined fluent no variant applies although the original action does.

Reference: B. Nebel, "On the compilability and expressive power of
propositional planning formalisms", JAIR 12 (2000), the exponential
compilation of conditional effects.
"""

from __future__ import annotations

from dataclasses import dataclass, replace

import numpy as np

from planner.errors import GroundingError
from planner.grounding.task import (
    Actions,
    Condition,
    Effect,
    GroundAction,
    GroundTask,
    NumericCondition,
)

__all__ = ["TooManyVariants", "has_conditional_effects", "split_conditional_effects"]

#: the complement of each comparator under semantics.compare, as disjoint ops
_COMPLEMENT: dict[str, tuple[str, ...]] = {
    ">=": ("<",), ">": ("<=",), "<=": (">",), "<": (">=",), "=": ("<", ">"),
}


class TooManyVariants(GroundingError):
    """An action whose conditional effects need more variants than allowed.

    ``schema`` indexes the task's schemas, so that a caller holding the
    lifted domain can point at the action in the file (the task has no
    source positions): see :func:`planner.api.solve`.
    """

    def __init__(self, message: str, schema: int, **kw) -> None:
        super().__init__(message, **kw)
        self.schema = schema


def has_conditional_effects(task: GroundTask) -> bool:
    """Whether any action of ``task`` has a conditional effect."""
    return any(a.start_effect.conditional or a.end_effect.conditional for a in task.actions)


# ----------------------------------------------------------------- conjunctions
def _num_key(nc: NumericCondition) -> tuple:
    e = nc.expr
    return (tuple(e.index.tolist()), tuple(e.coef.tolist()), float(e.const), nc.op)


@dataclass(frozen=True)
class _Conj:
    """A conjunction being built: sets of facts and numeric literals.

    ``numeric`` keeps first-seen order (deterministic output); ``keys``
    identifies numeric literals for de-duplication.
    """

    pos: frozenset[int] = frozenset()
    neg: frozenset[int] = frozenset()
    numeric: tuple[NumericCondition, ...] = ()
    keys: frozenset[tuple] = frozenset()

    @staticmethod
    def of(c: Condition) -> _Conj:
        return _Conj().conjoin(frozenset(c.pos.tolist()), frozenset(c.neg.tolist()), c.numeric)

    def conjoin(self, pos: frozenset[int], neg: frozenset[int],
                numeric: tuple[NumericCondition, ...]) -> _Conj:
        nums, keys = list(self.numeric), set(self.keys)
        for nc in numeric:
            k = _num_key(nc)
            if k not in keys:
                keys.add(k)
                nums.append(nc)
        return _Conj(self.pos | pos, self.neg | neg, tuple(nums), frozenset(keys))

    def also(self, other: _Conj) -> _Conj:
        return self.conjoin(other.pos, other.neg, other.numeric)

    def consistent(self) -> bool:
        """False when a fact is required and forbidden, or a numeric literal
        and its complement are both required (the same expression)."""
        if self.pos & self.neg:
            return False
        return not any(k[:3] + (op,) in self.keys
                       for k in self.keys for op in _COMPLEMENT[k[3]])

    def to_condition(self) -> Condition:
        return Condition(np.array(sorted(self.pos), dtype=np.int32),
                         np.array(sorted(self.neg), dtype=np.int32), self.numeric)


_TRUE = _Conj()


def _literals(c: _Conj) -> list[_Conj]:
    """The literals of ``c``, each as a one-literal conjunction, in a fixed order."""
    out = [_Conj(pos=frozenset((p,))) for p in sorted(c.pos)]
    out += [_Conj(neg=frozenset((n,))) for n in sorted(c.neg)]
    out += [_Conj().conjoin(frozenset(), frozenset(), (nc,)) for nc in c.numeric]
    return out


def _negated_literal(lit: _Conj) -> list[_Conj]:
    """``not lit`` as disjoint conjunctions."""
    if lit.pos:
        return [_Conj(neg=lit.pos)]
    if lit.neg:
        return [_Conj(pos=lit.neg)]
    (nc,) = lit.numeric
    return [_Conj().conjoin(frozenset(), frozenset(),
                            (NumericCondition(nc.expr, op, f"(not {nc.text})"),))  # type: ignore[arg-type]
            for op in _COMPLEMENT[nc.op]]


def _extend(contexts: list[_Conj], terms: list[_Conj]) -> list[_Conj]:
    """Every consistent ``context and term``, contexts outer, terms inner."""
    out = []
    for ctx in contexts:
        for t in terms:
            c = ctx.also(t)
            if c.consistent():
                out.append(c)
    return out


def _negate_conj(ctx: _Conj, c: _Conj) -> list[_Conj]:
    """``ctx and not c`` as disjoint consistent conjunctions.

    ``not (l1 and ... and lk)`` = ``not l1 | (l1 and not l2) | ...``; the
    prefix ``l1 .. l(i-1)`` keeps the terms disjoint.
    """
    out: list[_Conj] = []
    prefix = ctx
    for lit in _literals(c):
        out += _extend([prefix], _negated_literal(lit))
        prefix = prefix.also(lit)
        if not prefix.consistent():
            break
    return out


def _fire_and_rest(ctx: _Conj, dnf: tuple[Condition, ...]) -> tuple[list[_Conj], list[_Conj]]:
    """(``ctx and dnf``, ``ctx and not dnf``), each as disjoint conjunctions.

    ``c1 or c2 ...`` is ``c1 | (not c1 and c2) | ...``: the ``rest`` list
    after each alternative is exactly the "not any earlier one" context.
    """
    fire: list[_Conj] = []
    rest = [ctx]
    for alt in dnf:
        a = _Conj.of(alt)
        fire += _extend(rest, [a])
        rest = [t for r in rest for t in _negate_conj(r, a)]
    return fire, rest


def _merge(base: Effect, parts: list[Effect]) -> Effect:
    """``base`` plus the firing ``parts`` as one unconditional Effect.

    Numeric effects keep their order (base first, then the parts in the
    order of the conditional effects), as :func:`semantics.apply` applies them.
    """
    if not parts:
        return replace(base, conditional=())
    add = np.unique(np.concatenate([base.add] + [p.add for p in parts])).astype(np.int32)
    delete = np.unique(np.concatenate([base.delete] + [p.delete for p in parts])).astype(np.int32)
    numeric = base.numeric + tuple(n for p in parts for n in p.numeric)
    return Effect(add, delete, numeric, ())


def _choices(base: Condition, effect: Effect, limit: int,
             a: GroundAction) -> list[tuple[Condition, Effect]]:
    """The (condition, effect) pairs for one time point of one action."""
    if not effect.conditional:
        return [(base, effect)]
    # each partial: (conjunction so far, firing parts so far)
    partial: list[tuple[_Conj, tuple[Effect, ...]]] = [(_Conj.of(base), ())]
    for ce in effect.conditional:
        nxt: list[tuple[_Conj, tuple[Effect, ...]]] = []
        for ctx, parts in partial:
            fire, rest = _fire_and_rest(ctx, ce.condition)
            nxt += [(c, parts + (ce.effect,)) for c in fire]
            nxt += [(c, parts) for c in rest]
        partial = nxt
        # every consistent partial has at least one consistent extension, so
        # the count only grows: stop as soon as it passes the limit
        _check(len(partial), limit, a)
    return [(c.to_condition(), _merge(effect, list(parts))) for c, parts in partial]


def _check(n: int, limit: int, a: GroundAction) -> None:
    if n > limit:
        raise TooManyVariants(
            f"action {a.label} has too many conditional effects for the genetic planner: "
            f"they need more than {limit} variants", a.schema,
            hint="raise max_variants, or split the action's conditional effects into "
                 "separate actions in the domain")


def _fold_trivial(effect: Effect) -> Effect:
    """``effect`` with the conditional effects that need no variant made
    unconditional.

    ``(when p (not p))`` deletes ``p`` exactly when deleting it changes
    something, so it is the plain delete of ``p`` (deleting a false fact
    does nothing, and an add of ``p`` in the same happening wins either way).
    ``(when (not p) p)`` is the plain add of ``p`` unless the happening also
    deletes ``p`` (add wins would then keep a true ``p`` that the original
    deletes), so it is folded only when nothing else deletes ``p``.  IPC
    files write both to reset a property (schedule: every old surface and
    paint; airport: every segment an airplane blocked), and each would
    otherwise double the variants.
    """
    if not effect.conditional:
        return effect
    deleted = set(effect.delete.tolist())
    for ce in effect.conditional:
        deleted.update(ce.effect.delete.tolist())
    add, delete, kept = [], [], []
    for ce in effect.conditional:
        e = ce.effect
        if len(ce.condition) == 1 and not e.numeric and not e.conditional:
            c = ce.condition[0]
            lit_pos, lit_neg = c.pos.tolist(), c.neg.tolist()
            if not c.numeric and len(lit_pos) + len(lit_neg) == 1:
                if lit_pos and not len(e.add) and e.delete.tolist() == lit_pos:
                    delete += lit_pos
                    continue
                if (lit_neg and not len(e.delete) and e.add.tolist() == lit_neg
                        and lit_neg[0] not in deleted):
                    add += lit_neg
                    continue
        kept.append(ce)
    if len(kept) == len(effect.conditional):
        return effect
    return Effect(np.union1d(effect.add, add).astype(np.int32),
                  np.union1d(effect.delete, delete).astype(np.int32),
                  effect.numeric, tuple(kept))


def _split_action(a: GroundAction, limit: int) -> list[GroundAction]:
    a = replace(a, start_effect=_fold_trivial(a.start_effect),
                end_effect=_fold_trivial(a.end_effect))
    starts = _choices(a.start, a.start_effect, limit, a)
    ends = _choices(a.end, a.end_effect, limit, a)
    _check(len(starts) * len(ends), limit, a)
    return [replace(a, start=sc, start_effect=se, end=ec, end_effect=ee)
            for sc, se in starts for ec, ee in ends]


def split_conditional_effects(task: GroundTask, *, max_variants: int = 64) -> GroundTask:
    """``task`` with every conditional effect compiled into action variants.

    Parameters
    ----------
    task:
        A grounded task; it is not changed.
    max_variants:
        The most variants one grounded action may become.  The number grows
        exponentially with the conditional effects of an action, and the
        genetic planner's arrays grow with it.

    Returns
    -------
    GroundTask
        The same task (the same object when no action has conditional
        effects) with each such action replaced, in place, by its variants
        (same ``name`` and ``args``).  Exactly one variant applies in every
        state where the original action applies, and applying it gives the
        state the original gives (see the module docstring for the one
        exception, undefined fluents).

    Raises
    ------
    TooManyVariants
        When an action would need more than ``max_variants`` variants.
    """
    if not has_conditional_effects(task):
        return task
    actions: list[GroundAction] = []
    for a in task.actions:
        if a.start_effect.conditional or a.end_effect.conditional:
            actions += _split_action(a, max_variants)
        else:
            actions.append(a)
    return replace(task, actions=Actions(actions))

