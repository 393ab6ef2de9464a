(define (domain d)
  (:requirements :strips)
  (:predicates (on ?x ?y))
  (:action a
    :parameters (?x ?y)
    :precondition (on ?x ?z)
    :effect (not (on ?x ?y))))
