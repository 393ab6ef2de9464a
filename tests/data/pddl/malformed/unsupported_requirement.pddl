(define (domain d)
  (:requirements :strips :durative-actions)
  (:predicates (p ?x)))
