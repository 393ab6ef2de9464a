; Five blocks: the tower e-d-c (c at the bottom) and b on a become one tower a-b-c-d-e.
(define (problem blocks-five)
  (:domain blocksworld)
  (:objects a b c d e)
  (:init (arm-empty)
         (on-table c) (on d c) (on e d) (clear e)
         (on-table a) (on b a) (clear b))
  (:goal (and (on a b) (on b c) (on c d) (on d e))))
