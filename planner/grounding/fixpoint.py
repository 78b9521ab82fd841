"""Relaxed reachability that grounds as it goes: a semi-naive join fixpoint.

Grounding every binding that the static predicates allow and only then
asking which ones can fire is hopeless when a schema joins several *dynamic*
atoms: depots' ``Lift(?x - hoist ?y - crate ?z - surface ?p - place)`` has
``hoists x crates x surfaces x places`` static bindings but only the few
where ``(at ?x ?p)``, ``(at ?y ?p)`` and ``(on ?y ?z)`` can all become true.
Fast Downward's translator answers this with a Datalog program whose rules
are the schemas; this module does the same, directly:

* each schema is a :class:`Rule` whose body is its positive precondition
  atoms (static or dynamic, at any time point), each argument a parameter
  position or a constant; negative and numeric conditions are left out, so
  the rule over-approximates when the schema can apply;
* a binding is produced only when every body atom is a reached fact: it is
  the join of the body against the reached facts, indexed by predicate and
  by the argument positions a join step knows (:class:`FactStore`);
* semi-naive: when a fact is reached, only the bindings that use it are
  joined, by matching it against each body atom with its predicate and
  joining the other atoms against everything reached so far.  A binding is
  thus found when the last of its body facts is reached, never before;
* each new binding is handed to ``produce``, which builds its candidate
  actions with their exact relaxed preconditions and adds; a candidate fires
  when all its preconditions are reached, and its adds are reached facts.

Pseudocode::

    reached := static and initial facts
    for each rule: bindings from the full join          -> candidates
    loop until nothing changes:
        fire a candidate whose preconditions are reached -> its adds queued
        or reach a queued fact f: wake the candidates waiting for f, and
           for each body atom that f matches: join the rest -> candidates

The result does not depend on the order of these steps (it is the least
fixpoint); the steps themselves follow lists, never set iteration, so the
order, and so which limit error is raised first, is the same in every run.
"""

from __future__ import annotations

import itertools
from collections import deque
from dataclasses import dataclass
from typing import Callable, Iterable, Sequence

Fact = tuple  # (predicate, args)
Spec = tuple  # per argument: int = parameter position, str = constant


class FactStore:
    """Reached facts by predicate, with indexes on argument positions.

    ``lookup(pred, positions, values)`` returns the argument tuples of the
    facts of ``pred`` whose ``positions`` hold ``values``.  An index is built
    the first time a join asks for it and kept up to date by :meth:`add`.
    """

    def __init__(self) -> None:
        self._rows: dict[str, list[tuple[str, ...]]] = {}
        self._indexes: dict[str, list[tuple[tuple[int, ...], dict]]] = {}

    def add(self, pred: str, args: tuple[str, ...]) -> None:
        """Insert a fact (the caller makes sure it is new)."""
        self._rows.setdefault(pred, []).append(args)
        for positions, index in self._indexes.get(pred, ()):
            index.setdefault(tuple([args[p] for p in positions]), []).append(args)

    def size(self, pred: str) -> int:
        return len(self._rows.get(pred, ()))

    def rows(self, pred: str) -> list[tuple[str, ...]]:
        return self._rows.setdefault(pred, [])

    def index(self, pred: str, positions: tuple[int, ...]) -> dict:
        """The index of ``pred`` on ``positions``: values -> argument tuples."""
        for have, index in self._indexes.get(pred, ()):
            if have == positions:
                return index
        index: dict = {}
        for args in self.rows(pred):
            if len(args) > max(positions):
                index.setdefault(tuple([args[p] for p in positions]), []).append(args)
        self._indexes.setdefault(pred, []).append((positions, index))
        return index


@dataclass(frozen=True)
class Rule:
    """A schema as the fixpoint sees it.

    Attributes
    ----------
    n_params: the number of parameters; a binding is a tuple of that length.
    atoms: the body, ``(predicate, spec)`` per positive atom.
    dynamic: per body atom, whether its predicate can be added by an action
        (only those are matched against newly reached facts).
    domains: per parameter, the set of values it may take (its type after
        static filtering).
    free: the parameters in no body atom, with their values in order.
    accept: the remaining test of a full binding (negative static literals,
        equality), or None.
    """

    n_params: int
    atoms: tuple[tuple[str, Spec], ...]
    dynamic: tuple[bool, ...]
    domains: tuple[frozenset[str], ...]
    free: tuple[tuple[int, tuple[str, ...]], ...]
    accept: Callable[[tuple[str, ...]], bool] | None = None


# a join step: predicate, known positions, their sources (parameter position
# or constant), (position, parameter) newly bound, (position, parameter)
# that must equal a value bound earlier in the same atom
_Step = tuple


