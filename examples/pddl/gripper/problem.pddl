; Gripper, IPC 1998 prob01: four balls from room a to room b with two grippers.
(define (problem gripper-x-1)
  (:domain gripper)
  (:objects rooma roomb - room ball4 ball3 ball2 ball1 - ball left right - gripper)
  (:init (at-robby rooma) (free left) (free right)
         (at ball4 rooma) (at ball3 rooma) (at ball2 rooma) (at ball1 rooma))
  (:goal (and (at ball4 roomb) (at ball3 roomb) (at ball2 roomb) (at ball1 roomb))))
