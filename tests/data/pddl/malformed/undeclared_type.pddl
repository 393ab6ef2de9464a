(define (domain d)
  (:requirements :strips :typing)
  (:types block)
  (:predicates (p ?x - block))
  (:action a
    :parameters (?x - blok)
    :precondition (p ?x)
    :effect (not (p ?x))))
