"""The supported PDDL features parse into the model they mean."""

from __future__ import annotations

from textwrap import dedent

from planner.pddl import parse_domain, parse_problem
from planner.pddl import model as m

ADL = dedent("""\
    (define (domain adl)
      (:requirements :adl :numeric-fluents :action-costs)
      (:types room ball)
      (:constants hall - room)
      (:predicates (at ?b - ball ?r - room) (lit ?r - room))
      (:functions (total-cost) (level) - number)
      (:action sweep
        :parameters (?r - room)
        :precondition (and (imply (lit ?r) (lit hall))
                           (exists (?b - ball) (at ?b ?r))
                           (forall (?b - ball) (not (at ?b hall)))
                           (or (lit ?r) (>= (level) (- 3))))
        :effect (and (forall (?b - ball) (when (at ?b ?r) (and (not (at ?b ?r)) (at ?b hall))))
                     (assign (level) (+ 1 2 3))
                     (scale-up (total-cost) 2) (scale-down (level) (/ (level) 4))
                     (increase (total-cost) (* (level) -1.5)))))
    """)

TEMPORAL = dedent("""\
    (define (domain t)
      (:requirements :durative-actions :duration-inequalities :conditional-effects)
      (:predicates (p ?x) (q ?x) (r))
      (:functions (f ?x))
      (:durative-action a
        :parameters (?x)
        :duration (and (>= ?duration 1) (<= ?duration (f ?x)) (at end (<= ?duration 9)))
        :condition (and (forall (?y) (and (at start (p ?y)) (at end (q ?y)))) (over all (r)))
        :effect (and (when (at start (p ?x)) (at end (q ?x)))
                     (forall (?y) (at end (not (p ?y))))
                     (at end (and (r) (increase (f ?x) (* 2 ?duration)))))))
    """)


def test_adl_formulas_and_numeric_effects():
    action = parse_domain(ADL).actions[0]
    imply, exists, forall, disj = action.precondition.parts
    assert imply == m.Imply(m.Atom("lit", (m.Variable("?r"),)),
                            m.Atom("lit", (m.Constant("hall"),)))
    assert exists.variables == (m.TypedName("?b", ("ball",)),)
    assert isinstance(forall.body, m.Not)
    assert disj.parts[1] == m.Comparison(">=", m.FluentRef("level"), m.Negate(m.Number(3.0)))
    cond = action.effects[0]
    assert isinstance(cond, m.ForallEffect)
    when = cond.effects[0]
    assert isinstance(when, m.ConditionalEffect)
    assert [type(e).__name__ for e in when.effects] == ["DeleteEffect", "AddEffect"]
    assign, up, down, inc = action.effects[1:]
    assert assign.value == m.BinaryOp("+", m.BinaryOp("+", m.Number(1), m.Number(2)),
                                      m.Number(3))
    assert (up.op, down.op, inc.op) == ("scale-up", "scale-down", "increase")
    assert down.value == m.BinaryOp("/", m.FluentRef("level"), m.Number(4))
    assert inc.value.rhs == m.Number(-1.5)


def test_temporal_features():
    a = parse_domain(TEMPORAL).actions[0]
    assert [(d.op, d.when) for d in a.duration] == [(">=", None), ("<=", None), ("<=", "end")]
    assert [c.when for c in a.conditions] == ["start", "end", "all"]
    assert isinstance(a.conditions[0].formula, m.Forall)
    when, forall, end_r, end_inc = a.effects
    assert when.timed_condition[0].when == "start"
    assert when.effects == (m.TimedEffect("end", m.AddEffect(m.Atom("q", (m.Variable("?x"),)))),)
    assert forall.effects[0].when == "end"
    assert end_r == m.TimedEffect("end", m.AddEffect(m.Atom("r")))
    assert end_inc.effect.value == m.BinaryOp("*", m.Number(2), m.DurationRef())


def test_metric_maximize_with_total_time_inside():
    domain = parse_domain(ADL)
    problem = parse_problem(dedent("""\
        (define (problem p) (:domain adl)
          (:objects r1 - room b1 - ball)
          (:init (at b1 r1) (not (lit r1)) (= (total-cost) 0) (= (level) 1))
          (:goal (and))
          (:metric maximize (+ (* 2 (level)) (total-time))))
        """), domain=domain)
    assert problem.metric.sense == "maximize"
    assert problem.metric.expr.rhs == m.TotalTime()
    assert problem.init == (m.Atom("at", (m.Constant("b1"), m.Constant("r1"))),)
    assert problem.metric.span.line == 5
