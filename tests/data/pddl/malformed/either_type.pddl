(define (domain d)
  (:requirements :strips :typing)
  (:types block ball)
  (:predicates (p ?x - (either block ball))))
