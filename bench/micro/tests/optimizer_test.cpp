// The L-BFGS backends on the problems recorded from real spot and super-5 trials
// (bench/micro/data/trajopt_problems.txt): the file replays the trials' own solves exactly, every
// backend reaches NLopt's optimum within tolerance, keeps the corridor and the caps where NLopt
// does, and repeats itself bit for bit.
#include <gtest/gtest.h>

#include <algorithm>
#include <fstream>
#include <sstream>

#include "recorded_problems.hpp"

namespace spot {
namespace {

using bench_micro::RecordedProblem;
using bench_micro::SolveFigures;

const std::vector<RecordedProblem>& Problems() {
  static const std::vector<RecordedProblem> problems = [] {
    std::vector<RecordedProblem> p;
    std::string error;
    EXPECT_TRUE(bench_micro::ReadRecordedProblems(bench_micro::RecordedProblemsPath(SPOT_SOURCE_DIR), &p, &error))
        << error;
    return p;
  }();
  return problems;
}

TrajOptResult Solve(const RecordedProblem& rp, LbfgsBackend b) {
  TrajOptProblem p = rp.problem;
  p.options.backend = b;
  return OptimizeInCorridor(p);
}

TEST(RecordedProblems, FileHoldsFortyOfEachMethodAndFormatsBackToItself) {
  std::ifstream f(bench_micro::RecordedProblemsPath(SPOT_SOURCE_DIR), std::ios::binary);
  std::stringstream ss;
  ss << f.rdbuf();
  const std::string text = ss.str();
  EXPECT_LT(text.size(), 2u << 20);
  const std::vector<RecordedProblem>& problems = Problems();
  int spot = 0, super = 0;
  for (const RecordedProblem& rp : problems) {
    spot += rp.method == "spot" ? 1 : 0;
    super += rp.method == "super-5" ? 1 : 0;
  }
  EXPECT_EQ(spot, 40);
  EXPECT_EQ(super, 40);
  EXPECT_EQ(bench_micro::FormatRecordedProblems(problems), text);
}

TEST(RecordedProblems, MalformedTextIsRejectedWithItsLine) {
  std::vector<RecordedProblem> out;
  std::string error;
  EXPECT_FALSE(bench_micro::ParseRecordedProblems("spot-trajopt-problems 2\n", &out, &error));
  EXPECT_NE(error.find("1: unsupported version"), std::string::npos) << error;
  const std::string one = bench_micro::FormatRecordedProblems({Problems().front()});
  // Cut inside the record: the first missing line is reported.
  const std::string cut = one.substr(0, one.find("durations"));
  EXPECT_FALSE(bench_micro::ParseRecordedProblems(cut, &out, &error));
  EXPECT_NE(error.find("expected 'durations'"), std::string::npos) << error;
  std::string bad_number = one;
  bad_number.replace(bad_number.find("start ") + 6, 1, "x");
  EXPECT_FALSE(bench_micro::ParseRecordedProblems(bad_number, &out, &error));
  EXPECT_EQ(error.rfind("4: ", 0), 0u) << error;
  std::string bad_status = one;
  bad_status.replace(bad_status.find("result ") + 7, 7, "banana!");
  EXPECT_FALSE(bench_micro::ParseRecordedProblems(bad_status, &out, &error));
  EXPECT_NE(error.find("unknown status"), std::string::npos) << error;
  EXPECT_TRUE(bench_micro::ParseRecordedProblems(one, &out, &error)) << error;
}

// The recording is faithful: replaying each problem with the trial's backend (NLopt) gives the
// trial's own status, evaluation count and cost, bit for bit.
TEST(RecordedProblems, ReplayWithNloptReproducesTheTrialsOwnSolve) {
  for (std::size_t i = 0; i < Problems().size(); ++i) {
    const RecordedProblem& rp = Problems()[i];
    const TrajOptResult r = Solve(rp, LbfgsBackend::kNlopt);
    EXPECT_EQ(r.status, rp.recorded_status) << "problem " << i;
    EXPECT_EQ(r.evaluations, rp.recorded_evaluations) << "problem " << i;
    EXPECT_EQ(r.cost, rp.recorded_cost) << "problem " << i;
  }
}

// True when the run converged: it ended before its evaluation cap (result.evaluations also counts
// the initial and the final evaluation) and not by a backend failure (which sets the message).
bool Converged(const RecordedProblem& rp, const TrajOptResult& r) {
  return r.evaluations < rp.problem.options.max_evaluations + 2 && r.message.empty();
}

// Where NLopt solves a problem, liblbfgs and LBFGS++ reach the same optimum: where both runs end
// before the cap, within 1 % of NLopt's cost on at least 90 % of the problems; over all of them, no
// more than 1 % above it on at least 80 % and no more than 10 % above it on all but one (the cost is
// not convex and most SUPER runs end at the cap, so a run may stop in another basin). Where NLopt
// fails without progress, they solve and improve on it.
TEST(RecordedProblems, EveryBackendReachesNloptsOptimumWithinTolerance) {
  for (LbfgsBackend b : {LbfgsBackend::kLiblbfgs, LbfgsBackend::kLbfgspp}) {
    for (const char* method : {"spot", "super-5"}) {
      int compared = 0, not_above_1 = 0, above_10 = 0, both_converged = 0, converged_within_1 = 0;
      int nlopt_failed = 0, solved_where_nlopt_failed = 0;
      for (const RecordedProblem& rp : Problems()) {
        if (rp.method != method) continue;
        const TrajOptResult ref = Solve(rp, LbfgsBackend::kNlopt), r = Solve(rp, b);
        if (ref.status != TrajOptStatus::kSuccess) {
          ++nlopt_failed;
          solved_where_nlopt_failed += r.status == TrajOptStatus::kSuccess && r.cost < ref.cost ? 1 : 0;
          continue;
        }
        ++compared;
        EXPECT_EQ(r.status, TrajOptStatus::kSuccess) << to_string(b) << " " << method << ": " << r.message;
        not_above_1 += r.cost <= 1.01 * ref.cost ? 1 : 0;
        above_10 += r.cost > 1.10 * ref.cost ? 1 : 0;
        if (Converged(rp, ref) && Converged(rp, r)) {
          ++both_converged;
          converged_within_1 += std::abs(r.cost - ref.cost) <= 0.01 * ref.cost ? 1 : 0;
        }
      }
      EXPECT_GE(compared, 15) << method;
      EXPECT_GE(both_converged, 3) << method;
      EXPECT_GE(converged_within_1, 0.9 * both_converged) << to_string(b) << " " << method;
      EXPECT_GE(not_above_1, 0.8 * compared) << to_string(b) << " " << method;
      EXPECT_LE(above_10, 1) << to_string(b) << " " << method;
      EXPECT_EQ(solved_where_nlopt_failed, nlopt_failed) << to_string(b) << " " << method;
    }
  }
}

// Where NLopt's solve keeps the corridor (1 cm on 1 ms samples), every backend does too; where it
// keeps the speed and acceleration caps (within 5 %), every backend does too on all but one of the
// 80 problems (the penalties are soft: a run that ends at its evaluation cap trades them against
// each other differently). Every solve meets the boundary states.
TEST(RecordedProblems, CapsAndCorridorMetWhereNloptMeetsThem) {
  for (LbfgsBackend b : {LbfgsBackend::kLiblbfgs, LbfgsBackend::kLbfgspp}) {
    int checked = 0, cap_exceptions = 0;
    for (std::size_t i = 0; i < Problems().size(); ++i) {
      const RecordedProblem& rp = Problems()[i];
      const SolveFigures ref = bench_micro::MeasureSolve(rp.problem, Solve(rp, LbfgsBackend::kNlopt));
      const SolveFigures f = bench_micro::MeasureSolve(rp.problem, Solve(rp, b));
      const double vcap = rp.problem.options.max_speed_mps, acap = rp.problem.options.max_accel_mps2;
      EXPECT_LT(f.max_boundary_error, 1e-6) << to_string(b) << " problem " << i;
      if (!ref.success) continue;
      if (ref.corridor_violation_m <= 0.01) {
        EXPECT_LE(f.corridor_violation_m, 0.01) << to_string(b) << " problem " << i;
        ++checked;
      }
      const bool speed_broken = ref.speed_over_mps <= 0.05 * vcap && f.speed_over_mps > 0.05 * vcap;
      const bool accel_broken = ref.accel_over_mps2 <= 0.05 * acap && f.accel_over_mps2 > 0.05 * acap;
      cap_exceptions += speed_broken || accel_broken ? 1 : 0;
    }
    EXPECT_GE(checked, 30) << to_string(b);
    EXPECT_LE(cap_exceptions, 1) << to_string(b);
  }
}

// Every backend gives bit-identical results when run twice (no wall clock, no hidden state).
TEST(RecordedProblems, EveryBackendRepeatsBitForBit) {
  for (LbfgsBackend b : {LbfgsBackend::kNlopt, LbfgsBackend::kLiblbfgs, LbfgsBackend::kLbfgspp}) {
    for (std::size_t i = 0; i < Problems().size(); i += 7) {
      const TrajOptResult a = Solve(Problems()[i], b), again = Solve(Problems()[i], b);
      EXPECT_EQ(a.status, again.status);
      EXPECT_EQ(a.evaluations, again.evaluations) << to_string(b) << " problem " << i;
      EXPECT_EQ(a.cost, again.cost) << to_string(b) << " problem " << i;
      ASSERT_EQ(a.trajectory.num_pieces(), again.trajectory.num_pieces());
      for (int k = 0; k < a.trajectory.num_pieces(); ++k)
        EXPECT_EQ(a.trajectory.coeffs()[k], again.trajectory.coeffs()[k]) << to_string(b) << " problem " << i;
    }
  }
}

}  // namespace
}  // namespace spot
