# Tidy-up, scenario 3 (Kaiser et al., Fig. 4): three cubes go into the container behind the wall
# on the right. Cube A stands in the doorway and blocks it; it can only be picked up from the
# left, where cube B stands. B cannot go to the container first (the doorway is blocked), so the
# robot must put B down at an intermediate placement, carry A through, then come back for B:
# the objects cannot be cleaned up one after another.
weave: 1
name: tidyup-scenario3
world:
  floor: {min: [0.0, 0.0], max: [2.5, 2.5]}
  obstacles:
    - name: wall_low         # the wall at x = 1.7; the doorway is y in [1.6, 2.0]
      shape: {box: [0.1, 1.6, 0.6]}
      pose: [1.7, 0.8, 0.3, 0, 0, 0]
    - name: wall_high
      shape: {box: [0.1, 0.5, 0.6]}
      pose: [1.7, 2.25, 0.3, 0, 0, 0]
containers:
  - name: red_container
    pose: [2.25, 0.4, 0.0]
    size: [0.4, 0.4, 0.15]
    accepts: [cube]
objects:
  - {name: cube_a, class: cube, shape: {box: [0.12, 0.12, 0.12]}, pose: [1.7, 1.8, 0.0], hands: 2}
  - {name: cube_b, class: cube, shape: {box: [0.12, 0.12, 0.12]}, pose: [1.3, 1.8, 0.0], hands: 2}
  - {name: cube_c, class: cube, shape: {box: [0.12, 0.12, 0.12]}, pose: [0.8, 0.8, 0.0], hands: 2}
robots:
  - name: nao
    footprint: {radius: 0.15}
    height: 0.58
    hands: 2
    start: [0.5, 0.5, 0.0]
goals:
  - {object: cube_a, in: red_container}
  - {object: cube_b, in: red_container}
  - {object: cube_c, in: red_container}
