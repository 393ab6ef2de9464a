(define (domain d)
  (:requirements :strips)
  (:predicates (on ?x ?y))
  (:action a
    :parameters (?x)
    :precondition (on ?x table)
    :effect (not (on ?x table))))
