; Three objects, three places: swap what lies at home and at work, and bring
; the book to the library.
(define (problem briefcase-p02)
  (:domain briefcase)
  (:objects home office library - location
            paycheck dictionary book - portable)
  (:init (is-at home) (at paycheck home) (at dictionary office) (at book home))
  (:goal (and (at paycheck office) (at dictionary home) (at book library)
              (not (in book)))))
