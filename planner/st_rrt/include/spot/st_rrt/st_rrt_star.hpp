// Spatio-temporal RRT* (SPOT paper, Sec. III-B; docs/spot.md), after the free-sphere RRT* of
// Gao et al. 2019 ("Flying on point clouds") with arrival times.
//
// Nodes are (x, y, z, t) with absolute time t [s]. An edge n_i -> n_j is ADMISSIBLE when
//   t_j > t_i,  |p_j - p_i| <= v_tree (t_j - t_i),  t_j - t_i <= dt_max_s,
// the free spheres overlap (|p_j - p_i| + overlap_margin_m < overlap_factor (r_i + r_j)), and the
// dynamic clearance sampled along the edge stays >= edge_min_dynamic_clearance_m (the sphere overlap
// already certifies a static clearance > robot_radius_m along the segment). Edge cost
// |p_j - p_i| + w (t_j - t_i); every node carries its cost-to-come from the root.
//
// Node times are FIXED once a node is inserted: choose-parent and rewiring only accept parents
// whose edge is admissible for the existing node time, so a rewire never changes any time and every
// edge of the tree stays admissible by construction (subtree costs are updated, times are not).
//
// Beyond the map's prediction horizon (ClearanceMap::prediction_end_s(), 8 s after the cloud) a
// node, an edge sample and a goal link are checked against the static clearance only: there is no
// prediction there, and they are re-checked by evaluate() against later maps (the .cpp says why).
// A node is accepted only when clearance(p, t) >= r_min_m; its radius is
// min(clearance - robot_radius_m, r_max_m). The goal is reached from a node whose sphere contains the
// goal (or that admits an edge to it): the goal node gets t = t_n + |g - p_n| / v_tree, must itself
// have clearance >= goal_min_clearance_m, and its edge must be clear. With a goal region
// (StRrtProblem::goal_radius_m > 0) and the goal itself closer than goal_min_clearance_m to a
// MOVING obstacle at the goal node's time (its static clearance is enough: a goal covered by a
// static obstacle stays unreachable, since points behind it are merely unseen), the goal node may
// be any free point of GoalRegionPoints (on
// the region's horizontal circle, nearest to the node first): a goal whose centre is occupied (an
// obstacle parked on it) stays reachable through a free point of the success ball.
//
// Sampling: goal_bias goal samples, local_fraction in a box +-local_box_half_m around the root, the
// rest uniform in the bounds; t ~ U(t_root, t_root + time_span_factor d / v_tree) with d = |goal - root|.
// After the first solution: informed prolate spheroid in space with foci root and goal, uniform on its
// part within the bounds (rejection from its bounding box clipped to them), t = t_root + U(0, 1)
// c_best / w (paper eq. 4).
//
// Nearest neighbours use the metric |dp|^2 + (v_tree dt)^2 (time in metres at tree speed) over
// (x, y, z, v_tree t): a grid over x, y and v_tree t filled as nodes arrive, searched exactly
// (src/node_index.hpp).
//
// Budgets are SAMPLE COUNTS (deterministic); an optional wall-clock cap exists (off by default).
// Node ids are indices into nodes() and are invalidated by reroot() and evaluate() (compaction).
#pragma once

#include <cstdint>
#include <limits>
#include <memory>
#include <vector>

#include "spot/collision/clearance.hpp"
#include "spot/core/planner.hpp"
#include "spot/core/rng.hpp"
#include "spot/core/types.hpp"

