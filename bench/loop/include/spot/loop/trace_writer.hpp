// Writer of the JSONL trace files (results/SCHEMA.md, "Trace files"): one JSON object per line,
// each with a "type", in time order.
#pragma once

#include <fstream>
#include <string>

#include "spot/bench/trial.hpp"
#include "spot/core/planner.hpp"
#include "spot/sim/quadrotor.hpp"

namespace spot::loop {

class TraceWriter {
 public:
  // Open (truncate) the file; false with *error on failure (the trial then runs untraced).
  bool open(const std::string& path, std::string* error);
  // True when open.
  bool is_open() const { return out_.is_open(); }
  // The `header` line.
  void header(const bench::TrialConfig& config, double vehicle_radius_m, double vehicle_height_m,
              double sensing_range_m);
  // A `state` line: vehicle state and the reference position it tracks.
  void state(const sim::RigidBodyState& s, const Vec3& ref);
  // A `tracked` line.
  void tracked(double t_s, const TrackedObstacles& boxes);
  // A `cloud` line (points and their dynamic flag).
  void cloud(double t_s, const PointCloud& cloud);
  // A `mode` line.
  void mode(double t_s, PlannerMode from, PlannerMode to);
  // A `plan` line.
  void plan(double t_s, const PlanResult& result);
  // The `outcome` line (every trials.csv column).
  void outcome(const bench::TrialRecord& r);

 private:
  void flush_line();
  std::ofstream out_;
  std::string line_;
};

}  // namespace spot::loop
