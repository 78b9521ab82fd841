; auv2 is lost at the re-planning time: it can no longer move, use its sonar
; or modem, or take images, and the operators drop its own goals (its status
; report and its return to base).  What it had not yet delivered must be
; done by the others.
(:event
  (not (motion-free auv2))
  (not (acoustic-free auv2))
  (not (payload-free auv2))
  (:remove-goal (at auv2 base) (status-reported auv2)))
