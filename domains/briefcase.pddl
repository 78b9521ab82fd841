; The briefcase world (Pednault, 1988): the classic domain with conditional
; effects.
;
; A briefcase travels between locations.  Objects can be put in and taken
; out; when the briefcase moves, everything inside moves with it.  That last
; sentence is a conditional effect: "for every object, when it is in the
; briefcase, it is no longer at the old place and is at the new one"
; (forall + when).  Without conditional effects the move action would need
; one version for every possible content of the briefcase.

(define (domain briefcase)
  (:requirements :strips :typing :negative-preconditions :conditional-effects)

  (:types location portable)

  (:predicates
    (at ?o - portable ?l - location)   ; ?o lies at ?l (inside or outside the case)
    (is-at ?l - location)              ; the briefcase is at ?l
    (in ?o - portable))                ; ?o is inside the briefcase

  ; Carry the briefcase from ?from to ?to, with everything in it.
  (:action move
    :parameters (?from ?to - location)
    :precondition (and (is-at ?from) (not (is-at ?to)))
    :effect (and (is-at ?to) (not (is-at ?from))
                 (forall (?o - portable)
                   (when (in ?o)
                     (and (at ?o ?to) (not (at ?o ?from)))))))

  ; Put an object lying where the briefcase is into it.
  (:action put-in
    :parameters (?o - portable ?l - location)
    :precondition (and (at ?o ?l) (is-at ?l) (not (in ?o)))
    :effect (in ?o))

  ; Take an object out of the briefcase (it stays where the briefcase is).
  (:action take-out
    :parameters (?o - portable)
    :precondition (in ?o)
    :effect (not (in ?o))))
