; No road leads to the island: proven infeasible by reachability, before any SMT call.
(define (problem island)
  (:domain one-way)
  (:objects town farm harbour island)
  (:init (at town) (road town farm) (road farm harbour) (road harbour town) (road island town))
  (:goal (at island)))
