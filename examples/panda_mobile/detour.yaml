# The Panda on a planar base (0.45 m up on a 0.4 m square platform) moves a cube from table_a to
# table_b. A wall stands between the tables and spans every straight drive between their base
# stations, directly or through one corner: the base has to plan its way around one of the
# wall's ends (1 m gaps to the floor's edges). docs/arms.md, "Mobile base".
weave: 1
name: panda-mobile-detour
world:
  floor: {min: [-3.0, -3.0], max: [3.0, 3.0]}
  obstacles:
    - name: table_a
      shape: {box: [0.6, 0.6, 0.7]}
      pose: [-1.7, 0.0, 0.35, 0, 0, 0]
    - name: table_b
      shape: {box: [0.6, 0.6, 0.7]}
      pose: [1.7, 0.0, 0.35, 0, 0, 0]
    - name: wall
      shape: {box: [0.1, 4.0, 1.2]}
      pose: [0.0, 0.0, 0.6, 0, 0, 0]
regions:
  - name: table_a_surface
    box: {min: [-2.0, -0.3], max: [-1.4, 0.3]}
    on: table_a
  - name: table_b_surface
    box: {min: [1.4, -0.3], max: [2.0, 0.3]}
    on: table_b
objects:
  - name: cube
    shape: {box: [0.05, 0.05, 0.1]}
    pose: [-1.55, 0.0, 0.751, 0, 0, 0]
robots:
  - name: panda
    urdf: ../robots/franka_panda/panda.urdf
    base: planar
    base_pose: [0, 0, 0.45, 0, 0, 0]
    platform: {size: [0.4, 0.4], height: 0.45}
    hands: 1
    start:
      base: [-0.8, -1.2, 0]
      panda_joint1: 0.0
      panda_joint2: -0.785
      panda_joint3: 0.0
      panda_joint4: -2.356
      panda_joint5: 0.0
      panda_joint6: 1.571
      panda_joint7: 0.785
      panda_finger_joint1: 0.04
goals:
  - {object: cube, in: table_b_surface}
