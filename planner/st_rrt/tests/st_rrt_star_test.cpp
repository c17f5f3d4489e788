#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>
#include <limits>
#include <map>
#include <numeric>
#include <set>

#include "spot/st_rrt/st_rrt_star.hpp"

namespace spot {
namespace {

// A random world: static pillars (points on vertical lines) and moving blobs, with the brute-force
// oracle of the clearance the planner must respect (dynamic points propagated to the grid's
// nearest bin, 0.1 s bins from t0 over 8 s; no dynamic term after t0 + 8 s, the prediction
// horizon).
struct World {
  std::vector<Vec3> stat, dyn, vel;
  double t0 = 0.0;
  StRrtProblem prob;

  ClearanceMap map() const {
    ClearanceOptions o;
    o.free_beyond_range = false;
    return ClearanceMap(stat, dyn, vel, t0, prob.start, o);
  }
  double dyn_distance(const Vec3& q, double t) const {
    if (t > t0 + 8.0) return std::numeric_limits<double>::infinity();
    const int k = std::clamp(static_cast<int>(std::lround((t - t0) / 0.1)), 0, 80);
    double d = std::numeric_limits<double>::infinity();
    for (std::size_t i = 0; i < dyn.size(); ++i) d = std::min(d, (dyn[i] + vel[i] * (0.1 * k) - q).norm());
    return d;
  }
  double clearance(const Vec3& q, double t) const {
    double d = dyn_distance(q, t);
    for (const auto& p : stat) d = std::min(d, (p - q).norm());
    return d;
  }
};

World RandomWorld(Rng& rng, int pillars, int blobs) {
  World w;
  w.t0 = rng.uniform(0.0, 5.0);
  w.prob.start = Vec3(0, rng.uniform(-1, 1), 1.5);
  w.prob.goal = Vec3(9, rng.uniform(-1, 1), 1.5);
  w.prob.t_start_s = w.t0;
  w.prob.bounds.lo = Vec3(-1, -4, 0.8);
  w.prob.bounds.hi = Vec3(10, 4, 2.5);
  for (int i = 0; i < pillars; ++i) {
    const double y = rng.uniform(-4, 4);  // y before x: the order these seeded worlds were made with
    const Vec3 c(rng.uniform(2, 7), y, 0);
    for (double z = 0; z <= 3.0; z += 0.25) w.stat.push_back(c + Vec3(0, 0, z));
  }
  for (int i = 0; i < blobs; ++i) {
    const double y = rng.uniform(-4, 4);  // y before x, as above
    const Vec3 c(rng.uniform(1, 8), y, 1.5);
    const double vy = rng.uniform(-0.5, 0.5);
    const Vec3 v(rng.uniform(-0.5, 0.5), vy, 0);
    for (double z = 0; z <= 3.0; z += 0.3) {
      w.dyn.push_back(c + Vec3(0, 0, z - 1.5));
      w.vel.push_back(v);
    }
  }
  return w;
}

// Every edge of the tree: t_j > t_i and |dp| <= v_tree dt (<= vmax dt), dt <= dt_max.
void ExpectTreeAdmissible(const StRrtStar& rrt) {
  const auto& o = rrt.options();
  const auto& nodes = rrt.nodes();
  ASSERT_FALSE(nodes.empty());
  EXPECT_EQ(nodes[0].parent, -1);
  for (std::size_t j = 1; j < nodes.size(); ++j) {
    ASSERT_GE(nodes[j].parent, 0);
    const StNode& i = nodes[static_cast<std::size_t>(nodes[j].parent)];
    const double dt = nodes[j].t_s - i.t_s;
    ASSERT_GT(dt, 0.0);
    ASSERT_LE(dt, o.dt_max_s + 1e-9);
    ASSERT_LE((nodes[j].p - i.p).norm(), o.tree_speed_mps * dt + 1e-9);
    ASSERT_LE((nodes[j].p - i.p).norm(), 1.0 * dt + 1e-9);  // vmax = 1 m/s
  }
}

void ExpectPathSafe(const World& w, const StRrtStar& rrt) {
  const auto path = rrt.best_path();
  ASSERT_GE(path.size(), 2u);
  EXPECT_EQ(path.front().p, w.prob.start);
  EXPECT_EQ(path.back().p, w.prob.goal);
  double max_speed = 0.0;
  for (const auto& v : w.vel) max_speed = std::max(max_speed, v.norm());
  for (std::size_t k = 1; k < path.size(); ++k) {
    ASSERT_GT(path[k].t_s, path[k - 1].t_s);
    ASSERT_LE((path[k].p - path[k - 1].p).norm(), 0.75 * (path[k].t_s - path[k - 1].t_s) + 1e-9);
    // Clearance >= r_min at the node's time (the root is the vehicle and exempt).
    ASSERT_GE(w.clearance(path[k].p, path[k].t_s), 1.0) << "node " << k;
    // Against exact constant-velocity propagation to the node time: off by at most half a bin
    // (within the 8 s prediction horizon; beyond it the static clearance alone).
    double exact = std::numeric_limits<double>::infinity();
    for (const auto& p : w.stat) exact = std::min(exact, (p - path[k].p).norm());
    const double dt = std::max(path[k].t_s - w.t0, 0.0);
    if (dt <= 8.0)
      for (std::size_t i = 0; i < w.dyn.size(); ++i) exact = std::min(exact, (w.dyn[i] + w.vel[i] * dt - path[k].p).norm());
    ASSERT_GE(exact, 1.0 - 0.05 * max_speed - 1e-9);
  }
}

TEST(StRrtStar, RandomWorldsEdgesAdmissiblePathsClearAndRefinementNeverIncreasesCost) {
  Rng world_rng(2024);
  int solved = 0;
  for (int trial = 0; trial < 200; ++trial) {
    const World w = RandomWorld(world_rng, 1 + trial % 4, trial % 5);
    const ClearanceMap map = w.map();
    Rng rng(DeriveSeed(99, {static_cast<std::uint64_t>(trial)}));
    StRrtStar rrt;
    const StRrtResult r = rrt.plan(w.prob, map, rng, 500);
    ASSERT_NE(r.status, StRrtStatus::kInvalidInput);
    ExpectTreeAdmissible(rrt);
    double cost = r.best_cost;
    if (r.status == StRrtStatus::kSolved) {
      ++solved;
      ExpectPathSafe(w, rrt);
      // A path cost is never below the admissible lower bound d (1 + w / v).
      EXPECT_GE(cost, rrt.heuristic(w.prob.start, w.prob.goal) - 1e-9);
    }
    for (int k = 0; k < 3; ++k) {
      const StRrtResult rr = rrt.refine(map, rng, 150);
      ASSERT_LE(rr.best_cost, cost + 1e-9) << "trial " << trial;
      cost = rr.best_cost;
    }
    ExpectTreeAdmissible(rrt);
    if (rrt.has_solution()) ExpectPathSafe(w, rrt);
  }
  EXPECT_GT(solved, 120);
}

// The prediction horizon: an obstacle crosses the goal at t0 + 8 s, the last bin of the grid, and
// has left it long before the tree can arrive (9 m at 0.75 m/s: 12 s). A tree that read the last bin
// for later times would find the goal blocked for ever (the old behaviour: no solution). Invariant
// on every node, against the brute-force oracle: its clearance is the static one plus, within the
// horizon only, the dynamic one at its bin; nothing is judged by a frozen prediction.
TEST(StRrtStar, NodesAndGoalLinksBeyondThePredictionHorizonAreNotJudgedByAFrozenBin) {
  World w;
  w.t0 = 0.0;
  w.prob.start = Vec3(0, 0, 1.5);
  w.prob.goal = Vec3(9, 0, 1.5);
  w.prob.t_start_s = 0.0;
  w.prob.bounds.lo = Vec3(-1, -4, 0.8);
  w.prob.bounds.hi = Vec3(10, 4, 2.5);
  for (double z = 0; z <= 3.0; z += 0.3) {
    w.dyn.push_back(Vec3(9, -8, z));  // at (9, 0) at t = 8 s, at (9, 4) at t = 12 s
    w.vel.push_back(Vec3(0, 1, 0));
  }
  const ClearanceMap map = w.map();
  ASSERT_DOUBLE_EQ(map.prediction_end_s(), 8.0);
  StRrtStar rrt;
  Rng rng(3);
  const StRrtResult r = rrt.plan(w.prob, map, rng, 1500);
  ASSERT_EQ(r.status, StRrtStatus::kSolved);
  EXPECT_GT(rrt.best_goal_time_s(), 8.0);
  ExpectPathSafe(w, rrt);
  const double cap = std::max({rrt.options().r_max_m + rrt.options().robot_radius_m, rrt.options().r_min_m,
                               rrt.options().goal_min_clearance_m});
  int beyond = 0;
  for (const StNode& n : rrt.nodes()) {
    if (n.parent < 0) continue;
    beyond += n.t_s > 8.0;
    EXPECT_NEAR(n.clearance_m, std::min(w.clearance(n.p, n.t_s), cap), 1e-9) << "node at t=" << n.t_s;
  }
  EXPECT_GT(beyond, 10);
  // The map itself: no dynamic term after the horizon, the static one is still there.
  EXPECT_TRUE(std::isinf(map.dynamic_distance(Vec3(9, 0, 1.5), 8.5)));
  EXPECT_NEAR(map.dynamic_distance(Vec3(9, 0, 1.5), 8.0), 0.0, 1e-6);
  EXPECT_TRUE(map.query(Vec3(9, 0, 1.5), 8.5).beyond_horizon);
}

TEST(StRrtStar, ObstacleFreeCostWithinFivePercentOfStraightLineAtTreeSpeed) {
  // Straight-line cost at tree speed: d + w d / v_tree = d (1 + w / v_tree) (= 2 d at the defaults),
  // the smallest cost any admissible path can have.
  World w;
  w.prob.start = Vec3(0, 0, 1.5);
  w.prob.goal = Vec3(10, 0, 1.5);
  w.prob.bounds.lo = Vec3(-1, -3, 0.8);
  w.prob.bounds.hi = Vec3(11, 3, 2.5);
  const ClearanceMap map = w.map();
  Rng rng(1);
  StRrtStar rrt;
  const StRrtResult r = rrt.plan(w.prob, map, rng, 4000);
  ASSERT_EQ(r.status, StRrtStatus::kSolved);
  const double straight = 10.0 * (1.0 + 0.75 / 0.75);
  EXPECT_GE(r.best_cost, straight - 1e-9);
  EXPECT_LE(r.best_cost, 1.05 * straight);
  ExpectTreeAdmissible(rrt);
}

TEST(StRrtStar, SameSeedSameTree) {
  Rng wr(5);
  const World w = RandomWorld(wr, 3, 3);
  const ClearanceMap map = w.map();
  StRrtStar a, b;
  Rng ra(17), rb(17);
  const auto x = a.plan(w.prob, map, ra, 800);
  const auto y = b.plan(w.prob, map, rb, 800);
  ASSERT_EQ(x.num_nodes, y.num_nodes);
  ASSERT_EQ(x.best_cost, y.best_cost);
  for (int i = 0; i < a.num_nodes(); ++i) {
    ASSERT_EQ(a.nodes()[i].p, b.nodes()[i].p);
    ASSERT_EQ(a.nodes()[i].t_s, b.nodes()[i].t_s);
  }
}

// Brute-force validity of each node against a new world, closed over ancestors (no repair).
std::multiset<std::pair<double, double>> OracleSurvivors(const World& w, const std::vector<StNode>& nodes,
                                                    const StRrtOptions& o) {
  std::vector<int> order(nodes.size());
  std::iota(order.begin(), order.end(), 0);
  std::sort(order.begin(), order.end(), [&](int a, int b) { return nodes[a].t_s < nodes[b].t_s; });
  std::vector<char> ok(nodes.size(), 0);
  std::vector<double> radius(nodes.size());
  for (std::size_t i = 0; i < nodes.size(); ++i) {
    radius[i] = std::min(w.clearance(nodes[i].p, nodes[i].t_s) - o.robot_radius_m, o.r_max_m);
  }
  std::multiset<std::pair<double, double>> out;
  for (int i : order) {
    const StNode& n = nodes[i];
    if (n.parent < 0) {
      ok[i] = 1;
    } else if (ok[n.parent] && w.clearance(n.p, n.t_s) >= o.r_min_m) {
      const StNode& p = nodes[n.parent];
      bool edge = (n.p - p.p).norm() + o.overlap_margin_m < o.overlap_factor * (radius[n.parent] + radius[i]);
      const int k = EdgeSampleCount(p.p, p.t_s, n.p, n.t_s, o.edge_check);
      for (int s = 0; s < k && edge; ++s) {
        const double f = static_cast<double>(s) / (k - 1);
        edge = w.dyn_distance(p.p + f * (n.p - p.p), p.t_s + f * (n.t_s - p.t_s)) >= o.edge_min_dynamic_clearance_m;
      }
      ok[i] = edge;
    }
    if (ok[i]) out.insert({n.t_s, n.p.x()});
  }
  return out;
}

TEST(StRrtStar, EvaluatePrunesExactlyTheNodesBruteForceFindsInvalid) {
  Rng wr(77);
  for (int trial = 0; trial < 20; ++trial) {
    World w = RandomWorld(wr, 2, 1);
    StRrtStar rrt;
    Rng rng(trial);
    rrt.plan(w.prob, w.map(), rng, 800);
    // New observation: more moving blobs appear.
    World w2 = RandomWorld(wr, 0, 4);
    w2.stat = w.stat;
    w2.t0 = w.t0;
    w2.prob = w.prob;
    for (std::size_t i = 0; i < w.dyn.size(); ++i) {
      w2.dyn.push_back(w.dyn[i]);
      w2.vel.push_back(w.vel[i]);
    }
    const auto expected = OracleSurvivors(w2, rrt.nodes(), rrt.options());
    const int before = rrt.num_nodes();
    const StRrtEvaluation ev = rrt.evaluate(w2.map(), /*repair=*/false);
    std::multiset<std::pair<double, double>> got;
    for (const auto& n : rrt.nodes()) got.insert({n.t_s, n.p.x()});
    ASSERT_EQ(got, expected) << "trial " << trial;
    ASSERT_EQ(ev.pruned, before - static_cast<int>(expected.size()));
    ExpectTreeAdmissible(rrt);
    if (ev.has_solution) ExpectPathSafe(w2, rrt);
  }
}

TEST(StRrtStar, EvaluateWithRepairKeepsOnlyValidNodesAndEveryOracleSurvivor) {
  Rng wr(78);
  for (int trial = 0; trial < 20; ++trial) {
    World w = RandomWorld(wr, 2, 1);
    StRrtStar rrt;
    Rng rng(100 + trial);
    rrt.plan(w.prob, w.map(), rng, 800);
    World w2 = RandomWorld(wr, 0, 4);
    w2.stat = w.stat;
    w2.t0 = w.t0;
    w2.prob = w.prob;
    const auto must_survive = OracleSurvivors(w2, rrt.nodes(), rrt.options());
    rrt.evaluate(w2.map(), /*repair=*/true);
    std::multiset<std::pair<double, double>> got;
    for (const auto& n : rrt.nodes()) got.insert({n.t_s, n.p.x()});
    for (const auto& k : must_survive) ASSERT_TRUE(got.count(k)) << "trial " << trial;
    // Every surviving node is valid by brute force (the whole tree is a valid tree).
    const auto valid = OracleSurvivors(w2, rrt.nodes(), rrt.options());
    ASSERT_EQ(valid, got) << "trial " << trial;
    ExpectTreeAdmissible(rrt);
    if (rrt.has_solution()) ExpectPathSafe(w2, rrt);
  }
}

TEST(StRrtStar, EvaluateAgainstTheSameMapKeepsTheBestPath) {
  Rng wr(3);
  const World w = RandomWorld(wr, 2, 2);
  const ClearanceMap map = w.map();
  StRrtStar rrt;
  Rng rng(4);
  rrt.plan(w.prob, map, rng, 1500);
  ASSERT_TRUE(rrt.has_solution());
  const double c = rrt.best_cost();
  const int n = rrt.num_nodes();
  const StRrtEvaluation ev = rrt.evaluate(map);
  EXPECT_TRUE(ev.best_path_valid);
  EXPECT_EQ(ev.pruned, 0);
  EXPECT_EQ(rrt.num_nodes(), n);
  EXPECT_NEAR(rrt.best_cost(), c, 1e-9);
}

TEST(StRrtStar, RerootKeepsTheSubtreeShiftsTimesAndKeepsAdmissibility) {
  Rng wr(9);
  const World w = RandomWorld(wr, 2, 2);
  const ClearanceMap map = w.map();
  StRrtStar rrt;
  Rng rng(10);
  rrt.plan(w.prob, map, rng, 1500);
  ASSERT_TRUE(rrt.has_solution());
  const auto ids = rrt.best_path_ids();
  ASSERT_GE(ids.size(), 3u);
  const int id = ids[2];
  const StNode committed = rrt.nodes()[id];
  const double cost_before = rrt.best_cost();
  // Subtree size by brute force.
  int subtree = 0;
  for (int i = 0; i < rrt.num_nodes(); ++i) {
    int k = i;
    while (k >= 0 && k != id) k = rrt.nodes()[k].parent;
    subtree += k == id;
  }
  ASSERT_TRUE(rrt.reroot(id, committed.t_s + 0.3));
  EXPECT_EQ(rrt.num_nodes(), subtree);
  EXPECT_EQ(rrt.nodes()[0].p, committed.p);
  EXPECT_DOUBLE_EQ(rrt.nodes()[0].t_s, committed.t_s + 0.3);
  EXPECT_EQ(rrt.nodes()[0].cost, 0.0);
  ExpectTreeAdmissible(rrt);
  for (const auto& n : rrt.nodes()) EXPECT_GE(n.t_s, rrt.nodes()[0].t_s);
  ASSERT_TRUE(rrt.has_solution());
  EXPECT_NEAR(rrt.best_cost(), cost_before - committed.cost, 1e-9);
  // The tree keeps growing after a re-root.
  rrt.evaluate(map);
  rrt.refine(map, rng, 300);
  ExpectTreeAdmissible(rrt);
}

TEST(StRrtStar, RerootAtStateDropsEarlierNodesAndKeepsAdmissibility) {
  Rng wr(19);
  const World w = RandomWorld(wr, 2, 2);
  const ClearanceMap map = w.map();
  StRrtStar rrt;
  Rng rng(20);
  rrt.plan(w.prob, map, rng, 1500);
  ASSERT_TRUE(rrt.has_solution());
  const auto path = rrt.best_path();
  // Commit to a point between the second and third path nodes.
  const Vec3 p = 0.5 * (path[1].p + path[2].p);
  const double t = 0.5 * (path[1].t_s + path[2].t_s);
  ASSERT_TRUE(rrt.reroot_at(p, t, map));
  EXPECT_EQ(rrt.nodes()[0].p, p);
  for (std::size_t i = 1; i < rrt.nodes().size(); ++i) EXPECT_GT(rrt.nodes()[i].t_s, t);
  ExpectTreeAdmissible(rrt);
  for (std::size_t j = 1; j < rrt.nodes().size(); ++j) {
    const StNode& n = rrt.nodes()[j];
    const StNode& par = rrt.nodes()[static_cast<std::size_t>(n.parent)];
    EXPECT_TRUE(rrt.spheres_connect((n.p - par.p).norm(), par.radius_m, n.radius_m));
  }
  rrt.refine(map, rng, 500);
  ExpectTreeAdmissible(rrt);
}

// The neighbour searches are capped at the kinematic reach (st_rrt_star.cpp, search_radius): every
// node an edge can join (kinematically admissible, spheres that may connect) must lie strictly inside, in the index's own arithmetic (squared differences
// of x, y, z and v_tree t summed in that order), or the cap would change the trees. Edges at the
// admissibility limits (dt at dt_max + 1e-9, |dp| at v_tree dt + 1e-9, in every direction) at times
// up to 1e6 s, both ways in time. A reach without the sqrt(2) fails, and so would one without the
// margin for the time coordinate's rounding at large t.
TEST(StRrtStar, NeighbourRadiusHoldsEveryKinematicallyAdmissibleNode) {
  for (const double v : {0.75, 0.3, 2.5}) {
    StRrtOptions o;
    o.tree_speed_mps = v;
    const StRrtStar rrt(o);
    Rng rng(17);
    int admissible = 0;
    for (int k = 0; k < 200000; ++k) {
      const double t = k % 3 == 0 ? rng.uniform(0.0, 1e6) : rng.uniform(0.0, 300.0);
      const double dt = k % 2 == 0 ? o.dt_max_s + 1e-9 * rng.uniform(0.0, 1.0) : rng.uniform(0.0, o.dt_max_s);
      Vec3 u(rng.uniform(-1.0, 1.0), rng.uniform(-1.0, 1.0), rng.uniform(-1.0, 1.0));
      if (!(u.norm() > 1e-3)) continue;
      u /= u.norm();
      const double reach = (v * dt + 1e-9) * (k % 5 == 0 ? rng.uniform(0.0, 1.0) : 1.0);
      const Vec3 a(rng.uniform(-100.0, 100.0), rng.uniform(-100.0, 100.0), rng.uniform(0.0, 5.0));
      const Vec3 b = a + reach * u;
      const double ta = t, tb = t + dt;
      const double r_new = k % 7 == 0 ? o.r_max_m : o.r_min_m - o.robot_radius_m;
      if (!rrt.kinematically_admissible(a, ta, b, tb) || !rrt.spheres_connect((b - a).norm(), r_new, o.r_max_m)) continue;
      ++admissible;
      for (const bool from_a : {true, false}) {  // the search runs from either end
        const Vec3& q = from_a ? a : b;
        const Vec3& p = from_a ? b : a;
        const double tq = from_a ? ta : tb, tp = from_a ? tb : ta;
        const double dx = q[0] - p[0], dy = q[1] - p[1], dz = q[2] - p[2], dtau = v * tq - v * tp;
        double d2 = 0.0;
        d2 += dx * dx;
        d2 += dy * dy;
        d2 += dz * dz;
        d2 += dtau * dtau;
        const double r = rrt.neighbour_radius(r_new, tq);
        ASSERT_LT(d2, r * r) << "v " << v << " t " << tq << " dt " << dt;
      }
    }
    EXPECT_GT(admissible, 20000);
  }
  // The cap binds only below the connection radius, and a NaN time keeps the connection radius.
  const StRrtStar rrt;
  const double cap = rrt.neighbour_radius(1.5, 0.0);
  EXPECT_NEAR(cap, std::sqrt(2.0) * 0.75 * 2.0, 1e-5);
  EXPECT_GT(rrt.neighbour_radius(1.5, std::nan("")), cap + 0.5);
}

TEST(StRrtStar, BlockedStartAndInvalidInputAreReported) {
  World w;
  w.prob.start = Vec3(0, 0, 1.5);
  w.prob.goal = Vec3(5, 0, 1.5);
  w.prob.bounds.lo = Vec3(-1, -2, 0.8);
  w.prob.bounds.hi = Vec3(6, 2, 2.5);
  w.stat.push_back(Vec3(0.1, 0, 1.5));
  StRrtStar rrt;
  Rng rng(1);
  EXPECT_EQ(rrt.plan(w.prob, w.map(), rng, 100).status, StRrtStatus::kStartBlocked);
  w.prob.start.x() = std::nan("");
  EXPECT_EQ(rrt.plan(w.prob, w.map(), rng, 100).status, StRrtStatus::kInvalidInput);
  EXPECT_STREQ(to_string(StRrtStatus::kSolved), "solved");
}

}  // namespace
}  // namespace spot
