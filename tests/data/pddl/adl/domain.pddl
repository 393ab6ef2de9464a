; A small ADL domain: every room must be visited; a locked room can be entered only holding a key
; that opens it. Uses or, imply, exists, forall, equality and negative preconditions.
(define (domain rooms)
  (:requirements :typing :negative-preconditions :disjunctive-preconditions :equality
                 :existential-preconditions :universal-preconditions)
  (:types room key)
  (:constants hall - room)
  (:predicates (at ?r - room) (door ?a ?b - room) (locked ?r - room) (has ?k - key)
               (opens ?k - key ?r - room) (key-in ?k - key ?r - room) (visited ?r - room) (done))
  (:action move
    :parameters (?from ?to - room)
    :precondition (and (at ?from) (not (= ?from ?to))
                       (or (door ?from ?to) (door ?to ?from))
                       (imply (locked ?to) (exists (?k - key) (and (has ?k) (opens ?k ?to)))))
    :effect (and (not (at ?from)) (at ?to) (visited ?to)))
  (:action take
    :parameters (?k - key ?r - room)
    :precondition (and (at ?r) (key-in ?k ?r) (not (has ?k)))
    :effect (and (has ?k) (not (key-in ?k ?r))))
  (:action finish
    :parameters ()
    :precondition (and (at hall) (forall (?r - room) (visited ?r)))
    :effect (done)))
