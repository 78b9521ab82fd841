"""Small PDDL texts for the error tests: a base domain and problem to break."""

from __future__ import annotations

from textwrap import dedent

DOMAIN = dedent("""\
    (define (domain bw)
      (:requirements :strips :typing :numeric-fluents)
      (:types block)
      (:constants table - block)
      (:predicates (on ?x - block ?y - block) (clear ?x - block) (handempty))
      (:functions (moves))
      (:action stack
        :parameters (?x - block ?y - block)
        :precondition (and (clear ?x) (clear ?y))
        :effect (and (on ?x ?y) (not (clear ?y)) (increase (moves) 1))))
    """)

PROBLEM = dedent("""\
    (define (problem p1)
      (:domain bw)
      (:objects a b - block)
      (:init (clear a) (clear b) (handempty) (= (moves) 0))
      (:goal (and (on a b)))
      (:metric minimize (moves)))
    """)

DURATIVE = dedent("""\
    (define (domain rovers)
      (:requirements :typing :durative-actions :numeric-fluents)
      (:types rover place)
      (:predicates (at ?r - rover ?p - place) (free ?r - rover))
      (:functions (dist ?a ?b - place) (energy ?r - rover) - number)
      (:durative-action go
        :parameters (?r - rover ?a ?b - place)
        :duration (= ?duration (* 2 (dist ?a ?b)))
        :condition (and (at start (at ?r ?a)) (over all (free ?r))
                        (at start (>= (energy ?r) (dist ?a ?b))))
        :effect (and (at start (not (at ?r ?a))) (at end (at ?r ?b))
                     (at end (decrease (energy ?r) ?duration)))))
    """)

DURATIVE_PROBLEM = dedent("""\
    (define (problem r1)
      (:domain rovers)
      (:objects r1 - rover p q - place)
      (:init (at r1 p) (free r1) (= (dist p q) 3) (= (dist q p) 3) (= (energy r1) 10))
      (:goal (at r1 q))
      (:metric minimize (total-time)))
    """)
