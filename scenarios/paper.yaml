# The paper's benchmark (docs/scenario.md): Table I and Table II.
# 16 x 16 m arena, vertical cylinders (height 5 m, diameter U(0.4, 1.0) m) moving at U(0, 0.5) m/s
# with a uniform heading, reflecting at the arena boundary. Start and goal 16 m apart, at rest.
name: paper
arena: {lo: [0, -8, 0], hi: [16, 8, 6]}
start: [0, 0, 1.5]
goal: [16, 0, 1.5]
goal_tolerance_m: 1.0
time_limit_s: 120
ground_z_m: 0.1
obstacles:
  counts: [10, 20, 30]
  diameter_m: [0.4, 1.0]
  height_m: 5.0
  velocity_model: speed_heading   # speed_heading | per_axis | static
  speed_mps: [0.0, 0.5]
  axis_velocity_mps: [-0.3, 0.3]  # used by per_axis (SPOT's own runs)
  clear_of_start_goal_m: 2.0
  min_gap_m: 0.0
  max_spawn_attempts: 10000
vehicle:                         # SPOT's "MANTIS" variant of the Crazyflie CF2X
  collision_radius_m: 0.3
  collision_height_m: 0.1
  thrust_to_weight: 5.0
  drag: false
  ground_effect: false
  physics_hz: 240
  control_hz: 48
sensor:                          # ground-truth 360 degree lidar (SPOT's runs)
  kind: lidar
  range_m: 6.0
  rate_hz: 5
  mount_height_m: 0.4
  lidar_horizontal_rays: 360
  lidar_vertical_rays: 20
  lidar_elevation_half_deg: 30
tracker:                         # ground-truth boxes of side 2 r + 0.5 m within 6 m
  range_m: 6.0
  box_margin_m: 0.5
planning:
  z_min_m: 0.8
  z_max_m: 3.0
  xy_margin_m: 0.0                # planners get the arena as bounds (the comparison's rules)
  latency_model: fixed           # fixed (deterministic) | measured
  latency_s: 0.05
campaign:
  methods: [spot, spot-nobackup, sogm, super-5, super-1]
  trials: 50
  seed: 1
