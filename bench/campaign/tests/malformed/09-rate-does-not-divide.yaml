# expect: 4:15 vehicle.control_hz: control rate 50 Hz does not divide the physics rate 240 Hz
name: bad
vehicle:
  control_hz: 50
