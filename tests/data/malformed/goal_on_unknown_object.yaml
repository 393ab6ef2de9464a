weave: 1
world:
  floor: {min: [0, 0], max: [2, 2]}
objects:
  - {name: box1, shape: {box: [0.1, 0.1, 0.1]}, pose: [0.5, 1.5, 0]}
robots:
  - {name: bot, footprint: {radius: 0.15}, height: 0.5, start: [0.3, 0.3, 0]}
goals:
  - {object: box1, on: box9}
