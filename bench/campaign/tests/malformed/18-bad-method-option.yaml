# expect: 5:14 campaign.methods[0]: method 'straight' takes no options
name: bad
campaign:
  methods:
    - {name: straight, options: {speed_mps: 2}}
