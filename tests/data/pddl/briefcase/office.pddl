; Take the dictionary to the office and bring the briefcase back home; the paycheck stays at
; home, out of the briefcase. Optimal: 4 steps (put-in, move, take-out, move).
(define (problem office)
  (:domain briefcase)
  (:objects home office - location dictionary paycheck - portable)
  (:init (at-b home) (at dictionary home) (at paycheck home))
  (:goal (and (at-b home) (at dictionary office) (at paycheck home) (not (in paycheck)))))
