# expect: 4:3 sensor.rang_m: unknown key 'rang_m'; did you mean 'range_m'?
name: bad
sensor:
  rang_m: 6