def _plan(rule: Rule, first: int | None, store: FactStore) -> tuple[_Step, ...]:
    """Join steps for the body atoms other than ``first`` (whose parameters
    are bound already), most constrained atom first."""
    bound: set[int] = set()
    if first is not None:
        bound.update(x for x in rule.atoms[first][1] if x.__class__ is int)
    todo = [i for i in range(len(rule.atoms)) if i != first]
    steps = []
    while todo:
        def score(i: int):
            spec = rule.atoms[i][1]
            known = sum(1 for x in spec if x.__class__ is str or x in bound)
            return (known == len(spec), known, -store.size(rule.atoms[i][0]), -i)
        best = max(todo, key=score)
        todo.remove(best)
        pred, spec = rule.atoms[best]
        key_pos, key_src, new, same = [], [], [], []
        local: set[int] = set()
        for j, x in enumerate(spec):
            if x.__class__ is str or x in bound:
                key_pos.append(j)
                key_src.append(x)
            elif x in local:
                same.append((j, x))
            else:
                new.append((j, x))
                local.add(x)
        bound |= local
        steps.append((pred, tuple(key_pos), tuple(key_src), tuple(new), tuple(same)))
    return tuple(steps)


def _match(spec: Spec, args: tuple[str, ...], assign: list, domains) -> bool:
    """Bind the parameters of ``spec`` to ``args`` (a fact of its predicate)."""
    if len(args) != len(spec):
        return False
    for x, v in zip(spec, args):
        if x.__class__ is str:
            if x != v:
                return False
        elif assign[x] is None:
            if v not in domains[x]:
                return False
            assign[x] = v
        elif assign[x] != v:
            return False
    return True


def _join(rule: Rule, steps: tuple[_Step, ...], store: FactStore, assign: list,
          emit: Callable[[tuple[str, ...]], None]) -> None:
    """Extend ``assign`` through ``steps``; ``emit`` every full binding.

    Module-level functions, not nested closures: a recursive closure is a
    reference cycle, which would keep the whole grounding alive until the
    cyclic collector (paused while grounding) runs.
    """
    if not steps:
        _finish(rule, assign, emit)
        return
    tables = [store.index(pred, kp) if kp else None for pred, kp, _, _, _ in steps]
    rows = [store.rows(pred) for pred, _, _, _, _ in steps]
    _extend(0, (steps, tables, rows, rule, assign, emit))


def _extend(k: int, job: tuple) -> None:
    """Join step ``k`` (of at least one) and the ones after it."""
    steps, tables, rows, rule, assign, emit = job
    last = k == len(steps) - 1
    domains = rule.domains
    _, kp, ks, new, same = steps[k]
    table = tables[k]
    if table is None:
        matches = rows[k]
    else:
        matches = table.get(tuple([x if x.__class__ is str else assign[x] for x in ks]), ())
    width = len(kp) + len(new) + len(same)
    for args in matches:
        if len(args) != width:
            continue
        ok = True
        for j, x in new:
            v = args[j]
            if v not in domains[x]:
                ok = False
                break
            assign[x] = v
        if ok:
            for j, x in same:
                if args[j] != assign[x]:
                    ok = False
                    break
            if ok:
                if last:
                    _finish(rule, assign, emit)
                else:
                    _extend(k + 1, job)
    for _, x in new:
        assign[x] = None


def _finish(rule: Rule, assign: list, emit: Callable[[tuple[str, ...]], None]) -> None:
    """Emit the bindings of ``assign`` with the parameters in no body atom
    taken from their domains, when they pass the rule's remaining test."""
    accept = rule.accept
    if accept is None and not rule.free:
        emit(tuple(assign))
    elif rule.free:
        positions = [p for p, _ in rule.free]
        for combo in itertools.product(*(vals for _, vals in rule.free)):
            for p, v in zip(positions, combo):
                assign[p] = v
            binding = tuple(assign)
            if accept is None or accept(binding):
                emit(binding)
        for p in positions:
            assign[p] = None
    else:
        binding = tuple(assign)
        if accept is None or accept(binding):
            emit(binding)


