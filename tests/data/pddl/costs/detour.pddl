; a -> d directly costs 10 (1 step); a -> b -> c -> d costs 3 (3 steps). The step-optimal plan
; is the direct road; the cost-optimal plan is the detour.
(define (problem detour)
  (:domain roads)
  (:objects a b c d - place)
  (:init (at a) (road a d) (road a b) (road b c) (road c d)
         (= (length a d) 10) (= (length a b) 1) (= (length b c) 1) (= (length c d) 1)
         (= (total-cost) 0))
  (:goal (at d))
  (:metric minimize (total-cost)))
