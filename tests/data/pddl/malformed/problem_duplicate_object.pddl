(define (problem p)
  (:domain blocksworld-typed)
  (:objects a b
            a - block)
  (:init (clear a) (clear b) (on-table a) (on-table b) (arm-empty))
  (:goal (on a b)))