def relaxed_fixpoint(rules: Sequence[Rule | None],
                     static_facts: Iterable[Fact], init_facts: Iterable[Fact],
                     produce: Callable[[int, tuple[str, ...]], list],
                     produce_batch: Callable[[int, list[tuple[str, ...]]], list[Fact]]
                     | None = None, batched: Sequence[bool] = ()):
    """Ground and reach together; see the module docstring.

    Parameters
    ----------
    rules:
        One rule per schema (None for a schema that can never apply).
    static_facts, init_facts:
        The facts true initially, never changed and changeable.
    produce:
        ``produce(schema, binding)`` -> a list of ``(candidate, preconditions,
        adds)``: the facts that must be reached before the candidate fires,
        and those it adds.  Called once per binding.
    produce_batch, batched:
        For the schemas marked in ``batched`` (the bulk form, :mod:`bulk`),
        ``produce_batch(schema, bindings)`` is called instead, once per join
        with the new bindings it found, and returns the facts their
        candidates add (in the order ``produce`` would give them): those
        candidates fire at once, their preconditions being body atoms.

    Returns
    -------
    (candidates, fired, reached)
        Every candidate built by ``produce``, in the order built; whether
        each fired; the set of reached dynamic facts (initial ones included).
    """
    store = FactStore()
    for pred, args in static_facts:
        store.add(pred, args)
    init_list = [f for f in init_facts]
    init_list.sort()
    q = _Queue()
    for f in init_list:
        if f not in q.reached:
            q.reached.add(f)
            store.add(*f)
    q.known = set(q.reached)
    seen: list[set] = [set() for _ in rules]
    pending: list[list] = [[] for _ in rules]
    batch = [bool(b) for b in batched] + [False] * (len(rules) - len(batched))
    emits = [_collector(seen[si], pending[si]) if batch[si] else _emitter(si, seen[si], produce, q)
             for si in range(len(rules))]

    def join(si: int, steps: tuple[_Step, ...], assign: list) -> None:
        _join(rules[si], steps, store, assign, emits[si])
        if pending[si]:
            adds = produce_batch(si, pending[si])
            pending[si].clear()
            if adds:
                q.ready.append(adds)

    # delta plans: predicate -> [(schema, atom index, spec, steps)]
    by_pred: dict[str, list] = {}
    for si, rule in enumerate(rules):
        if rule is None:
            continue
        join(si, _plan(rule, None, store), [None] * rule.n_params)
        for ai, (pred, spec) in enumerate(rule.atoms):
            if rule.dynamic[ai]:
                by_pred.setdefault(pred, []).append((si, spec, _plan(rule, ai, store)))
    _drain(q, store, rules, by_pred, join)
    return q.cands, q.fired, q.reached


class _Queue:
    """The fixpoint's state: the facts reached, and known (reached or
    queued), the candidates built with their adds and how many of their
    preconditions are missing, and what is ready to fire."""

    __slots__ = ("reached", "known", "facts", "cands", "adds_of", "fired", "missing",
                 "waiting", "ready")

    def __init__(self) -> None:
        self.reached: set[Fact] = set()
        self.known: set[Fact] = set()
        self.facts: deque[Fact] = deque()
        self.cands: list = []
        self.adds_of: list = []
        self.fired: list[bool] = []
        self.missing: list[int] = []
        self.waiting: dict[Fact, list[int]] = {}
        self.ready: deque = deque()     # candidate numbers, or the adds of a batch (a list)


def _collector(seen_s: set, pending_s: list) -> Callable[[tuple[str, ...]], None]:
    """A batched schema's new bindings, kept for ``produce_batch``."""
    def collect(binding: tuple[str, ...]) -> None:
        if binding not in seen_s:
            seen_s.add(binding)
            pending_s.append(binding)
    return collect


def _emitter(si: int, seen_s: set, produce: Callable, q: _Queue
             ) -> Callable[[tuple[str, ...]], None]:
    """A schema's new bindings, each built by ``produce`` into candidates
    that wait for their missing preconditions."""
    cands, adds_of, fired, missing = q.cands, q.adds_of, q.fired, q.missing
    waiting, ready, reached = q.waiting, q.ready, q.reached

    def emit(binding: tuple[str, ...]) -> None:
        if binding in seen_s:
            return
        seen_s.add(binding)
        for cand, pre, adds in produce(si, binding):
            ci = len(cands)
            cands.append(cand)
            adds_of.append(adds)
            fired.append(False)
            need = [f for f in pre if f not in reached]
            missing.append(len(need))
            if need:
                for f in need:
                    waiting.setdefault(f, []).append(ci)
            else:
                ready.append(ci)
    return emit


def _drain(q: _Queue, store: FactStore, rules: Sequence[Rule | None], by_pred: dict,
           join: Callable[[int, tuple, list], None]) -> None:
    """Fire ready candidates and reach queued facts (joining the bindings
    each new fact completes) until neither is left."""
    ready, known, fact_queue, fired, adds_of = q.ready, q.known, q.facts, q.fired, q.adds_of
    while ready or fact_queue:
        if ready:
            ci = ready.popleft()
            if ci.__class__ is list:
                for f in ci:
                    if f not in known:
                        known.add(f)
                        fact_queue.append(f)
                continue
            if fired[ci]:
                continue
            fired[ci] = True
            for f in adds_of[ci]:
                if f not in known:
                    known.add(f)
                    fact_queue.append(f)
            adds_of[ci] = None      # needed no more: freed as the fixpoint runs
            continue
        f = fact_queue.popleft()
        q.reached.add(f)
        pred, args = f
        store.add(pred, args)
        for ci in q.waiting.pop(f, ()):
            q.missing[ci] -= 1
            if q.missing[ci] == 0:
                ready.append(ci)
        for si, spec, steps in by_pred.get(pred, ()):
            rule = rules[si]
            assign = [None] * rule.n_params
            if _match(spec, args, assign, rule.domains):
                join(si, steps, assign)
