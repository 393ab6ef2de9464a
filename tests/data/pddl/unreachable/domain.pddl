; One-way roads.
(define (domain one-way)
  (:requirements :strips)
  (:predicates (at ?p) (road ?a ?b))
  (:action drive
    :parameters (?a ?b)
    :precondition (and (at ?a) (road ?a ?b))
    :effect (and (not (at ?a)) (at ?b))))
