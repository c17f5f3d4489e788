# expect: 4:1 YAML syntax
name: bad
arena: {lo: [0, -8, 0], hi: [16, 8, 6]
goal: [16, 0, 1.5]
