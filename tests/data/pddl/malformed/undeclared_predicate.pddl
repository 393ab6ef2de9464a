(define (domain d)
  (:requirements :strips)
  (:predicates (p ?x))
  (:action a
    :parameters (?x)
    :precondition (and (p ?x) (q ?x))
    :effect (not (p ?x))))
