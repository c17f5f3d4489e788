# expect: 4:9 vehicle.drag: expected true or false, got 'maybe'
name: bad
vehicle:
  drag: maybe
