# expect: 5:11 campaign.trials: value -2 out of range
name: bad
campaign:
  methods: [straight]
  trials: -2
