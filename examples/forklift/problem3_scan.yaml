# Forklifts, problem 3: the flat box must be scanned before it is delivered. The scanner stands in
# scanner_area (top middle of the room); scan.pddl's scan needs the robot to hold the box there,
# so a forklift picks the flat box, carries it to scanner_area, scans it and carries it on to
# goal_area, all in one Move (docs/symbolic-actions.md). No wall: the scan is the only detour.
weave: 1
name: forklift-problem3-scan
pddl: scan.pddl
init: ["(scanner-at scanner_area)"]
world:
  floor: {min: [0.0, 0.0], max: [6.0, 4.0]}
  obstacles:
    - {name: scanner, shape: {box: [0.6, 0.2, 0.9]}, pose: [3.0, 3.85, 0.45, 0, 0, 0]}
    - {name: shelf, shape: {box: [0.8, 0.4, 0.9]}, pose: [0.6, 3.7, 0.45, 0, 0, 0]}
    - {name: table, shape: {box: [0.8, 0.6, 0.7]}, pose: [5.4, 3.5, 0.35, 0, 0, 0]}
regions:
  - name: goal_area
    polygon: [[4.6, 0.4], [5.6, 0.4], [5.6, 1.4], [4.6, 1.4]]
  - name: scanner_area
    polygon: [[2.5, 2.6], [3.5, 2.6], [3.5, 3.4], [2.5, 3.4]]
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
  - {fact: "(scanned flat_box)"}
  - {object: flat_box, in: goal_area}
