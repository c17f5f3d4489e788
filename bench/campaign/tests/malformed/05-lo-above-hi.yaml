# expect: 4:15 obstacles.diameter_m: lo 1 > hi 0.4
name: bad
obstacles:
  diameter_m: [1.0, 0.4]
