; A script for `planner monitor` on the case study with time windows
; (problems/underwater/case-study-windows.pddl and its .plan): at 1020
; auv4's image of rock-d takes twice as long as planned; at 1030, just
; before auv3 would start its survey (1034.625), area-c's survey window,
; open until 2634 in the problem, closes.  No window opens area-c again, so
; no plan can reach (scanned area-c): the mission stops there, and the log
; says why.
(:event :at 1020
  (:longer (take-image auv4 rock-d site-d) 2))
(:event :at 1030
  (not (area-open area-c)))
