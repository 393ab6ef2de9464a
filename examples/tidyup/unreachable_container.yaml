# No plan: the container stands in a closed room that the robot cannot enter.
weave: 1
name: tidyup-unreachable-container
world:
  floor: {min: [0.0, 0.0], max: [2.5, 2.5]}
  obstacles:
    - name: wall_x           # walls around the top right corner, no doorway
      shape: {box: [0.1, 1.0, 0.6]}
      pose: [1.5, 2.0, 0.3, 0, 0, 0]
    - name: wall_y
      shape: {box: [1.1, 0.1, 0.6]}
      pose: [1.95, 1.5, 0.3, 0, 0, 0]
containers:
  - name: bin
    pose: [2.1, 2.1, 0.0]
    size: [0.4, 0.4, 0.15]
objects:
  - {name: cube, shape: {box: [0.12, 0.12, 0.12]}, pose: [0.6, 0.6, 0.0], hands: 2}
robots:
  - name: nao
    footprint: {radius: 0.15}
    height: 0.58
    start: [0.3, 0.3, 0.0]
goals:
  - {object: cube, in: bin}
