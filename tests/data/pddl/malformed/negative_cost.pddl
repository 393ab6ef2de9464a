(define (domain d)
  (:requirements :strips :action-costs)
  (:predicates (p ?x))
  (:functions (total-cost) - number)
  (:action a
    :parameters (?x)
    :precondition (p ?x)
    :effect (and (not (p ?x)) (increase (total-cost) -3))))
