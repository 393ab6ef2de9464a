(define (domain d)
  (:requirements :strips :conditional-effects)
  (:predicates (p ?x) (q ?x))
  (:action a
    :parameters (?x)
    :precondition (when (p ?x) (q ?x))
    :effect (q ?x)))
