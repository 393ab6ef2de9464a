weave: 1
world:
  floor: {min: [0, 0], max: [2, 2]}
robots:
  - name: bot
    footprint: {radius: 0.15}
    start: [0.5, 0.5, 0]
    max_velocity: fast
goals: []
