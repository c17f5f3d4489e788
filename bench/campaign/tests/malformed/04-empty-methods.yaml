# expect: 4:12 campaign.methods: expected a non-empty list of methods
name: bad
campaign:
  methods: []
