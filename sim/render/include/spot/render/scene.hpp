// What the renderer draws: a plain description of one instant of a trial (no JSON, no simulator
// types), and how it is drawn (RenderOptions: sizes, colours, views).
#pragma once

#include <cstdint>
#include <optional>
#include <string_view>
#include <utility>
#include <vector>

#include "spot/core/hpolytope.hpp"
#include "spot/core/piecewise_polynomial.hpp"
#include "spot/core/planner.hpp"
#include "spot/core/tracked_obstacle.hpp"
#include "spot/core/types.hpp"

namespace spot::render {

// A vertical cylinder standing on the ground.
struct SceneCylinder {
  // Centre (x, y) [m].
  Vec2 center_xy = Vec2::Zero();
  // Radius [m].
  double radius_m = 0.35;
  // Height from z = 0 [m].
  double height_m = 5.0;
  // Within the vehicle's sensing range (drawn in the "sensed" colour).
  bool in_sensing_range = false;
};

// The vehicle: a flat disc (its collision cylinder) with a nose showing the body x axis.
struct SceneVehicle {
  // Position [m].
  Vec3 p = Vec3::Zero();
  // Attitude, body to world.
  Quat q = Quat::Identity();
  // Velocity [m/s] (the chase camera looks along it when moving).
  Vec3 v = Vec3::Zero();
  // Collision cylinder radius and height [m].
  double radius_m = 0.3;
  double height_m = 0.1;
};

// One instant of a trial.
struct Scene {
  // Sim time shown [s] (for the trajectory colour map's "now").
  double t_s = 0.0;
  // Arena box [m]: x-y is outlined on the ground; the top view frames it.
  Aabb arena;
  // Obstacles at t_s.
  std::vector<SceneCylinder> cylinders;
  // The vehicle (absent: not drawn; the chase view then looks at the arena centre).
  std::optional<SceneVehicle> vehicle;
  // Positions flown so far [m].
  std::vector<Vec3> flown_path;
  // The planned trajectory being flown (drawn over [max(t_s, t_begin), t_end], coloured by time).
  PiecewisePolynomial trajectory;
  // Corridor polytopes (translucent).
  Corridor corridor;
  // Sensed point cloud [m], and 1 per dynamic point (same length or empty = all static).
  std::vector<Vec3> cloud_points;
  std::vector<std::uint8_t> cloud_dynamic;
  // Tracked obstacle boxes (wireframe).
  TrackedObstacles tracked;
  // ST-RRT* skeleton path (polyline with node dots).
  std::vector<PathNode> path;
  // ST-RRT* tree edges (parent, child positions) [m], optional.
  std::vector<std::pair<Vec3, Vec3>> tree_edges;
  // Start and goal markers [m].
  std::optional<Vec3> start;
  std::optional<Vec3> goal;
};

// A colour with components in [0, 1].
struct Rgba {
  float r = 0.0f, g = 0.0f, b = 0.0f, a = 1.0f;
};

// The camera setups.
enum class View {
  kTop,    // orthographic, looking straight down over the arena (x right, y up in the image)
  kChase,  // perspective, behind and above the vehicle, looking along its motion
};
// "top" or "chase".
const char* to_string(View v);
// Parse "top" / "chase"; false when neither.
bool ParseView(std::string_view name, View* out);

// Sizes, colours and what to draw. Defaults give a readable 640 x 480 frame.
struct RenderOptions {
  // Output size [px].
  int width_px = 640;
  int height_px = 480;
  // Supersampling factor: draw at factor x size, box-filter down (1 = off).
  int supersample = 2;

  // Colours.
  Rgba background{0.87f, 0.91f, 0.96f, 1.0f};
  Rgba ground{0.96f, 0.96f, 0.94f, 1.0f};
  Rgba grid{0.80f, 0.80f, 0.78f, 1.0f};
  Rgba arena_outline{0.25f, 0.25f, 0.25f, 1.0f};
  Rgba cylinder_sensed{0.85f, 0.33f, 0.10f, 1.0f};    // within sensing range
  Rgba cylinder_unsensed{0.45f, 0.55f, 0.68f, 1.0f};  // beyond it
  Rgba vehicle{0.10f, 0.10f, 0.12f, 1.0f};
  Rgba vehicle_nose{0.95f, 0.85f, 0.10f, 1.0f};
  Rgba flown_path{0.15f, 0.35f, 0.85f, 1.0f};
  Rgba corridor{0.20f, 0.75f, 0.35f, 0.22f};
  Rgba corridor_edges{0.10f, 0.50f, 0.20f, 0.8f};
  Rgba cloud_static{0.35f, 0.35f, 0.40f, 1.0f};
  Rgba cloud_dynamic{0.90f, 0.10f, 0.55f, 1.0f};
  Rgba tracked_box{0.90f, 0.10f, 0.55f, 1.0f};
  Rgba path{0.55f, 0.20f, 0.75f, 1.0f};
  Rgba tree{0.70f, 0.62f, 0.80f, 0.6f};
  Rgba start_marker{0.10f, 0.65f, 0.20f, 1.0f};
  Rgba goal_marker{0.85f, 0.10f, 0.10f, 1.0f};

  // What to draw.
  bool draw_grid = true;
  bool draw_corridor = true;
  bool draw_cloud = true;
  bool draw_tracked = true;
  bool draw_path = true;
  bool draw_tree = true;

  // Geometry.
  // Ground grid spacing [m].
  double grid_spacing_m = 1.0;
  // Ground drawn this far beyond the arena [m].
  double ground_margin_m = 3.0;
  // Top view: margin around the arena [m].
  double top_margin_m = 0.6;
  // Facets around a cylinder.
  int cylinder_segments = 40;
  // Trajectory sampling step [s].
  double trajectory_dt_s = 0.05;
  // Start/goal marker half size [m].
  double marker_size_m = 0.15;
  // Widths in output pixels (multiplied by the supersampling factor when drawn).
  float line_width_px = 2.0f;
  float thin_line_width_px = 1.0f;
  float point_size_px = 2.5f;

  // Shading: colour * (ambient + (1 - ambient) * (1 + n . light) / 2) (half-Lambert: faces turned
  // away from the light keep their hue instead of going black); off = flat colours.
  bool shading = true;
  double ambient = 0.35;
  Vec3 light_dir{0.35, 0.25, 1.0};

  // Chase view: camera this far behind and above the vehicle [m], vertical field of view [deg].
  double chase_distance_m = 5.0;
  double chase_height_m = 2.5;
  double chase_fov_deg = 60.0;
};

// Colour map for time along a trajectory (a perceptually ordered blue-green-yellow ramp), s in [0, 1].
Rgba TimeColor(double s);

}  // namespace spot::render
