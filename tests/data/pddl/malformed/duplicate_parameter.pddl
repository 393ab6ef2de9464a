(define (domain d)
  (:requirements :strips)
  (:predicates (on ?x ?y))
  (:action a
    :parameters (?x ?x)
    :precondition (on ?x ?x)
    :effect (not (on ?x ?x))))
