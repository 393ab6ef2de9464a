# Forklifts, problem 1 (after section 6 of the aSyMov paper, ../shared/seeds): two forklifts on
# either side of a wall, a flat box to bring from the left room to the goal area in the right room.
# The wall at x = 3 has a door (y in [3.0, 4.0]) and a window (y in [1.6, 2.4]). The window is
# an opening between a sill 0.3 m high and a lintel from 0.65 m up: a forklift (0.5 m high)
# cannot pass it, but a box carried with its bottom at 0.4 m passes through it. A big box stands
# in the door and blocks it. Two kinds of solution: a forklift moves the big box aside and a
# forklift carries the flat box through the door, or forklift_a hands the flat box to forklift_b
# through the window. problem1_aside.yaml and problem1_handover.yaml each remove one option.
weave: 1
name: forklift-problem1
world:
  floor: {min: [0.0, 0.0], max: [6.0, 4.0]}
  obstacles:
    - {name: wall_south, shape: {box: [0.1, 1.6, 1.0]}, pose: [3.0, 0.8, 0.5, 0, 0, 0]}
    - {name: window_sill, shape: {box: [0.1, 0.8, 0.3]}, pose: [3.0, 2.0, 0.15, 0, 0, 0]}
    - {name: window_lintel, shape: {box: [0.1, 0.8, 0.35]}, pose: [3.0, 2.0, 0.825, 0, 0, 0]}
    - {name: wall_middle, shape: {box: [0.1, 0.6, 1.0]}, pose: [3.0, 2.7, 0.5, 0, 0, 0]}
    - {name: shelf, shape: {box: [0.8, 0.4, 0.9]}, pose: [0.6, 3.7, 0.45, 0, 0, 0]}        # furniture
    - {name: table, shape: {box: [0.8, 0.6, 0.7]}, pose: [5.4, 3.5, 0.35, 0, 0, 0]}
regions:
  - name: goal_area
    polygon: [[4.6, 0.4], [5.6, 0.4], [5.6, 1.4], [4.6, 1.4]]
objects:
  - {name: flat_box, shape: {box: [0.4, 0.3, 0.08]}, pose: [1.2, 1.0, 0.0], hands: 1}
  - {name: big_box, shape: {box: [0.5, 0.5, 0.5]}, pose: [3.0, 3.5, 0.0], hands: 1}
robots:
  - name: forklift_a
    footprint: {polygon: [[-0.3, -0.2], [0.3, -0.2], [0.3, 0.2], [-0.3, 0.2]]}
    height: 0.5
    hands: 1
    reach: 0.3
    carry_height: 0.4
    start: [1.0, 2.5, 0.0]
  - name: forklift_b
    footprint: {polygon: [[-0.3, -0.2], [0.3, -0.2], [0.3, 0.2], [-0.3, 0.2]]}
    height: 0.5
    hands: 1
    reach: 0.3
    carry_height: 0.4
    start: [4.5, 2.6, 3.14159265]
goals:
  - {object: flat_box, in: goal_area}
