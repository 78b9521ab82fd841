; A new object of interest, a pipe section at site-b, must be photographed
; and its thumbnail sent home.
(:event
  (:objects pipe-b - poi)
  (poi-at pipe-b site-b)
  (= (image-time pipe-b) 100)
  (= (data-size pipe-b) 160)
  (:add-goal (imaged pipe-b) (data-sent pipe-b)))
