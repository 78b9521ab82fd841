; A script of events for `planner monitor` on the case study
; (problems/underwater/case-study.pddl and its .plan), in mission time:
;  700  auv1's transit to site-a takes half as long again (a current);
;  800  auv2 is lost (as events/auv-lost.pddl);
; 1200  auv1's battery reads 30 % lower than planned (as events/battery-low.pddl);
; 1500  a new object, a pipe section at site-b, to photograph and report
;       (as events/new-target.pddl).
(:event :at 700
  (:longer (goto-below-surface auv1 base site-a) 1.5))
(:event :at 800
  (not (motion-free auv2))
  (not (acoustic-free auv2))
  (not (payload-free auv2))
  (:remove-goal (at auv2 base) (status-reported auv2)))
(:event :at 1200
  (scale-up (battery auv1) 0.7))
(:event :at 1500
  (:objects pipe-b - poi)
  (poi-at pipe-b site-b)
  (= (image-time pipe-b) 100)
  (= (data-size pipe-b) 160)
  (:add-goal (imaged pipe-b) (data-sent pipe-b)))
