# Forklifts, problem 3 with the door (problem2_door.yaml's walls, no window, no key): the door
# opens only for a forklift holding the flat box at the door position (door_holding.pddl). One
# Move: forklift_a picks the flat box, carries it to door_area with the door closed, opens the
# door, and carries the box on through the door to goal_area, that leg planned with the door open.
weave: 1
name: forklift-problem3-door-holding
pddl: door_holding.pddl
init: ["(door-position door_area)"]
world:
  floor: {min: [0.0, 0.0], max: [6.0, 4.0]}
  obstacles:
    - {name: wall_south, shape: {box: [0.1, 1.6, 1.0]}, pose: [3.0, 0.8, 0.5, 0, 0, 0]}
    - {name: wall_closed, shape: {box: [0.1, 0.8, 1.0]}, pose: [3.0, 2.0, 0.5, 0, 0, 0]}      # no window
    - {name: wall_middle, shape: {box: [0.1, 0.6, 1.0]}, pose: [3.0, 2.7, 0.5, 0, 0, 0]}
    - {name: door, shape: {box: [0.1, 1.0, 1.0]}, pose: [3.0, 3.5, 0.5, 0, 0, 0], present_unless: "(door-open)"}
    - {name: shelf, shape: {box: [0.8, 0.4, 0.9]}, pose: [0.6, 3.7, 0.45, 0, 0, 0]}        # furniture
    - {name: table, shape: {box: [0.8, 0.6, 0.7]}, pose: [5.4, 3.5, 0.35, 0, 0, 0]}
regions:
  - name: goal_area
    polygon: [[4.6, 0.4], [5.6, 0.4], [5.6, 1.4], [4.6, 1.4]]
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
