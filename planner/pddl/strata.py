"""Stratification of derived predicates (PDDL 2.2).

A derived predicate is defined by its rules; a rule may use another derived
predicate positively (the two may then depend on each other: a reachability
relation defined through itself) or negatively (then the other must be fully
known first).  A *stratification* numbers the derived predicates so that a
rule for ``p`` uses ``q`` positively only when ``stratum(q) <= stratum(p)``
and negatively only when ``stratum(q) < stratum(p)``.  Evaluating stratum 0 to
its fixpoint, then stratum 1, ... gives the semantics of PDDL 2.2 (the same
construction as stratified Datalog; Fast Downward's translator and VAL do
the same).  A set of rules with a negative cycle (``p`` needs ``not q`` and
``q`` needs ``p``) has none and is refused.

Polarity is read through the formula as written: ``not`` flips it, the
antecedent of ``imply`` flips it; an occurrence under both polarities (as in
``(imply (p) (p))``) counts as negative.

Algorithm (the classic one)::

    stratum[p] := 0 for every derived p
    repeat until nothing changes:
        for each rule  p :- ... q+ ... not r ...:
            stratum[p] := max(stratum[p], stratum[q], stratum[r] + 1)
        a stratum above the number of derived predicates means a negative cycle
"""

from __future__ import annotations

from planner.errors import PDDLSemanticError
from planner.pddl import model as m

__all__ = ["derived_strata", "uses"]


def uses(f: m.Formula, positive: bool = True, out: dict[str, set[bool]] | None = None
         ) -> dict[str, set[bool]]:
    """predicate -> the polarities (True positive) it occurs with in ``f``."""
    out = {} if out is None else out
    if isinstance(f, m.Atom):
        out.setdefault(f.predicate, set()).add(positive)
    elif isinstance(f, m.Not):
        uses(f.arg, not positive, out)
    elif isinstance(f, (m.And, m.Or)):
        for p in f.parts:
            uses(p, positive, out)
    elif isinstance(f, m.Imply):
        uses(f.antecedent, not positive, out)
        uses(f.consequent, positive, out)
    elif isinstance(f, (m.Exists, m.Forall)):
        uses(f.body, positive, out)
    return out


def derived_strata(domain: m.Domain) -> dict[str, int]:
    """The stratum of every derived predicate of ``domain`` (0 upwards).

    Raises
    ------
    PDDLSemanticError
        At a rule on a negative cycle, naming the predicates of the cycle.
    """
    heads = {r.predicate for r in domain.derived}
    deps = [(r, {q: pol for q, pol in uses(r.body).items() if q in heads})
            for r in domain.derived]
    stratum = dict.fromkeys(sorted(heads), 0)
    limit = len(heads)
    changed = True
    while changed:
        changed = False
        for rule, used in deps:
            p = rule.predicate
            for q, pol in used.items():
                need = stratum[q] + (1 if False in pol else 0)
                if need > stratum[p]:
                    stratum[p] = need
                    changed = True
                    if need > limit:
                        raise _cycle_error(rule, deps, heads)
    return stratum


def _cycle_error(rule: m.DerivedRule, deps, heads: set[str]) -> PDDLSemanticError:
    """The error for a negative cycle: find one, name it, point at a rule on it."""
    edges: dict[str, list[tuple[str, bool, m.DerivedRule]]] = {}
    for r, used in deps:
        for q, pol in used.items():
            edges.setdefault(r.predicate, []).append((q, False in pol, r))

    def path(src: str, dst: str) -> list[str] | None:
        seen, todo = {src}, [(src, [src])]
        while todo:
            node, trail = todo.pop()
            if node == dst:
                return trail
            for q, _, _ in edges.get(node, ()):
                if q not in seen:
                    seen.add(q)
                    todo.append((q, trail + [q]))
        return None

    for r, used in deps:                      # a negative edge p -> q with q ->* p
        for q, pol in used.items():
            if False in pol:
                back = path(q, r.predicate)
                if back is not None:
                    cycle = " -> ".join([r.predicate] + back)
                    return PDDLSemanticError(
                        f"derived predicate '{r.predicate}' depends negatively on '{q}', "
                        f"which depends on it again ({cycle}): the rules cannot be stratified",
                        r.span, (f"derived predicate '{r.predicate}'",),
                        "a derived predicate may not depend on its own negation")
    return PDDLSemanticError(f"the rules of derived predicate '{rule.predicate}' cannot be "
                             "stratified", rule.span, (f"derived predicate '{rule.predicate}'",))
