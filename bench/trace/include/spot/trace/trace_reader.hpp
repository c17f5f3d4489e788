// Reader of the JSONL trace files a traced trial writes (results/SCHEMA.md, "Trace files"), and the
// selection of what a viewer shows at a given time (TraceFrame). Used by `spotsim render` and by any
// later analysis. Parse errors are reported as FILE:LINE:COL, never thrown.
#pragma once

#include <array>
#include <cstdint>
#include <optional>
#include <string>

#include "spot/diagnostic/diagnostic.hpp"
#include <string_view>
#include <utility>
#include <vector>

#include <Eigen/Core>

#include "spot/core/hpolytope.hpp"
#include "spot/core/piecewise_polynomial.hpp"
#include "spot/core/planner.hpp"
#include "spot/core/tracked_obstacle.hpp"
#include "spot/core/types.hpp"
#include "spot/world/world_def.hpp"

namespace spot::trace {

// The `header` line: the trial and its world at t = 0.
struct TraceHeader {
  std::string scenario;
  std::string method;
  int obstacles = 0;
  int trial = 0;
  std::uint64_t seed = 0;
  // Arena box [m] (x-y: where obstacle centres move; z: the world's ceiling).
  Aabb arena;
  // Start and goal positions [m].
  Vec3 start = Vec3::Zero();
  Vec3 goal = Vec3::Zero();
  // Vehicle collision cylinder [m].
  double vehicle_radius_m = 0.3;
  double vehicle_height_m = 0.1;
  // Sensing range [m].
  double sensing_range_m = 6.0;
  // Obstacles at t = 0; later positions from CylinderCenterAt (spot/world/world_def.hpp).
  std::vector<CylinderDef> cylinders;

  // The world the header describes (arena, cylinders, start, goal).
  WorldDef world() const;
};

// A `state` line: the vehicle's measured state.
struct TraceState {
  double t_s = 0.0;
  // Position [m], velocity [m/s].
  Vec3 p = Vec3::Zero();
  Vec3 v = Vec3::Zero();
  // Attitude, body to world.
  Quat q = Quat::Identity();
  // Rotor speeds [rpm].
  std::array<double, 4> rpm{};
  // Reference position the controller tracked [m].
  Vec3 ref = Vec3::Zero();
};

// A `tracked` line: the tracker's boxes.
struct TraceTracked {
  double t_s = 0.0;
  TrackedObstacles boxes;
};

// A `cloud` line: the segmented point cloud (floats: a trace may hold many).
struct TraceCloud {
  double t_s = 0.0;
  // Point positions [m].
  std::vector<Eigen::Vector3f> points;
  // 1 when the point belongs to a tracked (moving) obstacle, one per point.
  std::vector<std::uint8_t> dynamic;
};

// A `mode` line: a planner state-machine switch (names as in to_string(PlannerMode)).
struct TraceMode {
  double t_s = 0.0;
  std::string from;
  std::string to;
};

// A `plan` line: one planning call.
struct TracePlan {
  double t_s = 0.0;
  // PlanStatus name (new_trajectory, keep_trajectory, no_solution, error).
  std::string status;
  // Mode after the call.
  std::string mode;
  std::int64_t work = 0;
  std::string message;
  // The new trajectory (empty when the line has none).
  PiecewisePolynomial trajectory;
  // ST-RRT* skeleton path (may be empty).
  std::vector<PathNode> path;
  // Corridor polytopes with their time windows (may be empty).
  Corridor corridor;
};

// A whole trace, each kind of line in time order.
struct Trace {
  // The file it came from (for messages).
  std::string source;
  TraceHeader header;
  std::vector<TraceState> states;
  std::vector<TraceTracked> tracked;
  std::vector<TraceCloud> clouds;
  std::vector<TraceMode> modes;
  std::vector<TracePlan> plans;
  // The `outcome` record, every member as text (numbers in their source spelling).
  std::vector<std::pair<std::string, std::string>> outcome;
  // Lines whose type this reader does not know (kept count; they are skipped, not errors).
  int unknown_lines = 0;

  // Time of the last line that carries a time [s] (0 for a header-only trace).
  double t_end_s() const;
};

// Why reading stopped: where (1-based line and column, in bytes) and what.
struct TraceError {
  std::string source;
  int line = 0;
  int column = 0;
  std::string message;
  // As the project's Diagnostic (line 0: the file itself, e.g. it cannot be opened).
  Diagnostic diagnostic() const;
  // FormatDiagnostic(diagnostic()): "SOURCE:LINE:COL: error: MESSAGE" ("SOURCE: error: ..." at line 0).
  std::string to_string() const;
};

// Parse trace text (one JSON object per line; blank lines ignored). A header must come first.
// `source` names the text in error messages. Lines of each type are stably sorted by t if a writer
// left them out of order. Returns false with *error on the first malformed line.
bool ParseTrace(std::string_view text, std::string_view source, Trace* out, TraceError* error);
// Read and parse a trace file.
bool ReadTrace(const std::string& path, Trace* out, TraceError* error);

// What a viewer shows at time t (pointers into the Trace; null when there is nothing yet).
struct TraceFrame {
  double t_s = 0.0;
  // The state line nearest in time to t (null when the trace has none).
  const TraceState* state = nullptr;
  // Vehicle positions of every state line at or before t (the flown path).
  std::vector<Vec3> flown_path;
  // The latest plan at or before t that carries a trajectory: the one being flown.
  const TracePlan* active_plan = nullptr;
  // The latest plan at or before t with a non-empty corridor, and with a non-empty path.
  const TracePlan* corridor_plan = nullptr;
  const TracePlan* path_plan = nullptr;
  // The latest cloud and tracked boxes at or before t.
  const TraceCloud* cloud = nullptr;
  const TraceTracked* tracked = nullptr;
  // Planner mode at t (the `to` of the latest mode line at or before t; "idle" before any).
  std::string mode = "idle";
};

// Select the frame at time t [s] from a trace (precondition: its lines are in time order, as
// ParseTrace leaves them).
TraceFrame FrameAt(const Trace& trace, double t_s);

}  // namespace spot::trace
