# expect: 3:1 obstacels: unknown key 'obstacels'; did you mean 'obstacles'?
name: bad
obstacels:
  counts: [10]
