# expect: 5:5 campaign.sweep.planning.latency: 'planning.latency' is not a scenario field (write section.field, e.g. planning.latency_s); did you mean 'planning.latency_s'?
name: bad
campaign:
  sweep:
    planning.latency: [0.05, 0.2]
