# expect: 6:33 campaign.sweep.tracker.velocity_sigma_mps: expected a non-empty list of values, got '0.1'
name: bad
campaign:
  sweep:
    planning.latency_s: [0.05]
    tracker.velocity_sigma_mps: 0.1
