"""Grounding driven by relaxed reachability: a binding is built only when its
positive precondition facts can all be reached.

The depots-like domain below joins several *dynamic* atoms per schema
(``(at ?x ?p) (at ?y ?p) (on ?y ?z)``): pruning on static predicates alone
would build every typed binding, most of which can never fire.  The result
is checked against a brute-force oracle written here: every typed binding,
then the relaxed-reachability fixpoint over sets of facts.
"""

from __future__ import annotations

import itertools

import pytest

from planner.errors import GroundingError
from planner.grounding import GroundingLimits, ground
from planner.grounding import bulk, grounder
from planner.pddl import model as M
from planner.pddl.parser import parse_domain, parse_problem
from tests.conftest import ROOT
from tests.grounding.grounding_builders import AND, action, add, atom, domain, problem

DEPOTS = (ROOT / "domains" / "depots-like.pddl").read_text()


def depots_problem(places: int, trucks: int, crates: int) -> str:
    """One hoist and one pallet per place; crates stacked on the pallets of all
    places but the last, in turn; trucks spread over the same places."""
    ps = [f"depot{i}" for i in range(places)]
    init = [f"(at truck{t} depot{t % (places - 1)})" for t in range(trucks)]
    init += [f"(= (current_load truck{t}) 0) (= (load_limit truck{t}) 100)"
             for t in range(trucks)]
    init += ["(= (fuel-cost) 0)"]
    top = {}
    for i, p in enumerate(ps):
        init += [f"(at hoist{i} {p})", f"(available hoist{i})", f"(at pallet{i} {p})"]
        top[i] = f"pallet{i}"
    for c in range(crates):
        i = c % (places - 1)
        init += [f"(at crate{c} {ps[i]})", f"(on crate{c} {top[i]})",
                 f"(= (weight crate{c}) {10 + c})"]
        top[i] = f"crate{c}"
    init += [f"(clear {s})" for s in top.values()]
    hoists = " ".join(f"hoist{i}" for i in range(places))
    pallets = " ".join(f"pallet{i}" for i in range(places))
    crate_names = " ".join(f"crate{c}" for c in range(crates))
    objects = (" ".join(ps) + " - depot " + " ".join(f"truck{t}" for t in range(trucks))
               + f" - truck {hoists} - hoist {pallets} - pallet {crate_names} - crate")
    return (f"(define (problem p) (:domain depots-like) (:objects {objects})\n"
            f"  (:init {' '.join(init)})\n  (:goal (on crate0 pallet{places - 2})))")


# ------------------------------------------------------------------ oracle
def _typed(obj_types: dict[str, tuple[str, ...]], types: tuple[str, ...]) -> list[str]:
    return sorted(o for o, own in obj_types.items() if any(t in own for t in types))


def _sub(a: M.Atom, b: dict[str, str]):
    return (a.predicate, tuple(b[t.name] if isinstance(t, M.Variable) else t.name
                               for t in a.args))


def oracle(dom: M.Domain, prob: M.Problem, task) -> set[tuple[str, tuple[str, ...]]]:
    """Every typed binding, kept when its positive atoms are relaxed-reachable."""
    obj_types = dict(task.objects)
    ground_actions = []
    for s in dom.actions:
        pre = [p for p in s.precondition.parts if isinstance(p, M.Atom)] \
            if isinstance(s.precondition, M.And) else [s.precondition]
        adds = [e.atom for e in s.effects if isinstance(e, M.AddEffect)]
        for combo in itertools.product(*(_typed(obj_types, p.types) for p in s.parameters)):
            b = dict(zip((p.name for p in s.parameters), combo))
            ground_actions.append(((s.name, combo), {_sub(a, b) for a in pre},
                                   {_sub(a, b) for a in adds}))
    reached = {_sub(a, {}) for a in prob.init}
    fired: set = set()
    changed = True
    while changed:
        changed = False
        for key, pre, adds in ground_actions:
            if key not in fired and pre <= reached:
                fired.add(key)
                reached |= adds
                changed = True
    return fired, len(ground_actions)


