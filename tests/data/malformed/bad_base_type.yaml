weave: 1
world:
  floor: {min: [-1, -1], max: [1, 1]}
robots:
  - name: arm
    urdf: ../../../examples/robots/franka_panda/panda.urdf
    base: wheeled
    start: {panda_joint4: -1.5}
