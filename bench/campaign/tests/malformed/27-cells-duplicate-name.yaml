# expect: 6:14 campaign.cells[1].name: cell 'a' listed twice (first at line 5)
name: bad
campaign:
  cells:
    - {name: a, set: {planning.latency_s: 0.2}}
    - {name: a, set: {planning.latency_s: 0.4}}
