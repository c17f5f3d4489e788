# expect: 4:16 obstacles.counts[1]: value -5 out of range
name: bad
obstacles:
  counts: [10, -5, 30]
