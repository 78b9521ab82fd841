; Take the paycheck from home to the office, and leave the dictionary at home.
(define (problem briefcase-p01)
  (:domain briefcase)
  (:objects home office - location
            paycheck dictionary - portable)
  (:init (is-at home) (at paycheck home) (at dictionary home))
  (:goal (and (at paycheck office) (at dictionary home) (is-at home))))
