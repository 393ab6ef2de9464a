(define (domain d)
  (:requirements :strips :teleportation)
  (:predicates (p ?x)))
