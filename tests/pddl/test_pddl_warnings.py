"""What real files do that is accepted, with a warning at its position.

VAL and Fast Downward accept these; the planner accepts them too and says
what it made of them.  The warnings are values on the models (never
printed by the library); the command line prints them (tests/cli).
"""

from __future__ import annotations

from textwrap import dedent

import pytest

from planner.errors import PDDLSemanticError, PlannerWarning, SourceSpan
from planner.grounding import ground
from planner.pddl import parse_domain, parse_problem
from tests.pddl.pddl_cases import DOMAIN, DURATIVE, PROBLEM


def _one(warnings, fragment: str) -> PlannerWarning:
    found = [w for w in warnings if fragment in w.message]
    assert len(found) == 1, [str(w) for w in warnings]
    return found[0]


def test_a_warning_prints_as_compilers_do():
    w = PlannerWarning("type 'x' is odd", SourceSpan("d.pddl", 3, 7), ("types",))
    assert str(w) == "d.pddl:3:7: warning: type 'x' is odd (types)"
    assert str(PlannerWarning("no place")) == "warning: no place"


def test_clean_files_have_no_warnings():
    domain = parse_domain(DOMAIN)
    assert domain.warnings == ()
    assert parse_problem(PROBLEM, domain=domain).warnings == ()


def test_undeclared_parent_type_is_a_subtype_of_object():
    text = DOMAIN.replace("(:types block)", "(:types block - thing)")
    domain = parse_domain(text, "d.pddl")
    w = _one(domain.warnings, "type 'thing' (parent of 'block') is not declared")
    assert (w.span.line, w.span.column) == (3, 19)
    task = ground(domain, parse_problem(PROBLEM, domain=domain))
    assert dict(task.objects)["a"] == ("block", "thing", "object")


def test_type_declared_twice_has_both_parents():
    text = dedent("""\
        (define (domain st)
          (:requirements :typing)
          (:types surface area - object
                  area - surface)
          (:predicates (on ?s - surface) (in ?a - area))
          (:action put :parameters (?a - area) :precondition (in ?a) :effect (on ?a)))
        """)
    domain = parse_domain(text, "d.pddl")
    w = _one(domain.warnings, "type 'area' declared twice, with the parents 'object' and "
                              "'surface'")
    assert (w.span.line, w.span.column) == (4, 11)
    problem = parse_problem("(define (problem p) (:domain st) (:objects x - area) "
                            "(:init (in x)) (:goal (on x)))", domain=domain)
    assert [a.label for a in ground(domain, problem).actions] == ["(put x)"]


def test_repeated_predicate_parameter_name():
    text = DOMAIN.replace("(on ?x - block ?y - block)", "(on ?x ?x - block)")
    w = _one(parse_domain(text, "d.pddl").warnings, "parameter '?x' declared twice")
    assert "'on' still takes 2 arguments" in w.message
    assert w.context == ("predicate 'on'",)
    with pytest.raises(PDDLSemanticError, match="parameter '\\?x' declared twice"):
        parse_domain(DOMAIN.replace("(?x - block ?y - block)", "(?x - block ?x - block)"))


def test_object_declared_with_two_types_is_of_both():
    text = dedent("""\
        (define (domain k)
          (:requirements :typing)
          (:types k8 k20)
          (:predicates (small ?k - k8) (big ?k - k20)))
        """)
    domain = parse_domain(text)
    problem = parse_problem("(define (problem p) (:domain k) (:objects k0 - k8 k0 - k20)\n"
                            " (:init (small k0) (big k0)) (:goal (and)))", "p.pddl",
                            domain=domain)
    w = _one(problem.warnings, "object 'k0' declared twice")
    assert w.span.line == 1
    assert dict(ground(domain, problem).objects)["k0"] == ("k8", "k20", "object")


def test_variable_wider_than_the_predicate_is_accepted_with_a_warning():
    text = dedent("""\
        (define (domain w)
          (:requirements :typing)
          (:types robot - thing loc)
          (:predicates (in ?r - robot ?l - loc) (seen ?t - thing))
          (:action look :parameters (?t - thing ?l - loc)
            :precondition (in ?t ?l) :effect (seen ?t)))
        """)
    domain = parse_domain(text, "d.pddl")
    w = _one(domain.warnings, "'?t' of type 'thing' may not fit argument 1 of 'in'")
    assert (w.span.line, w.span.column) == (6, 23)


def test_a_feature_without_its_requirement():
    text = DOMAIN.replace("(and (clear ?x) (clear ?y))", "(and (clear ?x) (not (on ?x ?y)))")
    w = _one(parse_domain(text, "d.pddl").warnings, "'not' in a condition needs "
                                                    ":negative-preconditions")
    assert (w.span.line, w.span.column) == (9, 35)
    assert w.context == ("action 'stack'", "precondition")
    declared = text.replace(":typing", ":typing :negative-preconditions")
    assert parse_domain(declared).warnings == ()
    # "(not (= ?x ?y))" is what :equality domains write for "different"
    unequal = DOMAIN.replace("(:requirements :strips", "(:requirements :strips :equality") \
        .replace("(and (clear ?x) (clear ?y))", "(and (clear ?x) (not (= ?x ?y)))")
    assert parse_domain(unequal).warnings == ()


def test_durative_actions_without_their_requirement():
    text = DURATIVE.replace(":durative-actions ", "")
    w = _one(parse_domain(text, "r.pddl").warnings, "a durative action needs "
                                                    ":durative-actions")
    assert w.span.line == 6


def test_in_package_before_the_domain_is_skipped():
    assert parse_domain('(in-package "PDDL")\n' + DOMAIN) == parse_domain(DOMAIN)
    assert parse_domain("(IN-PACKAGE :ucpop)" + DOMAIN).warnings == ()
    domain = parse_domain(DOMAIN)
    assert parse_problem('(in-package "PDDL")' + PROBLEM, domain=domain) == \
        parse_problem(PROBLEM, domain=domain)


def test_a_requirement_named_but_not_used_is_accepted():
    text = DOMAIN.replace(":typing", ":typing :domain-axioms :derived-predicates "
                                     ":timed-initial-literals")
    domain = parse_domain(text)
    assert "domain-axioms" in domain.requirements
    assert domain.actions == parse_domain(DOMAIN).actions


def test_typing_without_its_requirement_is_said_once():
    domain = parse_domain(DOMAIN.replace(":typing ", ""), "d.pddl")
    w = _one(domain.warnings, "a typed name ('- type') needs :typing")
    assert (w.span.line, w.span.column) == (3, 11)
    assert parse_problem(PROBLEM, domain=domain).warnings == ()
