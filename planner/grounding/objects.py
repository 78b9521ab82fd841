"""Objects by type: the universe a schema's variables range over.

PDDL types form a hierarchy rooted at ``object``; a type may have several
parents (``t - (either a b)``) and an object or parameter may be declared
``(either t1 t2)``.  An object belongs to its declared types and to all of
their ancestors.  This module computes, once per task, every object with all
its types and, per type, the sorted objects of that type, so that grounding
never walks the hierarchy again.
"""

from __future__ import annotations

from dataclasses import dataclass

from planner.pddl.model import OBJECT, Domain, Problem


def type_ancestors(domain: Domain) -> dict[str, tuple[str, ...]]:
    """Each declared (or mentioned) type -> itself and all its ancestors.

    The order is the type first, then breadth-first ancestors, ``object``
    last; a cyclic declaration cannot loop (each type is visited once).
    """
    parents: dict[str, tuple[str, ...]] = {OBJECT: ()}
    for decl in domain.types:
        old = parents.get(decl.name, ())
        parents[decl.name] = old + tuple(p for p in decl.parents if p not in old)
    for decl in domain.types:
        for p in decl.parents:
            parents.setdefault(p, (OBJECT,) if p != OBJECT else ())
    result: dict[str, tuple[str, ...]] = {}
    for t in parents:
        seen = [t]
        frontier = [t]
        while frontier:
            nxt = []
            for u in frontier:
                for p in parents.get(u, (OBJECT,)):
                    if p not in seen:
                        seen.append(p)
                        nxt.append(p)
            frontier = nxt
        if OBJECT in seen:
            seen.remove(OBJECT)
        seen.append(OBJECT)
        result[t] = tuple(seen)
    return result


@dataclass(frozen=True)
class ObjectTable:
    """Every object with its types, and the objects of every type.

    Attributes
    ----------
    objects: tuple[(name, types)], sorted by name; types lists the declared
        types first, then their ancestors, ``object`` last.
    by_type: dict type -> sorted tuple of object names of that type.
    """

    objects: tuple[tuple[str, tuple[str, ...]], ...]
    by_type: dict[str, tuple[str, ...]]
    types_of: dict[str, tuple[str, ...]]

    def of_types(self, types: tuple[str, ...]) -> tuple[str, ...]:
        """Objects of any of ``types`` (an ``either`` list), sorted."""
        if len(types) == 1:
            return self.by_type.get(types[0], ())
        names: set[str] = set()
        for t in types:
            names.update(self.by_type.get(t, ()))
        return tuple(sorted(names))


def build_objects(domain: Domain, problem: Problem) -> ObjectTable:
    """The object table of a problem: its objects plus the domain constants."""
    ancestors = type_ancestors(domain)
    declared: dict[str, list[str]] = {}
    for item in domain.constants + problem.objects:
        own = declared.setdefault(item.name, [])
        for t in item.types or (OBJECT,):
            if t not in own:
                own.append(t)
    types_of: dict[str, tuple[str, ...]] = {}
    for name, own in declared.items():
        full: list[str] = list(own)
        for t in own:
            for a in ancestors.get(t, (t, OBJECT)):
                if a not in full:
                    full.append(a)
        if OBJECT in full:
            full.remove(OBJECT)
        full.append(OBJECT)
        types_of[name] = tuple(full)
    by_type_sets: dict[str, list[str]] = {}
    for name in sorted(types_of):
        for t in types_of[name]:
            by_type_sets.setdefault(t, []).append(name)
    by_type = {t: tuple(v) for t, v in by_type_sets.items()}
    objects = tuple((name, types_of[name]) for name in sorted(types_of))
    return ObjectTable(objects, by_type, types_of)
