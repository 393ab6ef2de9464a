; Two switches that exclude each other: each can be turned on only while the other is off, and
; nothing turns a switch off. Both are reachable as facts, never together.
(define (domain exclusive)
  (:requirements :strips :negative-preconditions :universal-preconditions :disjunctive-preconditions)
  (:predicates (on ?s) (switch ?s) (excludes ?a ?b))
  (:action turn-on
    :parameters (?s)
    :precondition (and (switch ?s) (not (on ?s))
                       (forall (?t) (imply (excludes ?s ?t) (not (on ?t)))))
    :effect (on ?s)))
