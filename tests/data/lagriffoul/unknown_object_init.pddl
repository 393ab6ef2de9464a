; The problem of small_scene.xml: the stick stays on the table, the hand ends empty.
(define (problem small)
 (:domain clutter)
 (:objects
  table1 -surface
  hand -manipulator
  bs1 -objs)
 (:init
  (on-surface bs2 table1) (arm-empty hand))
 (:goal (and (on-surface bs1 table1) (arm-empty hand))))
