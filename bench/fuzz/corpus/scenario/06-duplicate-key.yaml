# expect: 4:1 time_limit_s: duplicate key (first given at line 3)
name: bad
time_limit_s: 100
time_limit_s: 120
