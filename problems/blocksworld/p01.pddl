; The Sussman anomaly: C sits on A; build the tower A on B on C.
; Reaching either half of the goal first has to be undone to reach the other,
; which puzzled early planners.  The shortest plan has 6 steps (p01.plan).
(define (problem p01)
  (:domain blocksworld)
  (:objects a b c - block)
  (:init (on c a) (ontable a) (ontable b)
         (clear c) (clear b)
         (handempty))
  (:goal (and (on a b) (on b c))))
