; The goal needs both switches on: no plan at any horizon, although reachability allows it.
(define (problem both)
  (:domain exclusive)
  (:objects left right)
  (:init (switch left) (switch right) (excludes left right) (excludes right left))
  (:goal (and (on left) (on right))))
