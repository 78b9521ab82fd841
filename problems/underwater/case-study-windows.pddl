; The case study with time windows (domains/underwater-windows.pddl): the
; problems/underwater/case-study.pddl mission, where a vehicle may send data
; (comm-send-data) only while the support ship is in its acoustic range,
; (comm-window AUV), and survey an area (scan-area) only while the area is
; open, (area-open AREA).  The windows are timed initial literals placed
; around the steps of the reference plan problems/underwater/case-study.plan
; (planner.generate.schedule_windows: each step widened by its duration plus
; 60 s on both sides, whole seconds, overlapping windows merged), so
; that plan, shipped again as case-study-windows.plan, respects them.  The
; comm windows are the ship's passes over the work site, the same for every
; vehicle: one pass, 571-2369 s, around the transfers of the reference plan.
;
; The case study of section VII of the paper: five heterogeneous AUVs and six
; main tasks, three side-scan surveys (scan-area, Task 3) and three images
; (take-image, Task 4).
;
; The operators want every area scanned and every object photographed, the
; data of all six sent home over the acoustic modem (comm-send-data), a
; status report from every vehicle (comm-status-report) and every vehicle
; back at the support vessel ("base") for recovery.  The vehicles start at
; base, under water, so each main task needs a goto (Task 2) to its site and
; a goto back; as in the paper all tasks are below the surface, so no Task 1.
; A plan has about 27 tasks (problems/underwater/case-study.plan has 27; the
; paper's plan had 29 active genes, agent genes included), and one vehicle
; at site-a can scan area-a and photograph wreck-a at the same time
; (Table I allows 3-4), while every vehicle can send data or report during
; a move (2-7, 2-6).
;
; Where the numbers come from.  The paper gives no numbers; these are
; assumptions, chosen to be typical of small survey AUVs:
;
; - Geometry: a 3 km x 2 km work site; the support vessel at (0, 0) m and
;   five sites at (x, y) = site-a (800, 1200), site-b (1800, 400), site-c
;   (-900, 1000), site-d (1400, 1700), site-e (-600, 400).  Distances are the
;   straight-line distances, rounded to the metre (symmetric).
; - Vehicles (cruise speed m/s, sonar swath m, cruise power kW, modem
;   kbit/s), after the published figures of common vehicles:
;     auv1 1.5 60  0.11 1.0   a REMUS 100 class vehicle
;     auv2 2.0 100 0.25 2.0   a larger survey AUV (Bluefin-12 class)
;     auv3 1.3 50  0.07 0.6   an Iver3 class vehicle, slow and frugal
;     auv4 2.2 70  0.20 1.2   a fast vehicle (Gavia class)
;     auv5 1.0 30  0.05 0.5   a small inspection vehicle
;   Acoustic modems carry 0.1-15 kbit/s; 0.5-2 kbit/s is a robust rate at
;   1-2 km range.  Cruise power is battery capacity over endurance (e.g.
;   1 kWh over about 9 h at 1.5 m/s for a REMUS 100: 0.11 kW).
; - Battery at deployment (kJ; 1 kWh = 3600 kJ): auv1 3600 (a full 1 kWh
;   pack), auv2 5400, auv3 1800, auv4 2000 (partly charged), auv5 150 (at
;   the end of an earlier dive: enough for the near site-e and back, about
;   80 kJ, not for site-d and back, about 220 kJ).
; - Areas (m^2): area-a 300 x 200, area-b 400 x 250, area-c 250 x 200 m
;   boxes, each surveyed from its site; survey time area / (speed * swath).
; - Objects: wreck-a lies inside area-a (site-a), rock-d at site-d,
;   anchor-e at site-e; image times 120, 90, 150 s (approach, lights, a few
;   exposures).
; - Data to send (kbit): a sonar contact list with snippets per area (200,
;   300, 150), a compressed thumbnail per image (240, 180, 120); a status
;   message is 16 kbit.
; - measure-time 300 s everywhere (unused by the goal; defined so that
;   measure tasks ground).
(define (problem underwater-case-study-windows)
  (:domain underwater-windows)
  (:objects
    auv1 auv2 auv3 auv4 auv5 - auv
    base site-a site-b site-c site-d site-e - location
    area-a area-b area-c - area
    wreck-a rock-d anchor-e - poi)
  (:init
    (at auv1 base) (submerged auv1)
    (motion-free auv1) (acoustic-free auv1) (payload-free auv1)
    (= (velocity auv1) 1.5) (= (swath auv1) 60) (= (energy-rate auv1) 0.11)
    (= (battery auv1) 3600) (= (modem-rate auv1) 1.0) (= (monitor-time auv1) 60)
    (at auv2 base) (submerged auv2)
    (motion-free auv2) (acoustic-free auv2) (payload-free auv2)
    (= (velocity auv2) 2.0) (= (swath auv2) 100) (= (energy-rate auv2) 0.25)
    (= (battery auv2) 5400) (= (modem-rate auv2) 2.0) (= (monitor-time auv2) 60)
    (at auv3 base) (submerged auv3)
    (motion-free auv3) (acoustic-free auv3) (payload-free auv3)
    (= (velocity auv3) 1.3) (= (swath auv3) 50) (= (energy-rate auv3) 0.07)
    (= (battery auv3) 1800) (= (modem-rate auv3) 0.6) (= (monitor-time auv3) 60)
    (at auv4 base) (submerged auv4)
    (motion-free auv4) (acoustic-free auv4) (payload-free auv4)
    (= (velocity auv4) 2.2) (= (swath auv4) 70) (= (energy-rate auv4) 0.2)
    (= (battery auv4) 2000) (= (modem-rate auv4) 1.2) (= (monitor-time auv4) 60)
    (at auv5 base) (submerged auv5)
    (motion-free auv5) (acoustic-free auv5) (payload-free auv5)
    (= (velocity auv5) 1.0) (= (swath auv5) 30) (= (energy-rate auv5) 0.05)
    (= (battery auv5) 150) (= (modem-rate auv5) 0.5) (= (monitor-time auv5) 60)
    (area-at area-a site-a) (= (area-size area-a) 60000) (= (data-size area-a) 200)
    (area-at area-b site-b) (= (area-size area-b) 100000) (= (data-size area-b) 300)
    (area-at area-c site-c) (= (area-size area-c) 50000) (= (data-size area-c) 150)
    (poi-at wreck-a site-a) (= (image-time wreck-a) 120) (= (data-size wreck-a) 240)
    (poi-at rock-d site-d) (= (image-time rock-d) 90) (= (data-size rock-d) 180)
    (poi-at anchor-e site-e) (= (image-time anchor-e) 150) (= (data-size anchor-e) 120)
    (= (measure-time base) 300)
    (= (measure-time site-a) 300)
    (= (measure-time site-b) 300)
    (= (measure-time site-c) 300)
    (= (measure-time site-d) 300)
    (= (measure-time site-e) 300)
    (= (distance base site-a) 1442)
    (= (distance base site-b) 1844)
    (= (distance base site-c) 1345)
    (= (distance base site-d) 2202)
    (= (distance base site-e) 721)
    (= (distance site-a base) 1442)
    (= (distance site-a site-b) 1281)
    (= (distance site-a site-c) 1712)
    (= (distance site-a site-d) 781)
    (= (distance site-a site-e) 1612)
    (= (distance site-b base) 1844)
    (= (distance site-b site-a) 1281)
    (= (distance site-b site-c) 2766)
    (= (distance site-b site-d) 1360)
    (= (distance site-b site-e) 2400)
    (= (distance site-c base) 1345)
    (= (distance site-c site-a) 1712)
    (= (distance site-c site-b) 2766)
    (= (distance site-c site-d) 2404)
    (= (distance site-c site-e) 671)
    (= (distance site-d base) 2202)
    (= (distance site-d site-a) 781)
    (= (distance site-d site-b) 1360)
    (= (distance site-d site-c) 2404)
    (= (distance site-d site-e) 2385)
    (= (distance site-e base) 721)
    (= (distance site-e site-a) 1612)
    (= (distance site-e site-b) 2400)
    (= (distance site-e site-c) 671)
    (= (distance site-e site-d) 2385)
    ; the windows (timed initial literals)
    (at 234 (area-open area-a)) (at 2355 (not (area-open area-a)))
    (at 362 (area-open area-b)) (at 1983 (not (area-open area-b)))
    (at 205 (area-open area-c)) (at 2634 (not (area-open area-c)))
    (at 571 (comm-window auv1)) (at 2369 (not (comm-window auv1)))
    (at 571 (comm-window auv2)) (at 2369 (not (comm-window auv2)))
    (at 571 (comm-window auv3)) (at 2369 (not (comm-window auv3)))
    (at 571 (comm-window auv4)) (at 2369 (not (comm-window auv4)))
    (at 571 (comm-window auv5)) (at 2369 (not (comm-window auv5)))
    (= (status-size) 16))

  (:goal (and
    (scanned area-a) (scanned area-b) (scanned area-c)
    (imaged wreck-a) (imaged rock-d) (imaged anchor-e)
    (data-sent area-a) (data-sent area-b) (data-sent area-c)
    (data-sent wreck-a) (data-sent rock-d) (data-sent anchor-e)
    (status-reported auv1) (status-reported auv2) (status-reported auv3)
    (status-reported auv4) (status-reported auv5)
    (at auv1 base) (at auv2 base) (at auv3 base) (at auv4 base) (at auv5 base)))
  (:metric minimize (total-time)))
