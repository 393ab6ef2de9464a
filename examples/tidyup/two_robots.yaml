# Tidy-up with two robots: a 4 m x 3 m room, two humanoid-sized mobile bases starting in the two
# bottom corners, two buckets and two cubes to bring into the container of their class (buckets
# to the blue container, top left; cubes to the red container, top right), a table in between.
# Each robot can do everything (two hands each), so the solver chooses who carries what; the
# parallel schedule (docs/plan-format.md, "Schedule") lets both work at the same time where
# their motions do not meet.
weave: 1
name: tidyup-two-robots
world:
  floor: {min: [0.0, 0.0], max: [4.0, 3.0]}
  obstacles:
    - name: table            # in the middle of the room, between the containers
      shape: {box: [0.6, 0.4, 0.4]}
      pose: [2.0, 2.3, 0.2, 0, 0, 0]
containers:
  - name: red_container      # for cubes, top right corner
    pose: [3.7, 2.7, 0.0]
    size: [0.4, 0.4, 0.15]
    wall: 0.02
    accepts: [cube]
  - name: blue_container     # for buckets, top left corner
    pose: [0.3, 2.7, 0.0]
    size: [0.4, 0.4, 0.15]
    wall: 0.02
    accepts: [bucket]
objects:
  - {name: bucket1, class: bucket, shape: {cylinder: {radius: 0.06, length: 0.12}}, pose: [0.9, 0.9, 0.0], hands: 1, mass: 0.2}
  - {name: bucket2, class: bucket, shape: {cylinder: {radius: 0.06, length: 0.12}}, pose: [1.4, 1.6, 0.0], hands: 1, mass: 0.2}
  - {name: cube1,   class: cube,   shape: {box: [0.12, 0.12, 0.12]}, pose: [3.1, 0.9, 0.0], hands: 2, mass: 0.15}
  - {name: cube2,   class: cube,   shape: {box: [0.12, 0.12, 0.12]}, pose: [2.6, 1.6, 0.0], hands: 2, mass: 0.15}
robots:
  - name: robot_a
    footprint: {radius: 0.15}
    height: 0.58
    hands: 2
    reach: 0.3
    start: [0.5, 0.3, 0.0]
  - name: robot_b
    footprint: {radius: 0.15}
    height: 0.58
    hands: 2
    reach: 0.3
    start: [3.5, 0.3, 3.14159265]
goals:
  - {object: bucket1, in: blue_container}
  - {object: bucket2, in: blue_container}
  - {object: cube1,   in: red_container}
  - {object: cube2,   in: red_container}
