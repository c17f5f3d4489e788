# expect: 5:32 planning.latency_s: value -0.2 out of range: must be in [0, 10] (in sweep cell 'planning.latency_s=-0.2')
name: bad
campaign:
  sweep:
    planning.latency_s: [0.05, -0.2]
