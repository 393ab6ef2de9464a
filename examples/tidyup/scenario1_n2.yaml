# Tidy-up, scenario 1 (Kaiser et al., "Integrated task and motion planning for a humanoid tidying
# up", Fig. 7 and Table I): a 2.5 m x 2.5 m room, a humanoid-sized mobile base, objects 1..N of
# six (cubes need two hands, buckets one) to bring into the container of their class.
# Bucket 5 stands where Cube 3 must be picked up from (Cube 3 is against the top wall: it can only
# be approached from below); Cube 2 stands in front of the bucket container, whose other sides
# are closed by the walls and the shelf.
weave: 1
name: tidyup-scenario1-n2
world:
  floor: {min: [0.0, 0.0], max: [2.5, 2.5]}
  obstacles:
    - name: shelf            # beside the bucket container, closing it from the right
      shape: {box: [0.3, 0.5, 0.6]}
      pose: [0.68, 2.25, 0.3, 0, 0, 0]
    - name: table            # small table in the middle of the room
      shape: {box: [0.5, 0.4, 0.4]}
      pose: [1.3, 1.0, 0.2, 0, 0, 0]
containers:
  - name: red_container      # for cubes, top right corner
    pose: [2.25, 2.25, 0.0]
    size: [0.4, 0.4, 0.15]
    wall: 0.02
    accepts: [cube]
  - name: blue_container     # for buckets, top left corner
    pose: [0.25, 2.25, 0.0]
    size: [0.4, 0.4, 0.15]
    wall: 0.02
    accepts: [bucket]
objects:
  - {name: bucket1, class: bucket, shape: {cylinder: {radius: 0.06, length: 0.12}}, pose: [2.0, 0.5, 0.0], hands: 1, mass: 0.2}
  - {name: cube2,   class: cube,   shape: {box: [0.12, 0.12, 0.12]}, pose: [0.3, 1.72, 0.0], hands: 2, mass: 0.15}
robots:
  - name: nao
    footprint: {radius: 0.15}
    height: 0.58
    hands: 2
    reach: 0.3
    start: [0.5, 0.3, 0.0]
goals:
  - {object: bucket1, in: blue_container}
  - {object: cube2,   in: red_container}
