# expect: 4:19 obstacles.velocity_model: expected one of speed_heading|per_axis|static, got 'per-axis'; did you mean 'per_axis'?
name: bad
obstacles:
  velocity_model: per-axis
