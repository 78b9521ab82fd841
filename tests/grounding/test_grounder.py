"""Grounding of small, code-built models whose result can be checked by hand."""

from __future__ import annotations

import math

import numpy as np
import pytest

from tests.grounding.grounding_builders import (AND, OR, action, add, atom, blocks_domain, blocks_problem,
                                dele, domain, fluent, neg, num, params, problem)
from planner.errors import GroundingError, SourceSpan
from planner.grounding import GroundingLimits, ground
from planner.grounding import semantics as S
from planner.grounding.task import DURATION, TOTAL_TIME
from planner.pddl import model as M


def names(task, cond_ids) -> list[str]:
    return sorted(task.fact_name(int(i)) for i in cond_ids)


def labels(task) -> list[str]:
    return [a.label for a in task.actions]


def run_plan(task, steps):
    """Execute a sequential plan with the semantics oracle; the final state."""
    index = task.action_index()
    state = S.State(task.init.copy(), task.init_values.copy())
    for name, *args in steps:
        variants = index[(name, tuple(args))]
        applicable = [i for i in variants if S.holds(task.actions[i].start, state)]
        assert applicable, f"({name} {' '.join(args)}) is not applicable"
        state = S.apply(task.actions[applicable[0]].start_effect, state)
    return state


# ------------------------------------------------------------------ STRIPS
def test_blocks_instance1_has_exactly_the_reachable_actions():
    task = ground(blocks_domain(), blocks_problem())
    blocks = ["a", "b", "c", "d"]
    expected = sorted(
        [f"(pick-up {x})" for x in blocks] + [f"(put-down {x})" for x in blocks]
        + [f"(stack {x} {y})" for x in blocks for y in blocks]
        + [f"(unstack {x} {y})" for x in blocks for y in blocks])
    assert sorted(labels(task)) == expected
    assert task.num_facts == 16 + 4 + 4 + 4 + 1
    assert task.num_fluents == 0
    assert [o for o, _ in task.objects] == blocks
    assert dict(task.objects)["a"] == ("block", "object")
    stack = task.actions[labels(task).index("(stack a b)")]
    assert names(task, stack.start.pos) == ["(clear b)", "(holding a)"]
    assert names(task, stack.start_effect.add) == ["(clear a)", "(handempty)", "(on a b)"]
    assert names(task, stack.start_effect.delete) == ["(clear b)", "(holding a)"]
    assert stack.schema == task.schemas.index("stack")
    assert task.schemas == ("pick-up", "put-down", "stack", "unstack")
    assert task.schema_parameters[2] == (("?x", ("block",)), ("?y", ("block",)))
    assert not task.durative and task.metric is None


def test_blocks_known_plan_reaches_the_goal_with_the_grounded_semantics():
    task = ground(blocks_domain(), blocks_problem())
    plan = [("pick-up", "b"), ("stack", "b", "a"), ("pick-up", "c"), ("stack", "c", "b"),
            ("pick-up", "d"), ("stack", "d", "c")]
    state = run_plan(task, plan)
    assert S.holds_any(task.goal, state)
    assert not S.holds_any(task.goal, run_plan(task, plan[:-1]))


def test_actions_facts_and_fluents_are_sorted_by_name():
    task = ground(blocks_domain(), blocks_problem())
    assert list(task.facts) == sorted(task.facts)
    keys = [(a.name, a.args) for a in task.actions]
    assert keys == sorted(keys)
    for a in task.actions:
        for arr in (a.start.pos, a.start_effect.add, a.start_effect.delete):
            assert arr.dtype == np.int32 and list(arr) == sorted(arr)


