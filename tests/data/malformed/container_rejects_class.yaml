weave: 1
world:
  floor: {min: [0, 0], max: [2, 2]}
containers:
  - {name: bin, pose: [1.5, 1.5, 0], size: [0.3, 0.3, 0.1], accepts: [cube]}
objects:
  - {name: ball, class: ball, shape: {sphere: {radius: 0.05}}, pose: [0.5, 0.5, 0]}
goals:
  - {object: ball, in: bin}
