# expect: 7:7 campaign.methods[2]: method 'straight' listed twice (first at line 5)
name: bad
campaign:
  methods:
    - straight
    - spot
    - straight