namespace spot {

// Every parameter of ST-RRT* (defaults: docs/spot.md, at vmax = 1 m/s).
struct StRrtOptions {
  // Tree speed v_tree = 0.75 vmax [m/s].
  double tree_speed_mps = 0.75;
  // Temporal weight w of the edge cost, a desired speed [m/s].
  double time_weight_mps = 0.75;
  // Smallest steered edge duration [s].
  double dt_min_s = 0.5;
  // Largest edge duration (steering and every edge of the tree) [s].
  double dt_max_s = 2.0;
  // Safety margin r_min: nodes with clearance below are rejected [m].
  double r_min_m = 1.0;
  // Largest free-sphere radius r_max [m].
  double r_max_m = 1.5;
  // Subtracted from the clearance to get the sphere radius (vehicle radius) [m].
  double robot_radius_m = 0.3;
  // Sphere overlap test: d + overlap_margin_m < overlap_factor (r1 + r2).
  double overlap_margin_m = 0.1;
  double overlap_factor = 0.95;
  // Dynamic clearance required along every edge [m] (our addition; see the .cpp).
  double edge_min_dynamic_clearance_m = 0.5;
  // Clearance required at the goal node [m].
  double goal_min_clearance_m = 1.0;
  // Edge sampling for the dynamic check.
  EdgeCheckOptions edge_check;
  // Probability of sampling the goal.
  double goal_bias = 0.05;
  // Probability of sampling the local box around the root (before the first solution).
  double local_fraction = 0.25;
  // Half side of the local box [m].
  double local_box_half_m = 6.0;
  // Before a solution t ~ U(t_root, t_root + time_span_factor d / v_tree).
  double time_span_factor = 4.0;
  // Use informed sampling after the first solution.
  bool informed = true;
  // false: spheroid major axis c_best (paper eq. 3, cost units); true: the tighter c_best / (1 + w /
  // v_tree), which is exact for the cost |dp| + w dt with dt >= |dp| / v_tree.
  bool tight_informed_set = false;
  // Largest number of near neighbours considered for choose-parent and rewiring.
  int max_neighbours = 32;
  // An informed sample outside the spheroid is redrawn up to this many times (then the bounds are
  // sampled instead).
  int max_redraws = 8;
  // Optional wall-clock cap per call [s]; <= 0 disables it (default: off, for determinism).
  double wall_clock_cap_s = 0.0;
  // plan(): stop at the first solution instead of using the whole budget (backup mode).
  bool stop_at_first_solution = false;
};

// Outcome of an ST-RRT* call.
enum class StRrtStatus {
  kSolved,         // a path to the goal exists in the tree
  kNoSolution,     // budget spent without reaching the goal
  kStartBlocked,   // the root has clearance <= robot radius: no sphere, nothing can grow
  kInvalidInput,   // non-finite input, empty bounds, no tree
};
// Name of a status.
const char* to_string(StRrtStatus s);

// The planning problem.
struct StRrtProblem {
  // Start position [m] and time [s] (the root).
  Vec3 start = Vec3::Zero();
  double t_start_s = 0.0;
  // Goal position [m].
  Vec3 goal = Vec3::Zero();
  // Goal region radius [m]: the path may end at any of GoalRegionPoints(goal, ., goal_radius_m)
  // (0: at the goal itself).
  double goal_radius_m = 0.0;
  // Sampling volume [m].
  Aabb bounds;
};

// The candidate end points of a goal region: the goal, then (radius_m > 0) eight points on the
// horizontal circle of radius_m around it, starting toward `from` and alternating sides at 45 deg
// steps (toward +x when `from` is above or at the goal).
std::vector<Vec3> GoalRegionPoints(const Vec3& goal, const Vec3& from, double radius_m);

// One tree node.
struct StNode {
  // Position [m].
  Vec3 p = Vec3::Zero();
  // Absolute arrival time [s].
  double t_s = 0.0;
  // Clearance at (p, t) when last checked, capped at max(r_max + robot radius, r_min) [m].
  double clearance_m = 0.0;
  // Free-sphere radius [m].
  double radius_m = 0.0;
  // Cost-to-come from the root.
  double cost = 0.0;
  // Parent id (-1 for the root).
  int parent = -1;
};

// What a call returns.
struct StRrtResult {
  StRrtStatus status = StRrtStatus::kInvalidInput;
  // Best cost (+infinity without a solution).
  double best_cost = std::numeric_limits<double>::infinity();
  // Best path root -> goal (empty without a solution); the last node is the goal.
  std::vector<PathNode> path;
  // Samples drawn in this call.
  std::int64_t samples = 0;
  // Nodes in the tree after the call.
  int num_nodes = 0;
};

// What evaluate() found.
struct StRrtEvaluation {
  // True when the best path (same nodes, same goal edge) survived unchanged.
  bool best_path_valid = false;
  // True when a solution exists after the repair (maybe a different path).
  bool has_solution = false;
  // Nodes removed.
  int pruned = 0;
  // Orphans re-attached to a new parent.
  int reconnected = 0;
  // Best cost after the call.
  double best_cost = std::numeric_limits<double>::infinity();
};

// ST-RRT* tree with the incremental operations SPOT's state machine needs. Not thread-safe.
class StRrtStar {
 public:
  // A planner with the given options (no tree yet).
  explicit StRrtStar(const StRrtOptions& options = {});
  ~StRrtStar();
  StRrtStar(StRrtStar&&) noexcept;
  StRrtStar& operator=(StRrtStar&&) noexcept;

