; Blocksworld with four operators: the "hello world" of classical planning.
;
; A robot hand moves blocks that sit on a table or on each other.  The hand
; holds at most one block, and only a block with nothing on it ("clear") can
; be picked up.  A plan is a sequence of the four actions below that turns the
; initial arrangement into the goal arrangement.
;
; Each action says when it may happen (:precondition, facts that must be
; true) and what it changes (:effect, facts that become true, and with
; "not", facts that become false).  Everything an effect does not mention
; stays as it was: that is the STRIPS assumption.

(define (domain blocksworld)
  ; :strips - actions with preconditions and add/delete effects
  ; :typing - parameters and objects have types (here only "block")
  (:requirements :strips :typing)

  (:types block)

  ; The facts that describe a state.  ?x and ?y are variables; "- block"
  ; says that they stand for blocks.
  (:predicates
    (on ?x - block ?y - block)  ; ?x sits directly on ?y
    (ontable ?x - block)        ; ?x sits on the table
    (clear ?x - block)          ; nothing sits on ?x
    (handempty)                 ; the hand holds nothing
    (holding ?x - block))       ; the hand holds ?x

  ; Take a clear block from the table.
  (:action pick-up
    :parameters (?x - block)
    :precondition (and (clear ?x) (ontable ?x) (handempty))
    :effect (and (holding ?x)
                 (not (ontable ?x))
                 (not (clear ?x))
                 (not (handempty))))

  ; Put the held block on the table.
  (:action put-down
    :parameters (?x - block)
    :precondition (holding ?x)
    :effect (and (ontable ?x)
                 (clear ?x)
                 (handempty)
                 (not (holding ?x))))

  ; Put the held block ?x on a clear block ?y.
  (:action stack
    :parameters (?x - block ?y - block)
    :precondition (and (holding ?x) (clear ?y))
    :effect (and (on ?x ?y)
                 (clear ?x)
                 (handempty)
                 (not (holding ?x))
                 (not (clear ?y))))

  ; Take a clear block ?x off the block ?y it sits on.
  (:action unstack
    :parameters (?x - block ?y - block)
    :precondition (and (on ?x ?y) (clear ?x) (handempty))
    :effect (and (holding ?x)
                 (clear ?y)
                 (not (on ?x ?y))
                 (not (clear ?x))
                 (not (handempty)))))
