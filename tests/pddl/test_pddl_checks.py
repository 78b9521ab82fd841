"""The semantic checks on models built in code (no spans, still named)."""

from __future__ import annotations

import pytest

from planner.errors import PDDLSemanticError
from planner.pddl import check_domain, check_problem
from planner.pddl import model as m

X, Y = m.Variable("?x"), m.Variable("?y")


def _domain(*, effects=(), pre=m.And(()), types=(m.TypeDecl("block"),), functions=(),
            durative=False) -> m.Domain:
    params = (m.TypedName("?x", ("block",)), m.TypedName("?y", ("block",)))
    if durative:
        action = m.DurativeAction("move", params, (m.DurationConstraint("=", m.Number(1)),),
                                  (m.TimedFormula("start", pre),), effects)
    else:
        action = m.Action("move", params, pre, effects)
    return m.Domain("d", ("strips", "typing"), types, (),
                    (m.Predicate("on", params), m.Predicate("clear", params[:1])),
                    functions, (action,))


def test_a_sound_code_built_domain_passes():
    check_domain(_domain(effects=(m.AddEffect(m.Atom("on", (X, Y))),)))


@pytest.mark.parametrize("kwargs,fragment,crumbs", [
    (dict(effects=(m.AddEffect(m.Atom("onn", (X, Y))),)), "undefined predicate 'onn'",
     ("action 'move'", "effect")),
    (dict(pre=m.Atom("clear", (m.Variable("?z"),))), "unbound variable '?z'",
     ("action 'move'", "precondition")),
    (dict(pre=m.Exists((m.TypedName("?z", ("blok",)),), m.Atom("clear", (m.Variable("?z"),)))),
     "undefined type 'blok'", ("action 'move'", "precondition")),
    (dict(types=(m.TypeDecl("block", ("block",)),)), "type 'block' is its own ancestor",
     ("types",)),
    (dict(pre=m.Comparison(">", m.DurationRef(), m.Number(0))),
     "'?duration' outside a durative action", ("action 'move'", "precondition")),
    (dict(effects=(m.TimedEffect("end", m.AddEffect(m.Atom("on", (X, Y)))),)),
     "outside a durative action", ("action 'move'", "effect")),
    (dict(effects=(m.AddEffect(m.Atom("clear", (m.Constant("table"),))),)),
     "undefined constant 'table'", ("action 'move'", "effect")),
])
def test_code_built_faults_are_named(kwargs, fragment, crumbs):
    with pytest.raises(PDDLSemanticError) as info:
        check_domain(_domain(**kwargs))
    assert fragment in info.value.message
    assert info.value.context == crumbs
    assert info.value.span is None


def test_durative_effect_needs_a_time():
    with pytest.raises(PDDLSemanticError, match="needs 'at start' or 'at end'"):
        check_domain(_domain(durative=True, effects=(m.AddEffect(m.Atom("on", (X, Y))),)))


def test_durative_action_may_use_duration():
    f = m.Function("used", ())
    eff = m.TimedEffect("end", m.NumericEffect("increase", m.FluentRef("used"), m.DurationRef()))
    check_domain(_domain(durative=True, effects=(eff,), functions=(f,)))


def _problem(**kw) -> m.Problem:
    base = dict(name="p", domain_name="d", requirements=(),
                objects=(m.TypedName("a", ("block",)), m.TypedName("b", ("block",))),
                init=(m.Atom("clear", (m.Constant("a"),)),), numeric_init=(),
                goal=m.Atom("on", (m.Constant("a"), m.Constant("b"))))
    base.update(kw)
    return m.Problem(**base)


def test_problem_checks():
    domain = _domain()
    check_problem(domain, _problem())
    with pytest.raises(PDDLSemanticError, match="for domain 'other', not 'd'"):
        check_problem(domain, _problem(domain_name="other"))
    with pytest.raises(PDDLSemanticError, match="undefined object 'c'") as info:
        check_problem(domain, _problem(goal=m.Atom("clear", (m.Constant("c"),))))
    assert info.value.context == ("goal",)
    typed = (m.TypedName("a", ("block",)), m.TypedName("t", ("table",)))
    with pytest.raises(PDDLSemanticError, match="undefined type 'table'"):
        check_problem(domain, _problem(objects=typed))


def test_object_of_wrong_type_in_an_atom():
    domain = _domain(types=(m.TypeDecl("block"), m.TypeDecl("table")))
    objects = (m.TypedName("a", ("block",)), m.TypedName("t", ("table",)))
    with pytest.raises(PDDLSemanticError, match="'t' of type 'table' cannot be argument 2"):
        check_problem(domain, _problem(objects=objects,
                                       goal=m.Atom("on", (m.Constant("a"), m.Constant("t")))))


def test_subtype_objects_fit_their_supertype():
    domain = _domain(types=(m.TypeDecl("thing"), m.TypeDecl("block", ("thing",))))
    check_domain(domain)
    check_problem(domain, _problem())
