; hall - study - vault (locked; its key lies in the study); hall - garden. Optimal: 8 steps
; (study, take, vault, study, hall, garden, hall, finish), checked by breadth-first search.
(define (problem tour)
  (:domain rooms)
  (:objects study vault garden - room brass - key)
  (:init (at hall) (visited hall) (door hall study) (door study vault) (door garden hall)
         (locked vault) (opens brass vault) (key-in brass study))
  (:goal (done)))