def test_reachability_drops_an_action_that_needs_an_unreachable_fact():
    d = domain("r", [
        action("go", "?a ?b", AND(atom("at", "?a"), atom("link", "?a", "?b")),
               dele("at", "?a"), add("at", "?b")),
        action("fly", "?a", AND(atom("at", "?a"), atom("has-wings")), add("flown", "?a")),
        action("shoot", "?a", AND(atom("at", "?a"), neg("broken")), add("shot", "?a")),
    ], predicates=("at", "link", "has-wings", "flown", "broken", "shot"))
    d = M.Domain(d.name, d.requirements, d.types, d.constants, d.predicates, d.functions,
                 d.actions + (action("repair", "", atom("broken"), dele("broken")),
                              action("grow", "", atom("flown", "x"), add("has-wings"))))
    p = problem("p", "x y z", [atom("at", "x"), atom("link", "x", "y")],
                AND(atom("at", "y"), atom("flown", "z")))
    task = ground(d, p)
    # z unreachable; fly needs has-wings which only grow (needing flown x) adds
    assert labels(task) == ["(go x y)", "(shoot x)", "(shoot y)"]
    # (broken) can never be true: the negative precondition folds away
    shoot = task.actions[1]
    assert len(shoot.start.neg) == 0
    # the unreachable goal fact is still representable
    assert "(flown z)" in [task.fact_name(i) for i in range(task.num_facts)]
    assert names(task, task.goal[0].pos) == ["(at y)", "(flown z)"]
    # static link folded away, but listed for explanations
    assert all(p != "link" for p, _ in task.facts)
    assert task.static_facts == ("(link x y)",)


def test_at_end_condition_achieved_by_own_start_effect_is_not_required_first():
    d = M.Domain("t", ("durative-actions",), (), (), (), (), (
        M.DurativeAction("work", params("?x"), (M.DurationConstraint("=", num(1)),),
                         (M.TimedFormula("end", atom("busy", "?x")),),
                         (M.TimedEffect("start", add("busy", "?x")),
                          M.TimedEffect("end", add("done", "?x")))),))
    task = ground(d, problem("p", "a", [], atom("done", "a")))
    assert labels(task) == ["(work a)"]
    assert task.durative and task.actions[0].durative


# ------------------------------------------------------------------- types
def test_inherited_and_either_types():
    d = domain("v", [
        action("drive", "?v - vehicle ?p - (either depot city)", None, add("visited", "?v", "?p")),
        action("honk", "?t - truck", None, add("honked", "?t")),
    ], predicates=("visited", "honked"),
        types=[("truck", "vehicle"), ("plane", "vehicle"), ("vehicle", "object"),
               ("depot", "place"), ("city", "place"), ("store", "place|building")],
        constants="hq - depot")
    p = problem("p", "t1 - truck p1 - plane c1 - city s1 - store x - (either truck city)",
                [], AND())
    task = ground(d, p)
    objs = dict(task.objects)
    assert objs["t1"] == ("truck", "vehicle", "object")
    assert objs["hq"] == ("depot", "place", "object")
    assert objs["s1"] == ("store", "place", "building", "object")
    assert objs["x"][:2] == ("truck", "city") and "vehicle" in objs["x"]
    assert sorted(labels(task)) == sorted(
        f"(drive {v} {q})" for v in ("p1", "t1", "x") for q in ("c1", "hq", "x")
    ) + ["(honk t1)", "(honk x)"]


# -------------------------------------------------------------- equality, ADL
def test_equality_is_evaluated_and_prunes_bindings():
    d = domain("e", [action("swap", "?a ?b", neg("=", "?a", "?b"), add("swapped", "?a", "?b"))],
               predicates=("swapped",))
    task = ground(d, problem("p", "x y z", [], AND()))
    assert len(task.actions) == 6
    assert all(a.args[0] != a.args[1] for a in task.actions)


