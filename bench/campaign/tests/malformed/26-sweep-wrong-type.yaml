# expect: 4:43 obstacles.speed_mps: expected a range [lo, hi], got '1.0' (in sweep cell 'obstacles.speed_mps=1.0')
name: bad
campaign:
  sweep: {obstacles.speed_mps: [[0, 0.5], 1.0]}
