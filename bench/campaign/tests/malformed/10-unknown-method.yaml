# expect: 4:23 campaign.methods[1]: unknown method 'spott'
name: bad
campaign:
  methods: [straight, spott]
