weave: 1
world:
  floor: {min: [-1, -1], max: [1, 1]}
robots:
  - name: arm
    urdf: ../../../examples/robots/franka_panda/panda.urdf
    base_pose: [0, 0, 0, 0, 0, 0]
    start: {panda_joint9: 0.0}
