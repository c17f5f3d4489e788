# expect: 4:13 obstacles.height_m: expected a number, got the string '5'
name: bad
obstacles:
  height_m: "5"
