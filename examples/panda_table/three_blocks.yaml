# A Panda arm at a table with three blocks: bring every block into the goal area on the table.
# Blocks rest 2 mm above the table top: a carried block must not start touching its support
# (docs/arms.md: no collision allowance for resting contact yet).
weave: 1
name: panda-three-blocks
world:
  floor: {min: [-0.5, -1.0], max: [1.5, 1.0]}
  obstacles:
    - name: table
      shape: {box: [1.0, 1.2, 0.7]}
      pose: [0.45, 0.0, 0.35, 0, 0, 0]
regions:
  - name: goal_area
    box: {min: [0.35, 0.25], max: [0.65, 0.5]}
    on: table
  - name: start_area
    box: {min: [0.35, -0.5], max: [0.65, -0.2]}
    on: table
objects:
  - {name: block_a, class: block, shape: {box: [0.05, 0.05, 0.05]}, pose: [0.45, -0.30, 0.727, 0, 0, 0], grasps: {generate: [top, side]}}
  - {name: block_b, class: block, shape: {box: [0.05, 0.05, 0.05]}, pose: [0.55, -0.35, 0.727, 0, 0, 0.3], grasps: {generate: [top, side]}}
  - {name: block_c, class: block, shape: {box: [0.05, 0.05, 0.05]}, pose: [0.50, -0.42, 0.727, 0, 0, 0], grasps: {generate: [top]}}
robots:
  - name: panda
    urdf: ../robots/franka_panda/panda.urdf
    base: fixed
    base_pose: [0.0, 0.0, 0.7, 0, 0, 0]
    hands: 1
    start:
      panda_joint1: 0.0
      panda_joint2: -0.785
      panda_joint3: 0.0
      panda_joint4: -2.356
      panda_joint5: 0.0
      panda_joint6: 1.571
      panda_joint7: 0.785
      panda_finger_joint1: 0.04
    allowed_collisions:
      - [panda_link0, table]   # the arm is bolted to the table top
goals:
  - {object: block_a, in: goal_area}
  - {object: block_b, in: goal_area}
  - {object: block_c, in: goal_area}
