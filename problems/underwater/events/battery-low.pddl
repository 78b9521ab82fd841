; auv1's battery reads 30 % lower than the plan expected (a cold-water
; cell, a leak current): its level is scaled by 0.7 at the re-planning time.
(:event
  (scale-up (battery auv1) 0.7))
