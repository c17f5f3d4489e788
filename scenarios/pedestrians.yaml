# The paper's pipeline check (Sec. IV-A.2): 5 pedestrians crossing a 20 x 20 m area at walking
# pace, seen by a forward depth camera (RealSense D455-like); yaw follows the direction of motion.
# Pedestrians are cylinders of a person's size. For running pedestrians use speed_mps [2.5, 3.0].
# The tracker reports only the pedestrians the camera returned a point from in the same frame
# (tracker.in_sensor_view: its field of view, its range and occlusion), as the paper's pipeline
# check takes its obstacles from an onboard detector (Sec. IV-A.2), so every method perceives
# through the same camera: SPOT and sogm get no box of a pedestrian the camera does not see
# (README and results/pedestrians give what this costs each method against an omnidirectional
# ground-truth tracker).
name: pedestrians
arena: {lo: [0, -10, 0], hi: [20, 10, 6]}
start: [0, 0, 1.5]
goal: [20, 0, 1.5]
goal_tolerance_m: 1.0
time_limit_s: 120
obstacles:
  counts: [5]
  diameter_m: [0.4, 0.6]
  height_m: 1.8
  velocity_model: speed_heading
  speed_mps: [1.0, 1.5]
  clear_of_start_goal_m: 2.0
sensor:
  kind: depth
  range_m: 6.0
  rate_hz: 10
  mount_height_m: 0.0
  depth_fov_h_deg: 87
  depth_fov_v_deg: 58
  depth_width_px: 160
  depth_height_px: 96
  yaw_follows_motion: true
tracker:
  range_m: 6.0
  box_margin_m: 0.5
  in_sensor_view: true
planning:
  z_min_m: 0.8
  z_max_m: 3.0
campaign:
  methods: [spot, spot-nobackup, sogm, super-5, super-1]
  trials: 50
  seed: 1
