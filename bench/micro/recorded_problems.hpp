// Corridor optimisation problems recorded from real closed-loop trials (OptimizeInCorridor inputs,
// captured through TrajOptOptions::observer by spot_record_trajopt) and the figures the optimiser
// comparison reports for a solve of one (results/bench/optimizer.md).
//
// File format (text, one record per problem, numbers in %.17g so a problem reads back bit-exact):
//   spot-trajopt-problems 1
//   problem <method> <order> <pieces>
//   options <max_speed> <max_accel> <max_jerk> <w_energy> <w_dynamics> <w_corridor> <smoothing>
//           <quadrature> <memory> <relative_tolerance> <max_evaluations> <stall_evaluations>
//           <stall_relative>                                            (one line)
//   start <t> <p xyz> <v xyz> <a xyz> <j xyz>
//   goal <t> <p xyz> <v xyz> <a xyz> <j xyz>
//   durations <d_1> ... <d_N>
//   waypoints <x y z> x (N-1)
//   poly <faces> <a_x a_y a_z b> x faces                                (N lines)
//   result <status> <evaluations> <cost>          (what the trial's own solve returned)
//   end
// The backend is not recorded (the trials used the default, NLopt): it is what a replay varies.
#pragma once

#include <string>
#include <vector>

#include "spot/minco/traj_opt.hpp"

namespace spot::bench_micro {

struct RecordedProblem {
  // The method whose trial produced it (spot, super-5, ...).
  std::string method;
  TrajOptProblem problem;
  // The trial's own result (a replay with the recorded options must reproduce it exactly).
  TrajOptStatus recorded_status = TrajOptStatus::kInvalidInput;
  int recorded_evaluations = 0;
  double recorded_cost = 0.0;
};

// The problems as file text.
std::string FormatRecordedProblems(const std::vector<RecordedProblem>& problems);
// Parse file text; false with *error ("LINE: message") on a malformed record.
bool ParseRecordedProblems(const std::string& text, std::vector<RecordedProblem>* out, std::string* error);
// Read a file; false with *error when it cannot be read or parsed.
bool ReadRecordedProblems(const std::string& path, std::vector<RecordedProblem>* out, std::string* error);
// The checked-in problems (bench/micro/data/trajopt_problems.txt under source_dir).
std::string RecordedProblemsPath(const std::string& source_dir);

// Figures of one solve, measured independently of the optimiser's own bookkeeping: the trajectory
// is sampled every 1 ms of each piece.
struct SolveFigures {
  bool success = false;            // status kSuccess and a non-empty trajectory
  int evaluations = 0;             // cost evaluations (TrajOptResult::evaluations)
  double cost = 0.0;               // final cost
  double corridor_violation_m = 0.0;  // max over samples of piece i's violation of polytope i (<= 0 inside)
  double speed_over_mps = 0.0;     // max(0, max speed - cap)
  double accel_over_mps2 = 0.0;    // max(0, max acceleration - cap)
  double max_boundary_error = 0.0; // largest |p|, |v|, |a| error at the start and the goal
};
SolveFigures MeasureSolve(const TrajOptProblem& problem, const TrajOptResult& result);

}  // namespace spot::bench_micro
