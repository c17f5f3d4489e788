# expect: 2:1 name: missing required key 'name'
time_limit_s: 60
