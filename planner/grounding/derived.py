"""Derived predicates (PDDL 2.2): grounding the rules, and their semantics.

A rule ``(:derived (p ?x) body)`` grounds like an action with one effect:
the grounder turns it into a schema whose precondition is the body and whose
effect adds ``(p ?x)`` (:func:`rule_schemas`), so the relaxed reachability
fixpoint reaches derived facts through their rules and builds only the
bindings whose positive body facts can hold.  The fired candidates become
:class:`~planner.grounding.task.GroundRule` entries, one per disjunct of the
body, numbered into the CSR arrays of
:class:`~planner.grounding.task.DerivedRules` (:func:`build_rules`).

Semantics (:func:`close`, the reference the validator uses): the derived
facts of a state are recomputed from its other facts after every happening
(and in the initial state), stratum by stratum: clear them, then for each
stratum in order apply its rules until none adds a fact.  A rule reads lower
strata (final by then) negatively and its own stratum only positively, so
the result is the least fixpoint that PDDL 2.2 defines.
"""

from __future__ import annotations

from typing import Sequence

import numpy as np

from planner.grounding import semantics
from planner.grounding import task as T
from planner.grounding.semantics import State
from planner.pddl import model as M

__all__ = ["rule_schemas", "build_rules", "close", "support"]

#: the prefix of the pseudo-schemas of rules (no PDDL name has a space)
RULE_PREFIX = "derived "


def rule_schemas(domain: M.Domain) -> list[M.Action]:
    """One pseudo action per :derived rule: its body as the precondition, its
    head added.  They ground with the actions and are split off after."""
    out = []
    for r in domain.derived:
        head = M.Atom(r.predicate, tuple(M.Variable(v.name, v.span) for v in r.parameters),
                      r.span)
        out.append(M.Action(RULE_PREFIX + r.predicate, r.parameters, r.body,
                            (M.AddEffect(head, r.span),), r.span))
    return out


def build_rules(ground: Sequence[tuple[int, tuple[str, ...], int, T.Condition]],
                strata: dict[str, int], domain: M.Domain, num_facts: int
                ) -> T.DerivedRules:
    """The :class:`DerivedRules` arrays.

    ``ground`` holds per grounded rule ``(source, binding, head fact,
    body)``: ``source`` indexes ``domain.derived``.
    """
    rules = [T.GroundRule(head, body, strata[domain.derived[src].predicate], src, binding)
             for src, binding, head, body in ground]
    rules.sort(key=lambda r: (r.stratum, r.head, r.source, r.binding))
    n_strata = max((r.stratum for r in rules), default=-1) + 1
    bounds = np.searchsorted(np.array([r.stratum for r in rules], dtype=np.int32),
                             np.arange(n_strata + 1), side="left").astype(np.int32)
    derived = np.zeros(num_facts, dtype=bool)
    for r in rules:
        derived[r.head] = True

    def csr(parts: list[np.ndarray]) -> tuple[np.ndarray, np.ndarray]:
        start = np.zeros(len(parts) + 1, dtype=np.int32)
        start[1:] = np.cumsum([len(p) for p in parts])
        flat = np.concatenate(parts).astype(np.int32) if parts else np.zeros(0, np.int32)
        return T.readonly(start), T.readonly(flat)

    pos_start, pos = csr([r.body.pos for r in rules])
    neg_start, neg = csr([r.body.neg for r in rules])
    return T.DerivedRules(
        rules=tuple(rules), head=T.readonly(np.array([r.head for r in rules], dtype=np.int32)),
        strata=T.readonly(bounds), pos_start=pos_start, pos=pos, neg_start=neg_start, neg=neg,
        numeric=T.readonly(np.array([bool(r.body.numeric) for r in rules], dtype=bool)),
        derived=T.readonly(derived),
        sources=tuple(f"{r.span.file}:{r.span.line}" if r.span is not None else
                      f"rule {i + 1}" for i, r in enumerate(domain.derived)))


def close(rules: T.DerivedRules | None, state: State) -> State:
    """``state`` with its derived facts recomputed from its other facts."""
    if rules is None or not len(rules):
        return state
    facts = state.facts.copy()
    facts[rules.derived] = False
    probe = State(facts, state.values)
    for s in range(len(rules.strata) - 1):
        todo = list(rules.rules[rules.strata[s]:rules.strata[s + 1]])
        changed = True
        while changed:
            changed = False
            rest = []
            for r in todo:
                if facts[r.head]:
                    continue
                if semantics.holds(r.body, probe):
                    facts[r.head] = True
                    changed = True
                else:
                    rest.append(r)
            todo = rest
    return State(facts, state.values)


def support(rules: T.DerivedRules, state: State, fact: int
            ) -> tuple[T.GroundRule | None, list[tuple[T.GroundRule, semantics.Unsatisfied]]]:
    """Why derived ``fact`` has its value in ``state`` (a closed state).

    Returns the first rule (in stratum order) whose body holds, or None and,
    per rule for the fact, what its body misses.
    """
    mine = [r for r in rules.rules if r.head == fact]
    for r in mine:
        if semantics.holds(r.body, state):
            return r, []
    return None, [(r, semantics.unsatisfied(r.body, state)) for r in mine]
