# The Sussman anomaly with a Panda arm at a table: C stands on A, B on the table; the goal is the
# tower A on B on C. Solving it needs the subgoals interleaved: C aside first, then B on C, then A
# on B. Objects rest 2 mm above what carries them (docs/arms.md: the arm graph's rest gap).
weave: 1
name: panda-sussman
world:
  floor: {min: [-0.5, -1.0], max: [1.5, 1.0]}
  obstacles:
    - name: table
      shape: {box: [1.0, 1.2, 0.7]}
      pose: [0.45, 0.0, 0.35, 0, 0, 0]
regions:
  - name: table_top
    box: {min: [0.35, -0.3], max: [0.65, 0.3]}
    on: table
objects:
  - {name: block_a, class: block, shape: {box: [0.05, 0.05, 0.05]}, pose: [0.5, -0.15, 0.727, 0, 0, 0], grasps: {generate: [top]}}
  - {name: block_b, class: block, shape: {box: [0.05, 0.05, 0.05]}, pose: [0.5, 0.15, 0.727, 0, 0, 0], grasps: {generate: [top]}}
  - {name: block_c, class: block, shape: {box: [0.05, 0.05, 0.05]}, pose: [0.5, -0.15, 0.779, 0, 0, 0], grasps: {generate: [top]}}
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
  - {object: block_a, on: block_b}
  - {object: block_b, on: block_c}