def adl_domain() -> M.Domain:
    # (:action paint :parameters (?r)
    #   :precondition (and (imply (wet ?r) (dry-allowed))
    #                      (or (has-brush) (has-roller))
    #                      (forall (?t - tool) (clean ?t))
    #                      (exists (?c - can) (full ?c)))
    #   :effect (and (painted ?r)
    #                (forall (?t - tool) (not (clean ?t)))
    #                (when (wet ?r) (smudged ?r))))
    pre = AND(M.Imply(atom("wet", "?r"), atom("dry-allowed")),
              OR(atom("has-brush"), atom("has-roller")),
              M.Forall(params("?t - tool"), atom("clean", "?t")),
              M.Exists(params("?c - can"), atom("full", "?c")))
    eff = (add("painted", "?r"),
           M.ForallEffect(params("?t - tool"), (dele("clean", "?t"),)),
           M.ConditionalEffect(atom("wet", "?r"), (add("smudged", "?r"),)))
    switch = (action("wet-it", "?r - room", None, add("wet", "?r")),
              action("allow", "", None, add("dry-allowed")),
              action("get-brush", "", None, add("has-brush")),
              action("get-roller", "", None, add("has-roller")),
              action("wash", "?t - tool", None, add("clean", "?t")),
              action("fill", "?c - can", None, add("full", "?c")))
    return domain("adl", (action("paint", "?r - room", pre, *eff),) + switch,
                  types=[("room", "object"), ("tool", "object"), ("can", "object")])


def test_adl_conditions_expand_as_by_hand():
    p = problem("p", "r1 - room t1 t2 - tool c1 c2 - can", [], atom("painted", "r1"))
    task = ground(adl_domain(), p)
    variants = [a for a in task.actions if a.name == "paint"]
    # (not wet or dry-allowed) x (brush or roller) x (full c1 or full c2): 8 variants
    got = sorted((tuple(names(task, a.start.pos)), tuple(names(task, a.start.neg)))
                 for a in variants)
    expected = []
    for imp in (("neg", "(wet r1)"), ("pos", "(dry-allowed)")):
        for tool in ("(has-brush)", "(has-roller)"):
            for can in ("(full c1)", "(full c2)"):
                pos = ["(clean t1)", "(clean t2)", tool, can]
                negs = []
                (pos if imp[0] == "pos" else negs).append(imp[1])
                expected.append((tuple(sorted(pos)), tuple(sorted(negs))))
    assert got == sorted(expected)
    assert all(a.args == ("r1",) for a in variants)
    eff = variants[0].start_effect
    assert names(task, eff.add) == ["(painted r1)"]
    assert names(task, eff.delete) == ["(clean t1)", "(clean t2)"]
    (ce,) = eff.conditional
    assert len(ce.condition) == 1 and names(task, ce.condition[0].pos) == ["(wet r1)"]
    assert names(task, ce.effect.add) == ["(smudged r1)"]


def test_conditional_effect_applies_only_when_its_condition_holds():
    p = problem("p", "r1 - room t1 - tool c1 - can",
                [atom("has-brush"), atom("clean", "t1"), atom("full", "c1")],
                atom("painted", "r1"))
    task = ground(adl_domain(), p)
    dry = run_plan(task, [("paint", "r1")])
    assert not dry.facts[task.facts.index(("smudged", ("r1",)))]
    wet = run_plan(task, [("wet-it", "r1"), ("allow",), ("wash", "t1"), ("paint", "r1")])
    assert wet.facts[task.facts.index(("smudged", ("r1",)))]
    assert S.holds_any(task.goal, wet)


def test_static_condition_of_a_conditional_effect_is_folded():
    d = domain("c", [action("hit", "?x", None,
                            M.ConditionalEffect(atom("fragile", "?x"), (add("broken", "?x"),)),
                            M.ConditionalEffect(neg("fragile", "?x"), (add("dented", "?x"),)))],
               predicates=("fragile", "broken", "dented"))
    task = ground(d, problem("p", "glass rock", [atom("fragile", "glass")], AND()))
    by = {a.args[0]: a for a in task.actions}
    assert names(task, by["glass"].start_effect.add) == ["(broken glass)"]
    assert names(task, by["rock"].start_effect.add) == ["(dented rock)"]
    assert not by["glass"].start_effect.conditional


