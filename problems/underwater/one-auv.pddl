; One AUV, one of every kind of target: the problem the Table I pair test
; (tests/underwater/test_table_one.py) plans on.  Every task of the domain
; can start at time 0 at l0: the vehicle is there, submerged, with the
; data of d0 already on board and a battery that covers any two tasks.
; Durations (velocity 1.5 m/s, modem 1 kbit/s):
;   goto l0->l1 100 s, scan 100 s, image 60 s, measure 80 s, status 20 s,
;   send d0 40 s, monitoring 40 s, follow pipe 100 s, track 90 s.
; The pair test starts the second task 10 s after the first; no allowed pair
; has durations 10 s apart, so two ends never coincide (that would be a
; mutex on (battery auv1), for VAL too).
(define (problem underwater-one-auv)
  (:domain underwater)
  (:objects
    auv1 - auv
    l0 l1 - location
    ar0 - area
    o0 - poi
    d0 - poi
    p0 - pipe
    m0 - moving-object)
  (:init
    (at auv1 l0)
    (submerged auv1)
    (motion-free auv1) (acoustic-free auv1) (payload-free auv1)
    (have-data auv1 d0)
    (area-at ar0 l0)
    (poi-at o0 l0)
    (pipe-route p0 l0 l1)
    (moving-object-near m0 l0)
    (= (velocity auv1) 1.5)
    (= (swath auv1) 40)
    (= (energy-rate auv1) 0.1)
    (= (battery auv1) 10000)
    (= (modem-rate auv1) 1)
    (= (monitor-time auv1) 40)
    (= (distance l0 l1) 150)
    (= (distance l1 l0) 150)
    (= (area-size ar0) 6000)
    (= (image-time o0) 60)
    (= (image-time d0) 60)
    (= (measure-time l0) 80)
    (= (measure-time l1) 80)
    (= (pipe-length p0) 150)
    (= (track-time m0) 90)
    (= (data-size ar0) 50)
    (= (data-size o0) 50)
    (= (data-size d0) 40)
    (= (data-size p0) 50)
    (= (data-size m0) 50)
    (= (status-size) 20))
  ; every task gives back what it holds: true after any plan whose tasks ended
  (:goal (and (motion-free auv1) (acoustic-free auv1) (payload-free auv1))))
