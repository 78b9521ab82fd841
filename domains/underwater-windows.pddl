; Underwater missions with time windows: domains/underwater.pddl plus two
; kinds of window, given by timed initial literals (PDDL 2.2) in the problem.
;
;   (comm-window ?a)  the support ship is in acoustic range of vehicle ?a:
;                     comm-send-data needs it over all (the whole transfer
;                     lies inside one window).  Status reports are short and
;                     go through any relay, so they need no window.
;   (area-open ?ar)   the survey area is open (no traffic, permit given):
;                     scan-area needs it at start and over all.
;
; A problem states the windows as (at T (comm-window auv1)) and
; (at T' (not (comm-window auv1))) in :init; a window open from time 0 is an
; ordinary fact of :init.  Everything else is the plain domain's, whose
; comments follow.
;
; Underwater missions for teams of autonomous underwater vehicles (AUVs).
;
; The tasks are those of Table I of Miskovic et al.'s genetic mission planner
; paper (Task 1 .. Task 10; Task 11, the "dummy task", is the genetic
; planner's inactive gene and has no action).  Every action has the vehicle
; that does it as its FIRST parameter, so that the planner can bind a task to
; any agent.
;
;   Task  1  goto-above-surface     move between locations at the surface
;   Task  2  goto-below-surface     move between locations under water
;   Task  3  scan-area              side-scan sonar survey of an area
;   Task  4  take-image             photograph an object of interest
;   Task  5  measure                measure at a location (CTD, water sample)
;   Task  6  comm-status-report     acoustic status message to the operator
;   Task  7  comm-send-data         acoustic transfer of collected data
;   Task  8  progress-monitoring    stop and check the mission's progress
;   Task  9  follow-pipe            inspect a pipeline from end to end
;   Task 10  follow-moving-object   track a moving object for a while
;
; Units: metres, seconds, square metres, kilobits, kW and kJ.
;
; ---------------------------------------------------------------- durations
; Every duration is a static expression (velocities, distances, sizes never
; change), so the grounder folds it to a number:
;
;   goto-*                distance(from, to) / velocity(a)
;   scan-area             area-size(ar) / (velocity(a) * swath(a))
;                         (lawn-mower pattern: the swept area per second is
;                         speed times sonar swath width)
;   take-image            image-time(o)
;   measure               measure-time(l)
;   comm-status-report    status-size / modem-rate(a)
;   comm-send-data        data-size(t) / modem-rate(a)
;   progress-monitoring   monitor-time(a)
;   follow-pipe           pipe-length(p) / velocity(a)
;   follow-moving-object  track-time(m)
;
; ------------------------------------------------------------------ energy
; A vehicle's (energy-rate ?a) is its power draw when cruising (kW = kJ/s).
; A task draws  k * energy-rate(a) * duration  kJ from (battery ?a), where
; k is the task's share of cruise power, written as a literal factor:
;
;   goto-* 1.0, scan-area 1.2 (cruise + sonar), take-image 0.3 (camera and
;   strobes), measure 0.5 (station keeping + sensor), comm-* 0.2 (modem
;   transmit), progress-monitoring 0.4 (hovering), follow-pipe 1.3,
;   follow-moving-object 1.5 (tracking manoeuvres).
;
; Overlapping tasks each draw their share, so running two at once costs the
; sum, as it should.  The energy is taken from the battery at the END of the
; task, and the task needs the energy both at its start (it may only begin
; with enough charge) and at its end (just before the energy is taken).  The
; end check is what keeps overlapping tasks honest: two tasks that start
; together may each pass their start check, but the one that ends second
; sees the battery after the first has drawn from it, so the battery can
; never go below zero.  All tasks decrease the one (battery ?a): there is no
; per-task or per-resource accumulator, since an AUV has one battery and a
; split budget would let a plan spend more than the vehicle carries.  (A
; scheduler that treats "both change (battery ?a)" as interference will run
; such tasks one after the other; under PDDL 2.1 and VAL two decreases of a
; fluent commute, and a start check and an end decrease conflict only when
; they fall in the same happening.)  The price of the end check: two tasks
; of one vehicle cannot end at the same instant (both read and change the
; battery there, a mutex for VAL), nor one end where another starts; plans
; separate such events by a small epsilon, as they do for resources anyway.
;
; ---------------------------------------------------- parallel tasks (Table I)
; Table I lists, per task, the tasks it may run in parallel with on the same
; vehicle.  The table is not symmetric; here a pair may overlap iff BOTH rows
; list each other.  The pairs only one row lists, and that are therefore
; forbidden, are:
;
;   3-5   (row 3 lists 5, row 5 does not list 3)
;   4-5   (row 5 lists 4, row 4 does not list 5)
;   1-8, 2-8, 6-8, 7-8   (row 8 lists them, rows 1, 2, 6, 7 do not list 8)
;   4-9, 5-9, 6-9, 7-9   (row 9 lists them, rows 4, 5, 6, 7 do not list 9)
;   4-10, 5-10, 6-10, 7-10   (likewise for row 10)
;
; The allowed pairs are then exactly
;
;   1-4, 1-6, 1-7, 2-4, 2-6, 2-7, 3-4, 4-6, 4-7, 5-6, 5-7
;
; and every other pair, a task with itself included, is forbidden.  The
; table is expressed through three resources of each vehicle; a task holds
; its resources for its whole duration (it requires them free at start,
; takes them at start and gives them back at end), so two tasks can overlap
; on one vehicle iff they hold no resource in common:
;
;   (motion-free ?a)    the vehicle's motion control: where it goes and how
;                       it moves.  Tasks 1 2 3 5 8 9 10 (measure keeps
;                       station; progress monitoring hovers).
;   (acoustic-free ?a)  the acoustic channel.  The side-scan sonar and the
;                       acoustic modem both transmit sound into the water
;                       and jam each other (the paper: one cannot scan the
;                       seabed and use the modem at the same time), and one
;                       modem carries one message at a time.
;                       Tasks 3 6 7 8 9 10 (following a pipe or a target
;                       uses the tracking sonar; monitoring talks to the
;                       operator).
;   (payload-free ?a)   the payload bay and its data acquisition computer:
;                       camera or measuring sensor, one at a time.
;                       Tasks 4 5 8 9 10 (following uses the camera to
;                       see the pipe or the object).
;
; Which gives, task by task: 1, 2 {motion}; 3 {motion, acoustic};
; 4 {payload}; 5 {motion, payload}; 6, 7 {acoustic}; 8, 9, 10 {all three}.
;
; ------------------------------------------------------------------ position
; (at ?a ?l) is the vehicle's current waypoint.  A move keeps it until the
; vehicle arrives (it is deleted at the end of the move, with the arrival):
; the motion resource keeps every other location-bound manoeuvre out of a
; move, and a take-image, the one location-bound task Table I lets run during
; a move, photographs ?l while the vehicle leaves it.  Scanning, measuring
; and following happen under water: they need (submerged ?a), which
; goto-above-surface takes away and goto-below-surface restores.

(define (domain underwater-windows)
  (:requirements :typing :equality :durative-actions :numeric-fluents
                 :timed-initial-literals)

  (:types
    auv location target - object
    area poi pipe moving-object - target)   ; poi: object of interest

  (:predicates
    (at ?a - auv ?l - location)
    (submerged ?a - auv)
    (surfaced ?a - auv)
    (motion-free ?a - auv)
    (acoustic-free ?a - auv)
    (payload-free ?a - auv)
    (area-at ?ar - area ?l - location)          ; where an area's survey starts
    (poi-at ?o - poi ?l - location)
    (pipe-route ?p - pipe ?from ?to - location)
    (moving-object-near ?m - moving-object ?l - location)
    (scanned ?ar - area)
    (imaged ?o - poi)
    (measured ?l - location)
    (pipe-inspected ?p - pipe)
    (tracked ?m - moving-object)
    (have-data ?a - auv ?t - target)            ; ?a holds the data of ?t
    (data-sent ?t - target)
    (status-reported ?a - auv)
    (progress-checked ?a - auv)
    (comm-window ?a - auv)                      ; the ship is in range of ?a
    (area-open ?ar - area))                     ; ?ar may be surveyed now

  (:functions
    (velocity ?a - auv)              ; m/s, cruise speed
    (swath ?a - auv)                 ; m, side-scan sonar swath width
    (energy-rate ?a - auv)           ; kW, power draw when cruising
    (battery ?a - auv)               ; kJ, energy left
    (modem-rate ?a - auv)            ; kbit/s, acoustic modem throughput
    (monitor-time ?a - auv)          ; s, one progress check
    (distance ?from ?to - location)  ; m
    (area-size ?ar - area)           ; m^2
    (image-time ?o - poi)            ; s, approach, lights, exposures
    (measure-time ?l - location)     ; s
    (pipe-length ?p - pipe)          ; m
    (track-time ?m - moving-object)  ; s
    (data-size ?t - target)          ; kbit, the data to send of a target
    (status-size))                   ; kbit, one status message

  ; Task 1: move to ?to at the surface (on GPS); the vehicle ends surfaced.
  (:durative-action goto-above-surface
    :parameters (?a - auv ?from ?to - location)
    :duration (= ?duration (/ (distance ?from ?to) (velocity ?a)))
    :condition (and
      (at start (not (= ?from ?to)))
      (at start (at ?a ?from))
      (at start (motion-free ?a))
      (at start (>= (battery ?a) (* (energy-rate ?a) (/ (distance ?from ?to) (velocity ?a)))))
      (at end (>= (battery ?a) (* (energy-rate ?a) (/ (distance ?from ?to) (velocity ?a))))))
    :effect (and
      (at start (not (motion-free ?a)))
      (at end (motion-free ?a))
      (at end (not (at ?a ?from)))
      (at end (at ?a ?to))
      (at end (not (submerged ?a)))
      (at end (surfaced ?a))
      (at end (decrease (battery ?a) (* (energy-rate ?a) ?duration)))))

  ; Task 2: move to ?to under water; the vehicle ends submerged.
  (:durative-action goto-below-surface
    :parameters (?a - auv ?from ?to - location)
    :duration (= ?duration (/ (distance ?from ?to) (velocity ?a)))
    :condition (and
      (at start (not (= ?from ?to)))
      (at start (at ?a ?from))
      (at start (motion-free ?a))
      (at start (>= (battery ?a) (* (energy-rate ?a) (/ (distance ?from ?to) (velocity ?a)))))
      (at end (>= (battery ?a) (* (energy-rate ?a) (/ (distance ?from ?to) (velocity ?a))))))
    :effect (and
      (at start (not (motion-free ?a)))
      (at end (motion-free ?a))
      (at end (not (at ?a ?from)))
      (at end (at ?a ?to))
      (at end (not (surfaced ?a)))
      (at end (submerged ?a))
      (at end (decrease (battery ?a) (* (energy-rate ?a) ?duration)))))

  ; Task 3: survey an area with the side-scan sonar, in a lawn-mower pattern
  ; that starts and ends at the area's location.
  (:durative-action scan-area
    :parameters (?a - auv ?ar - area ?l - location)
    :duration (= ?duration (/ (area-size ?ar) (* (velocity ?a) (swath ?a))))
    :condition (and
      (at start (at ?a ?l))
      (at start (area-at ?ar ?l))
      (at start (area-open ?ar))
      (over all (area-open ?ar))
      (at start (submerged ?a))
      (at start (motion-free ?a))
      (at start (acoustic-free ?a))
      (at start (>= (battery ?a) (* 1.2 (* (energy-rate ?a) (/ (area-size ?ar) (* (velocity ?a) (swath ?a)))))))
      (at end (>= (battery ?a) (* 1.2 (* (energy-rate ?a) (/ (area-size ?ar) (* (velocity ?a) (swath ?a))))))))
    :effect (and
      (at start (not (motion-free ?a)))
      (at start (not (acoustic-free ?a)))
      (at end (motion-free ?a))
      (at end (acoustic-free ?a))
      (at end (scanned ?ar))
      (at end (have-data ?a ?ar))
      (at end (decrease (battery ?a) (* 1.2 (* (energy-rate ?a) ?duration))))))

  ; Task 4: photograph an object of interest at the vehicle's waypoint.
  (:durative-action take-image
    :parameters (?a - auv ?o - poi ?l - location)
    :duration (= ?duration (image-time ?o))
    :condition (and
      (at start (at ?a ?l))
      (at start (poi-at ?o ?l))
      (at start (submerged ?a))
      (at start (payload-free ?a))
      (at start (>= (battery ?a) (* 0.3 (* (energy-rate ?a) (image-time ?o)))))
      (at end (>= (battery ?a) (* 0.3 (* (energy-rate ?a) (image-time ?o))))))
    :effect (and
      (at start (not (payload-free ?a)))
      (at end (payload-free ?a))
      (at end (imaged ?o))
      (at end (have-data ?a ?o))
      (at end (decrease (battery ?a) (* 0.3 (* (energy-rate ?a) ?duration))))))

  ; Task 5: keep station at ?l and measure (CTD cast, water sample).
  (:durative-action measure
    :parameters (?a - auv ?l - location)
    :duration (= ?duration (measure-time ?l))
    :condition (and
      (at start (at ?a ?l))
      (at start (submerged ?a))
      (at start (motion-free ?a))
      (at start (payload-free ?a))
      (at start (>= (battery ?a) (* 0.5 (* (energy-rate ?a) (measure-time ?l)))))
      (at end (>= (battery ?a) (* 0.5 (* (energy-rate ?a) (measure-time ?l))))))
    :effect (and
      (at start (not (motion-free ?a)))
      (at start (not (payload-free ?a)))
      (at end (motion-free ?a))
      (at end (payload-free ?a))
      (at end (measured ?l))
      (at end (decrease (battery ?a) (* 0.5 (* (energy-rate ?a) ?duration))))))

  ; Task 6: send a status message (position, health, battery) over the
  ; acoustic modem.
  (:durative-action comm-status-report
    :parameters (?a - auv)
    :duration (= ?duration (/ (status-size) (modem-rate ?a)))
    :condition (and
      (at start (acoustic-free ?a))
      (at start (>= (battery ?a) (* 0.2 (* (energy-rate ?a) (/ (status-size) (modem-rate ?a))))))
      (at end (>= (battery ?a) (* 0.2 (* (energy-rate ?a) (/ (status-size) (modem-rate ?a)))))))
    :effect (and
      (at start (not (acoustic-free ?a)))
      (at end (acoustic-free ?a))
      (at end (status-reported ?a))
      (at end (decrease (battery ?a) (* 0.2 (* (energy-rate ?a) ?duration))))))

  ; Task 7: send the data collected on a target over the acoustic modem.
  (:durative-action comm-send-data
    :parameters (?a - auv ?t - target)
    :duration (= ?duration (/ (data-size ?t) (modem-rate ?a)))
    :condition (and
      (at start (have-data ?a ?t))
      (over all (comm-window ?a))
      (at start (acoustic-free ?a))
      (at start (>= (battery ?a) (* 0.2 (* (energy-rate ?a) (/ (data-size ?t) (modem-rate ?a))))))
      (at end (>= (battery ?a) (* 0.2 (* (energy-rate ?a) (/ (data-size ?t) (modem-rate ?a)))))))
    :effect (and
      (at start (not (acoustic-free ?a)))
      (at end (acoustic-free ?a))
      (at end (data-sent ?t))
      (at end (decrease (battery ?a) (* 0.2 (* (energy-rate ?a) ?duration))))))

  ; Task 8: stop, hover and check the mission's progress with the operator
  ; (plans so far, data collected): it holds every resource.
  (:durative-action progress-monitoring
    :parameters (?a - auv)
    :duration (= ?duration (monitor-time ?a))
    :condition (and
      (at start (motion-free ?a))
      (at start (acoustic-free ?a))
      (at start (payload-free ?a))
      (at start (>= (battery ?a) (* 0.4 (* (energy-rate ?a) (monitor-time ?a)))))
      (at end (>= (battery ?a) (* 0.4 (* (energy-rate ?a) (monitor-time ?a))))))
    :effect (and
      (at start (not (motion-free ?a)))
      (at start (not (acoustic-free ?a)))
      (at start (not (payload-free ?a)))
      (at end (motion-free ?a))
      (at end (acoustic-free ?a))
      (at end (payload-free ?a))
      (at end (progress-checked ?a))
      (at end (decrease (battery ?a) (* 0.4 (* (energy-rate ?a) ?duration))))))

  ; Task 9: follow a pipeline from one end to the other, tracking it with
  ; sonar and camera; the vehicle ends at the far end.
  (:durative-action follow-pipe
    :parameters (?a - auv ?p - pipe ?from ?to - location)
    :duration (= ?duration (/ (pipe-length ?p) (velocity ?a)))
    :condition (and
      (at start (at ?a ?from))
      (at start (pipe-route ?p ?from ?to))
      (at start (submerged ?a))
      (at start (motion-free ?a))
      (at start (acoustic-free ?a))
      (at start (payload-free ?a))
      (at start (>= (battery ?a) (* 1.3 (* (energy-rate ?a) (/ (pipe-length ?p) (velocity ?a))))))
      (at end (>= (battery ?a) (* 1.3 (* (energy-rate ?a) (/ (pipe-length ?p) (velocity ?a)))))))
    :effect (and
      (at start (not (motion-free ?a)))
      (at start (not (acoustic-free ?a)))
      (at start (not (payload-free ?a)))
      (at end (motion-free ?a))
      (at end (acoustic-free ?a))
      (at end (payload-free ?a))
      (at end (not (at ?a ?from)))
      (at end (at ?a ?to))
      (at end (pipe-inspected ?p))
      (at end (have-data ?a ?p))
      (at end (decrease (battery ?a) (* 1.3 (* (energy-rate ?a) ?duration))))))

  ; Task 10: follow a moving object (a diver, a vehicle, an animal) that
  ; stays around ?l, with sonar and camera, for its tracking time.
  (:durative-action follow-moving-object
    :parameters (?a - auv ?m - moving-object ?l - location)
    :duration (= ?duration (track-time ?m))
    :condition (and
      (at start (at ?a ?l))
      (at start (moving-object-near ?m ?l))
      (at start (submerged ?a))
      (at start (motion-free ?a))
      (at start (acoustic-free ?a))
      (at start (payload-free ?a))
      (at start (>= (battery ?a) (* 1.5 (* (energy-rate ?a) (track-time ?m)))))
      (at end (>= (battery ?a) (* 1.5 (* (energy-rate ?a) (track-time ?m))))))
    :effect (and
      (at start (not (motion-free ?a)))
      (at start (not (acoustic-free ?a)))
      (at start (not (payload-free ?a)))
      (at end (motion-free ?a))
      (at end (acoustic-free ?a))
      (at end (payload-free ?a))
      (at end (tracked ?m))
      (at end (have-data ?a ?m))
      (at end (decrease (battery ?a) (* 1.5 (* (energy-rate ?a) ?duration)))))))
