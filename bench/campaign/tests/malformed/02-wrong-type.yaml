# expect: 3:15 time_limit_s: expected a number
name: bad
time_limit_s: [1, 2]
