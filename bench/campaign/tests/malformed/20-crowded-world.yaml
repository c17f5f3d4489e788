# expect: 5:3 obstacles: 500 obstacles, trial 0: cannot place cylinder
name: bad
arena: {lo: [0, -2, 0], hi: [16, 2, 6]}
obstacles:
  counts: [500]
  max_spawn_attempts: 50
campaign:
  methods: [straight]
  trials: 1