def test_disjunctive_goal_becomes_a_dnf():
    d = domain("g", [action("a", "?x", None, add("p", "?x"))], predicates=("p",))
    task = ground(d, problem("p", "x y", [], OR(atom("p", "x"), AND(atom("p", "x"),
                                                                     atom("p", "y")),
                                                 neg("p", "y"))))
    assert len(task.goal) == 2  # the middle term is absorbed by the first
    assert names(task, task.goal[0].pos) == ["(p x)"]
    assert names(task, task.goal[1].neg) == ["(p y)"]


# ------------------------------------------------------------------ numeric
def numeric_domain(value_expr=None) -> M.Domain:
    move = action(
        "move", "?v ?a ?b",
        AND(atom("at", "?v", "?a"), atom("road", "?a", "?b"),
            M.Comparison(">=", fluent("fuel", "?v"),
                         M.BinaryOp("*", num(2), fluent("dist", "?a", "?b")))),
        dele("at", "?v", "?a"), add("at", "?v", "?b"),
        M.NumericEffect("decrease", fluent("fuel", "?v"),
                        value_expr or M.BinaryOp("/", fluent("dist", "?a", "?b"), num(4))),
        M.NumericEffect("increase", fluent("total-cost"), fluent("dist", "?a", "?b")))
    return domain("n", [move], predicates=("at", "road"),
                  functions=("fuel", "dist", "total-cost"))


def numeric_problem() -> M.Problem:
    return problem("p", "car a b", [atom("at", "car", "a"), atom("road", "a", "b")],
                   M.Comparison(">", fluent("fuel", "car"), num(1)),
                   numeric_init=[(fluent("fuel", "car"), 10), (fluent("dist", "a", "b"), 3)],
                   metric=M.Metric("minimize", M.BinaryOp("+", fluent("total-cost"),
                                                          M.TotalTime())))


def test_numeric_conditions_and_effects_are_linear_with_statics_folded():
    task = ground(numeric_domain(), numeric_problem())
    assert task.fluents == (("fuel", ("car",)), ("total-cost", ()))
    assert task.init_values[0] == 10 and math.isnan(task.init_values[1])
    (a,) = task.actions
    (c,) = a.start.numeric
    assert c.op == ">=" and c.text == "(>= (fuel car) 6)"
    assert list(c.expr.index) == [0] and list(c.expr.coef) == [1.0] and c.expr.const == -6
    dec, inc = a.start_effect.numeric
    assert (dec.fluent, dec.op, dec.value.const, dec.text) == (0, "decrease", 0.75,
                                                               "(decrease (fuel car) 0.75)")
    assert dec.value.is_constant()
    assert (inc.fluent, inc.op, inc.value.const) == (1, "increase", 3.0)
    assert task.metric.sense == "minimize"
    assert sorted(task.metric.expr.index.tolist()) == [TOTAL_TIME, 1]
    (g,) = task.goal
    assert g.numeric[0].text == "(> (fuel car) 1)"
    after = run_plan(task, [("move", "car", "a", "b")])
    assert after.values[0] == pytest.approx(9.25)


def test_product_of_two_fluents_is_refused_with_its_span():
    span = SourceSpan("d.pddl", 12, 30)
    bad = M.BinaryOp("*", fluent("fuel", "?v"), fluent("fuel", "?v"), span=span)
    with pytest.raises(GroundingError, match="non-linear numeric expression") as err:
        ground(numeric_domain(bad), numeric_problem())
    assert err.value.span == span
    assert "move" in str(err.value)


