# No plan: two cubes for a bin with room for one.
weave: 1
name: tidyup-full-container
world:
  floor: {min: [0, 0], max: [2.5, 2.5]}
containers:
  - {name: bin, pose: [1.25, 2.2, 0], size: [0.18, 0.18, 0.1]}
objects:
  - {name: a, shape: {box: [0.12, 0.12, 0.12]}, pose: [0.5, 0.5, 0]}
  - {name: b, shape: {box: [0.12, 0.12, 0.12]}, pose: [1.0, 0.5, 0]}
robots:
  - {name: r, footprint: {radius: 0.15}, start: [1.5, 0.5, 0]}
goals:
  - {object: a, in: bin}
  - {object: b, in: bin}
