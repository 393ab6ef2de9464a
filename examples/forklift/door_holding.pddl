; The forklifts' door, opened by carrying the flat box (its tag opens the door) into the door
; position: open-door needs (holding ?r flat_box), so the door opens inside the Move of the flat
; box, and the rest of that Move (through the door) is planned with the door open
; (docs/symbolic-actions.md).
(define (domain door-holding)
  (:requirements :strips :typing :negative-preconditions)
  (:types robot region)
  (:constants flat_box - object)
  (:predicates (robot-in ?r - robot ?g - region)
               (holding ?r - robot ?o - object)
               (door-position ?g - region)
               (door-open))
  (:action open-door
    :parameters (?r - robot ?g - region)
    :precondition (and (door-position ?g) (robot-in ?r ?g) (holding ?r flat_box) (not (door-open)))
    :effect (door-open)))