def test_negated_comparison_flips_and_constant_comparison_folds():
    d = domain("n", [
        action("a", "?x", M.Not(M.Comparison("<", fluent("level", "?x"), num(3))),
               add("ok", "?x")),
        action("b", "?x", M.Comparison(">", fluent("size", "?x"), num(1)), add("big", "?x")),
        action("c", "?x", None, M.NumericEffect("increase", fluent("level", "?x"), num(1))),
    ], predicates=("ok", "big"), functions=("level", "size"))
    p = problem("p", "x y", [], AND(),
                numeric_init=[(fluent("size", "x"), 5), (fluent("size", "y"), 0)])
    task = ground(d, p)
    a = next(x for x in task.actions if x.name == "a")
    assert a.start.numeric[0].op == ">=" and a.start.numeric[0].expr.const == -3
    assert [x.label for x in task.actions if x.name == "b"] == ["(b x)"]
    assert next(x for x in task.actions if x.label == "(b x)").start.is_empty()
    assert all(math.isnan(v) for v in task.init_values)


def test_durative_conditions_effects_and_duration_expressions():
    d = M.Domain("t", ("durative-actions", "fluents"), (), (), (), (), (
        M.DurativeAction(
            "fly", params("?p - plane ?a ?b - place"),
            (M.DurationConstraint("=", M.BinaryOp("*", fluent("dist", "?a", "?b"),
                                                  fluent("slowness", "?p"))),),
            (M.TimedFormula("start", atom("at", "?p", "?a")),
             M.TimedFormula("all", neg("=", "?a", "?b")),
             M.TimedFormula("all", atom("ok", "?p")),
             M.TimedFormula("end", M.Comparison(">=", fluent("fuel", "?p"), M.DurationRef()))),
            (M.TimedEffect("start", dele("at", "?p", "?a")),
             M.TimedEffect("end", add("at", "?p", "?b")),
             M.TimedEffect("end", M.NumericEffect("decrease", fluent("fuel", "?p"),
                                                  M.DurationRef())))),
        M.DurativeAction("fix", params("?p - plane"), (M.DurationConstraint("=", num(2)),), (),
                         (M.TimedEffect("end", add("ok", "?p")),)),
    ))
    p = problem("p", "pl - plane x y - place", [atom("at", "pl", "x")], atom("at", "pl", "y"),
                numeric_init=[(fluent("dist", "x", "y"), 4), (fluent("dist", "y", "x"), 4),
                              (fluent("slowness", "pl"), 2.5), (fluent("fuel", "pl"), 50)])
    task = ground(d, p)
    assert labels(task) == ["(fix pl)", "(fly pl x y)", "(fly pl y x)"]
    fly = task.actions[1]
    assert fly.durative
    (dc,) = fly.duration
    assert dc.op == "=" and dc.value.is_constant() and dc.value.const == 10.0
    assert names(task, fly.start.pos) == ["(at pl x)"]
    assert names(task, fly.overall.pos) == ["(ok pl)"]
    (endc,) = fly.end.numeric
    assert sorted(endc.expr.index.tolist()) == [DURATION, 0]
    assert names(task, fly.start_effect.delete) == ["(at pl x)"]
    assert names(task, fly.end_effect.add) == ["(at pl y)"]
    (ne,) = fly.end_effect.numeric
    assert ne.value.index.tolist() == [DURATION]


# ------------------------------------------------------------------- limits
def test_candidate_limit_names_the_schema_before_enumerating():
    span = SourceSpan("d.pddl", 3, 4)
    wide = M.Action("wide", params("?a ?b ?c ?d ?e ?f"), M.And(()), (add("p", "?a"),),
                    span=span)
    d = domain("w", [wide], predicates=("p",))
    objs = " ".join(f"o{i}" for i in range(40))  # 40**6 = 4.1e9 bindings
    with pytest.raises(GroundingError, match="'wide'.*4,096,000,000") as err:
        ground(d, problem("p", objs, [], AND()))
    assert err.value.span == span


