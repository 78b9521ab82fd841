; A depots-like domain written by the project for scaling the grounder: the
; IPC 2002 depots idea (hoists lift crates onto pallets and into trucks), where
; `at` is dynamic, so static-only pruning would build every hoist x crate x
; surface x place binding.  bench/bench_ground.py and the grounding tests
; generate problems for it.
(define (domain depots-like)
  (:requirements :typing :fluents)
  (:types place locatable - object
          depot distributor - place
          truck hoist surface - locatable
          pallet crate - surface)
  (:predicates (at ?x - locatable ?y - place) (on ?x - crate ?y - surface)
               (in ?x - crate ?y - truck) (lifting ?x - hoist ?y - crate)
               (available ?x - hoist) (clear ?x - surface))
  (:functions (load_limit ?t - truck) (current_load ?t - truck)
              (weight ?c - crate) (fuel-cost))
  (:action drive :parameters (?x - truck ?y - place ?z - place)
    :precondition (at ?x ?y)
    :effect (and (not (at ?x ?y)) (at ?x ?z) (increase (fuel-cost) 10)))
  (:action lift :parameters (?x - hoist ?y - crate ?z - surface ?p - place)
    :precondition (and (at ?x ?p) (available ?x) (at ?y ?p) (on ?y ?z) (clear ?y))
    :effect (and (not (at ?y ?p)) (lifting ?x ?y) (not (clear ?y))
                 (not (available ?x)) (clear ?z) (not (on ?y ?z))
                 (increase (fuel-cost) 1)))
  (:action drop :parameters (?x - hoist ?y - crate ?z - surface ?p - place)
    :precondition (and (at ?x ?p) (at ?z ?p) (clear ?z) (lifting ?x ?y))
    :effect (and (available ?x) (not (lifting ?x ?y)) (at ?y ?p)
                 (not (clear ?z)) (clear ?y) (on ?y ?z)))
  (:action load :parameters (?x - hoist ?y - crate ?z - truck ?p - place)
    :precondition (and (at ?x ?p) (at ?z ?p) (lifting ?x ?y)
                       (<= (+ (current_load ?z) (weight ?y)) (load_limit ?z)))
    :effect (and (not (lifting ?x ?y)) (in ?y ?z) (available ?x)
                 (increase (current_load ?z) (weight ?y))))
  (:action unload :parameters (?x - hoist ?y - crate ?z - truck ?p - place)
    :precondition (and (at ?x ?p) (at ?z ?p) (available ?x) (in ?y ?z))
    :effect (and (not (in ?y ?z)) (not (available ?x)) (lifting ?x ?y)
                 (decrease (current_load ?z) (weight ?y)))))
