; The briefcase world (Pednault): moving the briefcase moves everything in it (conditional
; effects under forall).
(define (domain briefcase)
  (:requirements :typing :conditional-effects :negative-preconditions)
  (:types location portable)
  (:predicates (at-b ?l - location) (at ?o - portable ?l - location) (in ?o - portable))
  (:action move
    :parameters (?from ?to - location)
    :precondition (and (at-b ?from) (not (at-b ?to)))
    :effect (and (at-b ?to) (not (at-b ?from))
                 (forall (?o - portable)
                   (when (in ?o) (and (at ?o ?to) (not (at ?o ?from)))))))
  (:action put-in
    :parameters (?o - portable ?l - location)
    :precondition (and (at ?o ?l) (at-b ?l) (not (in ?o)))
    :effect (in ?o))
  (:action take-out
    :parameters (?o - portable)
    :precondition (in ?o)
    :effect (not (in ?o))))
