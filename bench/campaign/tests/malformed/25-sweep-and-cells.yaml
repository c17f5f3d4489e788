# expect: 6:5 campaign.cells: give either campaign.sweep (a cartesian product) or campaign.cells (named cells), not both
name: bad
campaign:
  sweep: {planning.latency_s: [0.05]}
  cells:
    - {name: none}
