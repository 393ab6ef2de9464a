; Scanning while carrying (docs/symbolic-actions.md): a robot holding an object scans it standing
; in a scanner area. holding and robot-in are weave's built-in geometric predicates: the action
; happens inside the Move of the object by that robot, between picking it and placing it (the
; robot carries the object to the scanner area, scans it, and carries it on to its place).
(define (domain scan)
  (:requirements :strips :typing)
  (:types robot region)
  (:predicates (robot-in ?r - robot ?g - region)
               (holding ?r - robot ?o - object)
               (scanner-at ?g - region)
               (scanned ?o - object))
  (:action scan
    :parameters (?r - robot ?o - object ?g - region)
    :precondition (and (holding ?r ?o) (robot-in ?r ?g) (scanner-at ?g))
    :effect (scanned ?o)))
