# expect: 5:45 unknown option 'speed_mps' for method 'straight'
name: bad
campaign:
  methods:
    - {name: straight, options: {speed_mps: 2}}
