# Forklifts, problem 2 without the key (see problem2.yaml): no key position, so get-key never
# applies and the door stays closed. The only way: forklift_a hands the flat box to forklift_b
# through the window.
weave: 1
name: forklift-problem2-handover
pddl: door_key.pddl
init: ["(door-position door_area)"]  # no key anywhere: the door stays closed
world:
  floor: {min: [0.0, 0.0], max: [6.0, 4.0]}
  obstacles:
    - {name: wall_south, shape: {box: [0.1, 1.6, 1.0]}, pose: [3.0, 0.8, 0.5, 0, 0, 0]}
    - {name: window_sill, shape: {box: [0.1, 0.8, 0.3]}, pose: [3.0, 2.0, 0.15, 0, 0, 0]}
    - {name: window_lintel, shape: {box: [0.1, 0.8, 0.35]}, pose: [3.0, 2.0, 0.825, 0, 0, 0]}
    - {name: wall_middle, shape: {box: [0.1, 0.6, 1.0]}, pose: [3.0, 2.7, 0.5, 0, 0, 0]}
    - {name: door, shape: {box: [0.1, 1.0, 1.0]}, pose: [3.0, 3.5, 0.5, 0, 0, 0], present_unless: "(door-open)"}
    - {name: shelf, shape: {box: [0.8, 0.4, 0.9]}, pose: [0.6, 3.7, 0.45, 0, 0, 0]}        # furniture
    - {name: table, shape: {box: [0.8, 0.6, 0.7]}, pose: [5.4, 3.5, 0.35, 0, 0, 0]}
regions:
  - name: goal_area
    polygon: [[4.6, 0.4], [5.6, 0.4], [5.6, 1.4], [4.6, 1.4]]
  - name: key_area
    polygon: [[0.2, 0.2], [0.9, 0.2], [0.9, 0.8], [0.2, 0.8]]
  - name: door_area
    polygon: [[2.2, 3.1], [2.8, 3.1], [2.8, 3.9], [2.2, 3.9]]
objects:
  - {name: flat_box, shape: {box: [0.4, 0.3, 0.08]}, pose: [1.2, 1.0, 0.0], hands: 1}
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
