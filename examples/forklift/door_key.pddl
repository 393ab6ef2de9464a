; The forklifts' door and key (problem 2 of the aSyMov paper, ../../../shared/seeds): a magnetic
; key lies at a key position; a forklift that has it opens the door standing at the door position.
; robot-in is weave's built-in geometric predicate (docs/symbolic-actions.md): it holds when the
; robot's base stands inside the region. The door itself is an obstacle of the problem file with
; present_unless: "(door-open)".
(define (domain door-key)
  (:requirements :strips :typing :negative-preconditions)
  (:types robot region)
  (:predicates (robot-in ?r - robot ?g - region)
               (key-position ?g - region)
               (door-position ?g - region)
               (have-magnetic-key ?r - robot)
               (door-open))
  (:action get-key
    :parameters (?r - robot ?g - region)
    :precondition (and (key-position ?g) (robot-in ?r ?g) (not (have-magnetic-key ?r)))
    :effect (have-magnetic-key ?r))
  (:action open-door
    :parameters (?r - robot ?g - region)
    :precondition (and (door-position ?g) (robot-in ?r ?g) (have-magnetic-key ?r) (not (door-open)))
    :effect (door-open)))
