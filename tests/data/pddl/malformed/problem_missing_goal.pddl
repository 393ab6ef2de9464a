(define (problem p)
  (:domain blocksworld-typed)
  (:objects a b - block)
  (:init (clear a) (clear b) (on-table a) (on-table b) (arm-empty)))
