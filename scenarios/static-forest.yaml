# A static forest: the paper's arena and cylinders, no motion. Here a static-world planner
# (SUPER) must shine; a spatio-temporal planner should not lose much against it.
name: static-forest
arena: {lo: [0, -8, 0], hi: [16, 8, 6]}
start: [0, 0, 1.5]
goal: [16, 0, 1.5]
goal_tolerance_m: 1.0
time_limit_s: 120
obstacles:
  counts: [10, 20, 30]
  diameter_m: [0.4, 1.0]
  height_m: 5.0
  velocity_model: static
  clear_of_start_goal_m: 2.0
sensor:
  kind: lidar
  rate_hz: 5
campaign:
  methods: [spot, spot-nobackup, sogm, super-5, super-1]
  trials: 50
  seed: 1