  // Initial mode: discard any tree, root it at problem.start / t_start and draw up to max_samples.
  StRrtResult plan(const StRrtProblem& problem, const ClearanceMap& map, Rng& rng,
                   std::int64_t max_samples);
  // Incremental mode: draw `samples` more samples into the existing tree; best cost never rises.
  StRrtResult refine(const ClearanceMap& map, Rng& rng, std::int64_t samples);
  // Re-root at node `id` (kept with its subtree, everything else dropped). Subtree times are shifted
  // by t_root_s - t_id (edges stay admissible), costs are re-based to 0 at the new root. Call
  // evaluate() afterwards against the current map. Returns false for an invalid id.
  bool reroot(int id, double t_root_s);
  // Re-root at a committed state (p, t) not necessarily in the tree: a new root is created; every
  // node with t > t_s whose old parent survives keeps it, orphans attach to the new root when that
  // edge is admissible, the rest is dropped. Times are kept. Returns false when the root is blocked.
  bool reroot_at(const Vec3& p, double t_s, const ClearanceMap& map);
  // Re-check every node (clearance at its time, sphere radius, edge from its parent) against a NEW
  // map; invalid nodes are pruned with their subtrees, orphans are re-connected to the cheapest
  // admissible surviving node when `repair` is set. The root is never pruned.
  StRrtEvaluation evaluate(const ClearanceMap& map, bool repair = true);
  // Change the goal (the goal edges are recomputed against the map).
  void set_goal(const Vec3& goal, const ClearanceMap& map);

  // True when the tree reaches the goal.
  bool has_solution() const;
  // Best cost (+infinity without a solution).
  double best_cost() const;
  // Best path root -> goal node (empty without a solution).
  std::vector<PathNode> best_path() const;
  // Node ids of the best path (root first; the goal node is not a tree node and is not included).
  std::vector<int> best_path_ids() const;
  // Goal node time of the best path [s] (NaN without a solution).
  double best_goal_time_s() const;

  // All nodes (index = id).
  const std::vector<StNode>& nodes() const;
  // Number of nodes.
  int num_nodes() const;
  // The problem the tree was planned for (root and goal as currently set).
  const StRrtProblem& problem() const;
  // Options.
  const StRrtOptions& options() const;
  // Total samples drawn since plan().
  std::int64_t total_samples() const;

  // Lower bound on the cost from a to b: |b - a| (1 + w / v_tree).
  double heuristic(const Vec3& a, const Vec3& b) const;
  // True when the edge (a at ta) -> (b at tb) satisfies the kinematic part of admissibility
  // (t_b > t_a, |dp| <= v_tree dt (+1e-9), dt <= dt_max).
  bool kinematically_admissible(const Vec3& a, double ta_s, const Vec3& b, double tb_s) const;
  // True when spheres of radii ra, rb at distance d overlap enough to connect.
  bool spheres_connect(double d_m, double ra_m, double rb_m) const;
  // The radius, in (x, y, z, v_tree t), of the neighbour searches around a node at t_s with sphere
  // radius r_new_m: the sphere rule's connection radius, capped at the farthest node an edge to or
  // from it can reach (every kinematically admissible node lies strictly inside).
  double neighbour_radius(double r_new_m, double t_s) const;

 private:
  struct Impl;
  std::unique_ptr<Impl> impl_;
};

}  // namespace spot
