# The Panda on a planar base, mounted 0.45 m up on a 0.4 m square platform whose front edge
# (x = 0.2 m) reaches 5 cm into a 0.3 m high bench (x from 0.15 m): the platform starts in
# collision, though the arm (at 0.45 m and above) is clear of the bench. Without the platform
# line the same file loads (tests/problem/lagriffoul_import_test.cpp).
weave: 1
name: platform-collides
world:
  floor: {min: [-2.0, -2.0], max: [2.0, 2.0]}
  obstacles:
    - name: bench
      shape: {box: [0.3, 0.6, 0.3]}
      pose: [0.3, 0.0, 0.15, 0, 0, 0]
robots:
  - name: panda
    urdf: ../../../examples/robots/franka_panda/panda.urdf
    base: planar
    base_pose: [0, 0, 0.45, 0, 0, 0]
    platform: {size: [0.4, 0.4], height: 0.45}
    hands: 1
    start:
      base: [0, 0, 0]
      panda_joint1: 0.0
      panda_joint2: -0.785
      panda_joint3: 0.0
      panda_joint4: -2.356
      panda_joint5: 0.0
      panda_joint6: 1.571
      panda_joint7: 0.785
      panda_finger_joint1: 0.04
