; Five blocks: turn the tower A-B-C-D (A on top, D on the table) upside
; down and stand it on E, so that D ends on top and A on E.
(define (problem p02)
  (:domain blocksworld)
  (:objects a b c d e - block)
  (:init (on a b) (on b c) (on c d) (ontable d) (ontable e)
         (clear a) (clear e)
         (handempty))
  (:goal (and (on a e) (on b a) (on c b) (on d c))))
