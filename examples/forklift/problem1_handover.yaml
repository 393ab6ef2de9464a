# Forklifts, problem 1 with the big box fixed in the door (a static obstacle; see problem1.yaml):
# no robot passes the wall. The only way: forklift_a hands the flat box to forklift_b through the
# window, the box at carry height passing between the sill and the lintel.
weave: 1
name: forklift-problem1-handover
world:
  floor: {min: [0.0, 0.0], max: [6.0, 4.0]}
  obstacles:
    - {name: wall_south, shape: {box: [0.1, 1.6, 1.0]}, pose: [3.0, 0.8, 0.5, 0, 0, 0]}
    - {name: window_sill, shape: {box: [0.1, 0.8, 0.3]}, pose: [3.0, 2.0, 0.15, 0, 0, 0]}
    - {name: window_lintel, shape: {box: [0.1, 0.8, 0.35]}, pose: [3.0, 2.0, 0.825, 0, 0, 0]}
    - {name: wall_middle, shape: {box: [0.1, 0.6, 1.0]}, pose: [3.0, 2.7, 0.5, 0, 0, 0]}
    - {name: big_box, shape: {box: [0.5, 0.5, 0.5]}, pose: [3.0, 3.5, 0.25, 0, 0, 0]}      # fixed
    - {name: shelf, shape: {box: [0.8, 0.4, 0.9]}, pose: [0.6, 3.7, 0.45, 0, 0, 0]}        # furniture
    - {name: table, shape: {box: [0.8, 0.6, 0.7]}, pose: [5.4, 3.5, 0.35, 0, 0, 0]}
regions:
  - name: goal_area
    polygon: [[4.6, 0.4], [5.6, 0.4], [5.6, 1.4], [4.6, 1.4]]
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
