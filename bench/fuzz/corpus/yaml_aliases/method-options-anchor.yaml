name: aliases
obstacles: {counts: [0]}
campaign:
  methods:
    - {name: straight}
    - &m {name: spot, options: {}}
  trials: 1