def test_action_and_fact_limits():
    with pytest.raises(GroundingError, match="'stack'.*max_actions"):
        ground(blocks_domain(), blocks_problem(), GroundingLimits(max_actions=20))
    with pytest.raises(GroundingError, match="29 facts.*'on' has 16"):
        ground(blocks_domain(), blocks_problem(), GroundingLimits(max_facts=10))


def test_dnf_limit():
    big = AND(*[OR(atom("p", f"o{i}"), atom("q", f"o{i}")) for i in range(12)])
    d = domain("x", [action("a", "", big, add("r")),
                     action("mk", "?x", None, add("p", "?x"), add("q", "?x"))],
               predicates=("p", "q", "r"))
    objs = " ".join(f"o{i}" for i in range(12))
    with pytest.raises(GroundingError, match="at least 1,024 disjuncts, more than the limit of 1,000"):
        ground(d, problem("p", objs, [], AND()), GroundingLimits(max_dnf_terms=1000))
    assert len(ground(d, problem("p", objs, [], AND())).actions) == 4096 + 12


def _timed_when(cond_time: str) -> M.Domain:
    ce = M.ConditionalEffect(M.And(()), (M.TimedEffect("end", add("q", "?x")),),
                             (M.TimedFormula(cond_time, atom("p", "?x")),))
    return M.Domain("t", ("durative-actions", "conditional-effects"), (), (), (), (), (
        M.DurativeAction("act", params("?x"), (M.DurationConstraint("=", num(1)),), (),
                         (ce,)),
        M.DurativeAction("mk", params("?x"), (M.DurationConstraint("=", num(1)),), (),
                         (M.TimedEffect("start", add("p", "?x")),))))


def test_durative_conditional_effect_at_the_time_of_its_effect():
    task = ground(_timed_when("end"), problem("p", "a", [], AND()))
    act = task.actions[0]
    assert act.label == "(act a)" and not act.start_effect.conditional
    (ce,) = act.end_effect.conditional
    assert names(task, ce.condition[0].pos) == ["(p a)"]
    assert names(task, ce.effect.add) == ["(q a)"]


def test_durative_conditional_effect_with_condition_at_another_time_is_refused():
    with pytest.raises(GroundingError, match="'at start' but whose effect happens"):
        ground(_timed_when("start"), problem("p", "a", [], AND()))


def test_candidate_estimate_accounts_for_static_joins():
    # 6 parameters over 40 objects, chained by a static successor relation:
    # 40 * 1**5 bindings, far under a limit that the plain product would break
    chain = AND(*[atom("next", f"?p{i}", f"?p{i + 1}") for i in range(5)])
    d = domain("c", [action("walk", " ".join(f"?p{i}" for i in range(6)), chain,
                            add("walked", "?p0"))], predicates=("next", "walked"))
    objs = [f"o{i:02d}" for i in range(40)]
    init = [atom("next", a, b) for a, b in zip(objs, objs[1:])]
    task = ground(d, problem("p", " ".join(objs), init, AND()),
                  GroundingLimits(max_candidates_per_schema=1000))
    assert len(task.actions) == 35
    assert task.actions[0].args == tuple(objs[:6])


def test_quantified_goal_expands_over_the_objects_of_its_type():
    goal = AND(M.Forall(params("?b - block"), atom("clear", "?b")),
               M.Imply(atom("holding", "a"), atom("ontable", "b")))
    p = problem("p", "a b - block", [atom("clear", "a"), atom("ontable", "a"),
                                     atom("ontable", "b"), atom("handempty")], goal)
    task = ground(blocks_domain(), p)
    got = sorted((tuple(names(task, c.pos)), tuple(names(task, c.neg))) for c in task.goal)
    assert got == [(("(clear a)", "(clear b)"), ("(holding a)",)),
                   (("(clear a)", "(clear b)", "(ontable b)"), ())]
    # (clear b) is unreachable here (b is never clear) but stays in the table
    assert ("clear", ("b",)) in task.facts
    assert not S.holds_any(task.goal, S.State(task.init, task.init_values))