def test_depots_like_grounds_exactly_the_reachable_bindings(monkeypatch):
    built = []
    real, real_batch = grounder.ground_binding, bulk.Block.keep

    def counting(s, args):
        built.append((s.name, args))
        return real(s, args)

    def counting_batch(block, bindings):    # the bulk form: a join's bindings at once
        built.extend((block.form.schema.name, args) for args in bindings)
        return real_batch(block, bindings)

    monkeypatch.setattr(grounder, "ground_binding", counting)
    monkeypatch.setattr(bulk.Block, "keep", counting_batch)
    dom = parse_domain(DEPOTS)
    prob = parse_problem(depots_problem(places=4, trucks=2, crates=5), domain=dom)
    task = ground(dom, prob)
    expected, typed_bindings = oracle(dom, prob, task)
    got = {(a.name, a.args) for a in task.actions}
    assert got == expected
    # hoists never move: no lift by hoist0 anywhere but at depot0
    assert {a.args[3] for a in task.actions if a.name == "lift" and a.args[0] == "hoist0"} \
        == {"depot0"}
    assert ("drive", ("truck0", "depot0", "depot3")) in got
    # only reachable bindings were built (each once), not every typed one
    assert len(built) == len(set(built)) == len(task.actions)
    assert (typed_bindings, len(task.actions)) == (1792, 412)
    lift = task.actions[[a.label for a in task.actions].index(
        "(lift hoist0 crate4 crate0 depot0)")]
    assert sorted(task.fact_name(int(i)) for i in lift.start.pos) == [
        "(at crate4 depot0)", "(at hoist0 depot0)", "(available hoist0)",
        "(clear crate4)", "(on crate4 crate0)"]
    (cond,) = task.actions[[a.label for a in task.actions].index(
        "(load hoist0 crate0 truck0 depot0)")].start.numeric
    assert cond.text == "(<= (+ (current_load truck0) 10) 100)"


def test_binding_needs_two_facts_reached_at_different_times():
    # (meet ?a ?b) needs (at ?a c) and (at ?b c): each mover reaches c on its
    # own, at another step; a parameter in no atom (?t) comes from its type
    d = domain("m", [
        action("go", "?m ?x ?y", AND(atom("at", "?m", "?x"), atom("road", "?x", "?y")),
               add("at", "?m", "?y")),
        action("meet", "?a ?b ?t", AND(atom("at", "?a", "c"), atom("at", "?b", "c"),
                                       atom("mover", "?a"), atom("mover", "?b"),
                                       M.Not(atom("=", "?a", "?b"))),
               add("met", "?a", "?b", "?t")),
        action("loop", "?m", atom("at", "?m", "?m"), add("looped", "?m")),
    ], predicates=("at", "road", "mover", "met", "looped"))
    p = problem("p", "m1 m2 a b c", [
        atom("mover", "m1"), atom("mover", "m2"), atom("at", "m1", "a"),
        atom("at", "m2", "b"), atom("road", "a", "b"), atom("road", "b", "c")],
        AND(atom("met", "m1", "m2", "a")))
    task = ground(d, p)
    meets = sorted(a.args for a in task.actions if a.name == "meet")
    assert meets == [(x, y, t) for x, y in (("m1", "m2"), ("m2", "m1"))
                     for t in ("a", "b", "c", "m1", "m2")]
    # a repeated variable in one atom: (at ?m ?m) is never reached
    assert not any(a.name == "loop" for a in task.actions)


def test_action_limit_names_the_schema_with_most_candidates():
    dom = parse_domain(DEPOTS)
    prob = parse_problem(depots_problem(places=4, trucks=2, crates=5), domain=dom)
    # 412 actions in all, 180 of them lifts
    with pytest.raises(GroundingError, match="from schema 'lift'.*max_actions=300") as err:
        ground(dom, prob, GroundingLimits(max_actions=300))
    lift_line = next(i for i, line in enumerate(DEPOTS.splitlines(), 1) if "(:action lift" in line)
    assert err.value.span.line == lift_line and err.value.context == ("action 'lift'",)
