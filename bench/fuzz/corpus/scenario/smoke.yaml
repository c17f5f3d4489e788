# A campaign that takes seconds: for the tests of the runner (kill/resume, jobs, shards).
# The paper's world, fewer obstacles and trials, the `straight` floor method, a short time limit.
name: smoke
arena: {lo: [0, -8, 0], hi: [16, 8, 6]}
start: [0, 0, 1.5]
goal: [16, 0, 1.5]
time_limit_s: 25
obstacles:
  counts: [0, 5, 10]
  diameter_m: [0.4, 1.0]
  speed_mps: [0.0, 0.5]
sensor:
  kind: lidar
  rate_hz: 5
  lidar_horizontal_rays: 90
  lidar_vertical_rays: 8
campaign:
  methods: [straight]
  trials: 4
  seed: 7
