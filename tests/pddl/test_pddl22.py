"""PDDL 2.2: derived predicates and timed initial literals, parsed and checked."""

from __future__ import annotations

from pathlib import Path
from textwrap import dedent

import pytest

from planner.errors import PDDLSemanticError
from planner.pddl import model as m
from planner.pddl import parse_domain, parse_problem, parse_domain_file, parse_problem_file
from planner.pddl.strata import derived_strata

FIXTURES = Path(__file__).resolve().parent.parent / "fixtures" / "pddl22"

DOMAIN = dedent("""\
    (define (domain net)
      (:requirements :strips :typing :negative-preconditions :existential-preconditions
                     :derived-predicates)
      (:types node)
      (:predicates (link ?a ?b - node) (up ?n - node) (reach ?a ?b - node) (cut ?a ?b - node)
                   (open ?n - node))
      (:derived (reach ?a ?b) (and (link ?a ?b) (up ?b)))
      (:derived (reach ?a ?c - node) (exists (?b - node) (and (reach ?a ?b) (reach ?b ?c))))
      (:derived (cut ?a ?b) (not (reach ?a ?b)))
      (:action fail :parameters (?n - node) :precondition (up ?n) :effect (not (up ?n))))
    """)

PROBLEM = dedent("""\
    (define (problem p) (:domain net)
      (:objects a b c - node)
      (:init (link a b) (link b c) (up b) (up c)
             (at 10 (open a)) (at 20.5 (not (open a))))
      (:goal (cut a c)))
    """)


def _edit(text: str, old: str, new: str) -> str:
    assert old in text, old
    return text.replace(old, new, 1)


def test_derived_rules_parse_with_the_types_of_their_predicate():
    d = parse_domain(DOMAIN, "d.pddl")
    assert [r.predicate for r in d.derived] == ["reach", "reach", "cut"]
    first, second, _ = d.derived
    assert first.parameters == (m.TypedName("?a", ("node",)), m.TypedName("?b", ("node",)))
    assert second.parameters[1] == m.TypedName("?c", ("node",))  # typed in the head
    assert isinstance(second.body, m.Exists)
    assert (first.span.line, first.span.column) == (7, 3)
    assert d.warnings == ()


def test_strata_put_a_negated_predicate_below_its_user():
    assert derived_strata(parse_domain(DOMAIN)) == {"reach": 0, "cut": 1}


def test_timed_literals_parse_with_time_polarity_and_position():
    d = parse_domain(DOMAIN)
    p = parse_problem(PROBLEM, "p.pddl", domain=d)
    assert p.timed_init == (
        m.TimedLiteral(10.0, m.Atom("open", (m.Constant("a"),)), True),
        m.TimedLiteral(20.5, m.Atom("open", (m.Constant("a"),)), False))
    assert (p.timed_init[1].span.line, p.timed_init[1].span.column) == (4, 27)
    assert m.Atom("open", (m.Constant("a"),)) not in p.init  # not true initially


def test_the_ipc_fixtures_load():
    d = parse_domain_file(FIXTURES / "lights-domain.pddl")
    parse_problem_file(FIXTURES / "lights-p01.pddl", domain=d)
    d = parse_domain_file(FIXTURES / "window-domain.pddl")
    p = parse_problem_file(FIXTURES / "window-p01.pddl", domain=d)
    assert [t.time for t in p.timed_init] == [10.0, 20.0]


# (id, domain text, problem text, message fragment, file, line, column)
ERRORS = [
    ("unstratifiable", _edit(DOMAIN, "(:derived (cut ?a ?b) (not (reach ?a ?b)))",
                             "(:derived (cut ?a ?b) (not (reach ?a ?b)))\n"
                             "  (:derived (reach ?a ?b) (cut ?b ?a))"), PROBLEM,
     "depends negatively on 'reach', which depends on it again (cut -> reach -> cut)",
     "d.pddl", 9, 3),
    ("negative-self-loop", _edit(DOMAIN, "(not (reach ?a ?b))", "(not (cut ?b ?a))"), PROBLEM,
     "'cut' depends negatively on 'cut'", "d.pddl", 9, 3),
    ("imply-is-negative", _edit(DOMAIN, "(not (reach ?a ?b))", "(imply (cut ?b ?a) (up ?a))"),
     PROBLEM, "depends negatively on 'cut'", "d.pddl", 9, 3),
    ("effect-on-derived", _edit(DOMAIN, ":effect (not (up ?n))", ":effect (not (reach ?n ?n))"),
     PROBLEM, "'reach' is a derived predicate: an effect cannot change it", "d.pddl", 10, 77),
    ("derived-in-init", DOMAIN, _edit(PROBLEM, "(up c)", "(up c) (reach a a)"),
     "'reach' is a derived predicate: :init cannot set it", "p.pddl", 3, 47),
    ("timed-derived", DOMAIN, _edit(PROBLEM, "(at 10 (open a))", "(at 10 (cut a b))"),
     "a timed literal cannot set it", "p.pddl", 4, 18),
    ("negative-time", DOMAIN, _edit(PROBLEM, "(at 10 (open a))", "(at -1.5 (open a))"),
     "a timed initial literal at the negative time -1.5", "p.pddl", 4, 10),
    ("undeclared-head", _edit(DOMAIN, "(:derived (cut ?a ?b)", "(:derived (cat ?a ?b)"),
     PROBLEM, "undefined predicate 'cat' (head of a :derived rule)", "d.pddl", 9, 14),
    ("head-arity", _edit(DOMAIN, "(:derived (cut ?a ?b)", "(:derived (cut ?a)"), PROBLEM,
     "predicate 'cut' takes 2 arguments, given 1", "d.pddl", 9, 14),
    ("unbound-in-body", _edit(DOMAIN, "(not (reach ?a ?b))", "(not (reach ?a ?z))"), PROBLEM,
     "unbound variable '?z'", "d.pddl", 9, 40),
]


@pytest.mark.parametrize("name,dom,prob,fragment,file,line,column", ERRORS,
                         ids=[e[0] for e in ERRORS])
def test_errors_name_file_line_and_column(name, dom, prob, fragment, file, line, column):
    with pytest.raises(PDDLSemanticError) as info:
        d = parse_domain(dom, "d.pddl")
        parse_problem(prob, "p.pddl", domain=d)
    err = info.value
    assert fragment in err.message
    assert (err.span.file, err.span.line, err.span.column) == (file, line, column)


def test_a_feature_without_its_requirement_is_a_warning():
    d = parse_domain(DOMAIN.replace(" :derived-predicates", ""), "d.pddl")
    assert any("needs :derived-predicates" in w.message for w in d.warnings)
    p = parse_problem(PROBLEM, "p.pddl", domain=parse_domain(DOMAIN))
    assert any("needs :timed-initial-literals" in w.message for w in p.warnings)
