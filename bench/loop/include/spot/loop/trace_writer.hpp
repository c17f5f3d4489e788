// Writer of the JSONL trace files (results/SCHEMA.md, "Trace files"): one JSON object per line,
// each with a "type", in time order.
#pragma once

#include <fstream>
#include <string>

#include "spot/bench/trial.hpp"
#include "spot/core/planner.hpp"
#include "spot/loop/loop_observer.hpp"
#include "spot/sim/quadrotor.hpp"
#include "spot/sim/world.hpp"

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

// The trace as an observer of the closed loop: open() is handed the trial's configuration once and
// writes the header; then a `tracked` line per scan (with a `cloud` line every kCloudEveryScans
// scans), `mode` and `plan` lines per planning call, a `state` line per control update, and the
// final `state` and `outcome` lines.
class TraceObserver : public LoopObserver {
 public:
  // A cloud line is large (thousands of points): one scan in ten is traced.
  static constexpr int kCloudEveryScans = 10;

  // Open (truncate) the file and write the header; false with *error on failure (then untraced).
  // config.scenario must be set.
  bool open(const bench::TrialConfig& config, const sim::WorldModel& model, std::string* error);

  void on_sense(double t_s, const PointCloud& cloud, const TrackedObstacles& boxes) override;
  void on_mode(double t_s, PlannerMode from, PlannerMode to) override;
  void on_plan(double t_s, const PlanResult& result) override;
  void on_control(const sim::RigidBodyState& state, const Vec3& ref_p) override;
  void on_finish(const sim::RigidBodyState& state, const Vec3& ref_p, const bench::TrialRecord& record) override;

 private:
  TraceWriter writer_;
  int scans_ = 0;
};

}  // namespace spot::loop
