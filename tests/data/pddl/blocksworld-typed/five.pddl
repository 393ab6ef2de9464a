; Five blocks: two towers rearranged into one. Optimal: 12 steps.
(define (problem five)
  (:domain blocksworld-typed)
  (:objects a b c d e - block)
  (:init (on-table a) (on b a) (clear b) (on-table c) (on d c) (on e d) (clear e) (arm-empty))
  (:goal (and (on e a) (on a c) (on c b) (on-table b))))
