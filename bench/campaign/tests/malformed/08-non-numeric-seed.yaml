# expect: 5:9 campaign.seed: expected an unsigned 64-bit integer
name: bad
campaign:
  methods: [straight]
  seed: twelve
