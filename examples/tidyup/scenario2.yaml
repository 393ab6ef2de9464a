# Tidy-up, scenario 2 (Kaiser et al., Table I): only Cylinder 1 is to be cleaned up, but two
# clutter objects stand in the only doorway between the robot and the container. Each of them
# alone already leaves too little room for the robot: both must be pushed aside (move-aside,
# without a grasp), then the cylinder can be carried through.
weave: 1
name: tidyup-scenario2
world:
  floor: {min: [0.0, 0.0], max: [2.5, 2.5]}
  obstacles:
    - name: wall_left        # the room is split at y = 1.25; the doorway is x in [1.0, 1.5]
      shape: {box: [1.0, 0.1, 0.6]}
      pose: [0.5, 1.25, 0.3, 0, 0, 0]
    - name: wall_right
      shape: {box: [1.0, 0.1, 0.6]}
      pose: [2.0, 1.25, 0.3, 0, 0, 0]
containers:
  - name: blue_container
    pose: [2.25, 2.25, 0.0]
    size: [0.4, 0.4, 0.15]
    accepts: [bucket]
objects:
  - {name: cylinder1, class: bucket, shape: {cylinder: {radius: 0.06, length: 0.12}}, pose: [0.5, 0.6, 0.0], hands: 1}
  - {name: ball_a, class: ball, shape: {sphere: {radius: 0.06}}, pose: [1.15, 1.25, 0.0], clutter: true}
  - {name: ball_b, class: ball, shape: {sphere: {radius: 0.06}}, pose: [1.35, 1.25, 0.0], clutter: true}
robots:
  - name: nao
    footprint: {radius: 0.15}
    height: 0.58
    hands: 2
    start: [0.5, 0.3, 0.0]
goals:
  - {object: cylinder1, in: blue_container}
