weave: 1
world:
  floor: {min: [0, 0], max: [2, 2]}
objects:
  - {name: box1, shape: {box: [0.1, 0.1, 0.1]}, pose: [0.5, 1.5, 0]}
robots:
  - name: bot
    footprint: {radius: 0.15}
    start: [0.5, 0.5, 0]
    max_acceleration: [1.0, 1.0]
goals: []
