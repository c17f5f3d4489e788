// ST-RRT* (SPOT paper Sec. III-B). Contracts in the header; the reasons for each choice here.
//
// * Fixed node times. A rewire in a spatio-temporal tree would change the child's arrival time and
//   with it every descendant's time, clearance and admissibility. Keeping times fixed and accepting
//   only parents that are admissible for the existing time keeps every edge valid by construction
//   and makes "refinement never increases the best cost" hold exactly (only costs move, downward).
// * Edge check. SPOT checks clearance at the nodes (their times) only; the sphere overlap certifies
//   a static clearance > robot radius along the segment ((r_i + r_j + 0.6 - d) / 2 > 0.385 m for
//   r >= 0.7 m), but an obstacle can cross the segment between t_i and t_j. We therefore also
//   sample the DYNAMIC clearance along the edge (threshold edge_min_dynamic_clearance_m = 0.5 m, the
//   FSM's safety distance). This is an addition to the paper, noted in the report.
// * The prediction horizon. Nodes are sampled up to 4 d / v_tree ahead (tens of seconds in the
//   paper's arena) while the map predicts moving obstacles for 8 s only. Every clearance query goes
//   through ClearanceMap, which answers with the static clearance alone after prediction_end_s()
//   (no dynamic term), instead of the grid's last bin (obstacles frozen at their 8 s positions,
//   SPOT's code): so a node, an edge sample or a goal link beyond the horizon is never judged by a
//   frozen prediction. Such a part of the tree is provisional: evaluate() re-checks every node
//   against each new map, whose horizon has moved on, and only the part within the sensing
//   horizon becomes a trajectory, which the safety monitor checks within the prediction horizon.
// * dt_max on every edge, dt_min only when steering: the corridor (Sec. III-C) assumes segments of
//   at most 2 s; a rewire edge shorter than 0.5 s is harmless.
// * Nearest neighbour in (x, y, z, v_tree t): one second counts as the distance flown in it at tree
//   speed, so "near" means "reachable soon", and the radius for connectable neighbours follows from
//   the sphere rule: |dp| < 0.95 (r_new + r_max) - 0.1 and dt <= dt_max.
#include "spot/st_rrt/st_rrt_star.hpp"
#include "spot/core/headings.hpp"

#include "informed_set.hpp"
#include "nearest_set.hpp"
#include "node_index.hpp"

#include <Eigen/Geometry>

#include <algorithm>
#include <chrono>
#include <cmath>
#include <numeric>
#include <utility>

namespace spot {

const char* to_string(StRrtStatus s) {
  switch (s) {
    case StRrtStatus::kSolved: return "solved";
    case StRrtStatus::kNoSolution: return "no_solution";
    case StRrtStatus::kStartBlocked: return "start_blocked";
    case StRrtStatus::kInvalidInput: return "invalid_input";
  }
  return "unknown";
}

namespace {

constexpr double kAdmissibleSlack = 1e-9;

// A goal connection from a tree node.
struct GoalLink {
  int node = -1;
  double edge_cost = 0.0;
  double t_goal_s = 0.0;
  Vec3 p = Vec3::Zero();  // the goal node's position (a point of the goal region)
};

}  // namespace

struct StRrtStar::Impl {
  StRrtOptions opt;
  StRrtProblem prob;
  std::vector<StNode> nodes;
  std::vector<std::vector<int>> children;
  std::vector<GoalLink> goal_links;
  // The nodes as 4-D points (x, y, z, v_tree t) for the neighbour searches (node_index.hpp).
  st_rrt_detail::NodeIndex index;
  std::int64_t total_samples = 0;
  bool has_tree = false;
  // Cached best goal link (index into goal_links), recomputed when costs change.
  mutable bool best_dirty = true;
  mutable int best_link = -1;
  // Scratch buffers.
  std::vector<std::pair<std::uint32_t, double>> near;
  // extend()'s parent candidates, kept between samples: a vector per sample was 1 740 allocations
  // and 0.26 M instructions of BM_Replay/spot's Initial call.
  struct Cand { double cost; int id; };
  std::vector<Cand> cands;

  explicit Impl(const StRrtOptions& o) : opt(o) {}

  double edge_cost(const Vec3& a, double ta, const Vec3& b, double tb) const {
    return (b - a).norm() + opt.time_weight_mps * (tb - ta);
  }
  bool kinematic(const Vec3& a, double ta, const Vec3& b, double tb) const {
    const double dt = tb - ta;
    if (!(dt > 0.0) || dt > opt.dt_max_s + kAdmissibleSlack) return false;
    return (b - a).norm() <= opt.tree_speed_mps * dt + kAdmissibleSlack;
  }
  bool overlap(double d, double ra, double rb) const {
    return d + opt.overlap_margin_m < opt.overlap_factor * (ra + rb);
  }
  // Node clearances matter up to r_max + robot radius (the sphere radius saturates there): cap the
  // searches at that value, which prunes them a lot.
  double clearance_cap() const {
    return std::max({opt.r_max_m + opt.robot_radius_m, opt.r_min_m, opt.goal_min_clearance_m});
  }
  double node_clearance(const ClearanceMap& map, const Vec3& p, double t) const {
    return map.clearance_capped(p, t, clearance_cap());
  }
  double radius_from(double clearance) const {
    return std::min(clearance - opt.robot_radius_m, opt.r_max_m);
  }
  bool edge_clear(const ClearanceMap& map, const Vec3& a, double ta, const Vec3& b, double tb) const {
    return map.edge_is_clear(a, ta, b, tb, opt.edge_min_dynamic_clearance_m, opt.edge_check,
                             ClearanceTerms::kDynamicOnly);
  }
  // Full admissibility of the edge from node i to node j (with current radii).
  bool edge_admissible(const ClearanceMap& map, const StNode& i, const StNode& j) const {
    if (!kinematic(i.p, i.t_s, j.p, j.t_s)) return false;
    if (!overlap((j.p - i.p).norm(), i.radius_m, j.radius_m)) return false;
    return edge_clear(map, i.p, i.t_s, j.p, j.t_s);
  }

  // Empties the index and indexes every node of `nodes` (a new tree, or one rebuilt after pruning).
  void rebuild_index() {
    // Cells a little wider than the largest connection radius (3.9 m by default): 1 to 1.6 times it
    // gave counts within 4 % of each other (node_index.hpp); the lists do not depend on it.
    index.clear(opt.tree_speed_mps, 1.25 * connect_radius(opt.r_max_m));
    for (const StNode& n : nodes) index.append(n.p.x(), n.p.y(), n.p.z(), n.t_s);
    index.rebuild();
  }
  void add_to_index(int id) {
    const StNode& n = nodes[static_cast<std::size_t>(id)];
    index.add(n.p.x(), n.p.y(), n.p.z(), n.t_s);
  }
  // The nearest node (least distance, then least id), -1 when there is none.
  int nearest(const Vec3& p, double t) const {
    const double q[4] = {p.x(), p.y(), p.z(), opt.tree_speed_mps * t};
    st_rrt_detail::NearestOne rs;
    index.find(rs, q);
    return rs.size() ? static_cast<int>(rs.id()) : -1;
  }
  // Nodes within the 4-D radius, nearest first (ties by id), at most max_neighbours.
  void radius_search(const Vec3& p, double t, double radius) {
    const double q[4] = {p.x(), p.y(), p.z(), opt.tree_speed_mps * t};
    st_rrt_detail::NearestSet rs(radius * radius, static_cast<std::size_t>(std::max(opt.max_neighbours, 0)), &near);
    index.find(rs, q);
  }
  double connect_radius(double r_new) const {
    const double d = opt.overlap_factor * (r_new + opt.r_max_m) - opt.overlap_margin_m;
    const double dt = opt.tree_speed_mps * opt.dt_max_s;
    return std::sqrt(std::max(d, 0.0) * std::max(d, 0.0) + dt * dt);
  }
  // The radius of the neighbour searches around a node at time t with sphere radius r_new: the
  // connection radius, capped at the farthest a kinematically admissible node can be. An edge
  // either way has |dt| <= dt_max (+ slack) and |dp| <= v_tree |dt| (+ slack), so its 4-D length
  // is at most sqrt(2) (v_tree dt_max + slack), well inside the sphere rule's 2.5 to 3.1 m. Every
  // user of the list (choose-parent, rewire, the orphans' repair) skips the nodes kinematic()
  // rejects, and the list is the nearest first: the nodes the cap leaves out are all beyond every
  // admissible one, so it only drops nodes that were skipped (the same trees, bit for bit). The
  // margin (1e-6 m, and 1e-12 of the time coordinate for the rounding of v_tree t) is far above
  // the rounding of the distances (test StRrtStar.NeighbourRadiusHoldsEveryKinematicallyAdmissibleNode).
  // Measured on BM_Replay/spot's Initial call: the radius searches 7.6 -> 4.3 M instructions, the
  // call 51.1 -> 47.2 M (callgrind); CPU 7.21 -> 6.15 ms, the whole replay 90.5 -> 81.3 ms (two
  // interleaved rounds of 5 repetitions). Cells sized for the capped radius measure the same.
  double search_radius(double r_new, double t) const {
    const double v = opt.tree_speed_mps;
    const double reach = std::sqrt(2.0) * (v * (opt.dt_max_s + kAdmissibleSlack) + kAdmissibleSlack) +
                         1e-6 + 1e-12 * std::abs(v * t);
    const double r = connect_radius(r_new);
    return reach < r ? reach : r;  // NaN (a NaN time) keeps the connection radius
  }

  int add_node(const StNode& n) {
    nodes.push_back(n);
    children.emplace_back();
    const int id = static_cast<int>(nodes.size()) - 1;
    if (n.parent >= 0) children[static_cast<std::size_t>(n.parent)].push_back(id);
    add_to_index(id);
    return id;
  }

  // Add `delta` to the cost of every node in the subtree of `id` (id excluded).
  void propagate_cost(int id, double delta) {
    std::vector<int> stack(children[static_cast<std::size_t>(id)].begin(),
                           children[static_cast<std::size_t>(id)].end());
    while (!stack.empty()) {
      const int k = stack.back();
      stack.pop_back();
      nodes[static_cast<std::size_t>(k)].cost += delta;
      for (int c : children[static_cast<std::size_t>(k)]) stack.push_back(c);
    }
  }

  void reparent(int child, int new_parent, double new_cost) {
    StNode& c = nodes[static_cast<std::size_t>(child)];
    auto& old_list = children[static_cast<std::size_t>(c.parent)];
    old_list.erase(std::find(old_list.begin(), old_list.end(), child));
    children[static_cast<std::size_t>(new_parent)].push_back(child);
    const double delta = new_cost - c.cost;
    c.parent = new_parent;
    c.cost = new_cost;
    propagate_cost(child, delta);
    best_dirty = true;
  }

  // Try to connect node id to the goal; records a goal link when admissible.
  void try_goal(const ClearanceMap& map, int id) {
    const StNode& n = nodes[static_cast<std::size_t>(id)];
    if (!((prob.goal - n.p).norm() < n.radius_m + std::max(0.0, prob.goal_radius_m))) return;
    const std::vector<Vec3> targets = prob.goal_radius_m > 0.0
                                          ? GoalRegionPoints(prob.goal, n.p, prob.goal_radius_m)
                                          : std::vector<Vec3>{prob.goal};
    for (std::size_t k = 0; k < targets.size(); ++k) {
      const Vec3& g = targets[k];
      const double dg = (g - n.p).norm();
      const double t_goal = n.t_s + std::max(dg / opt.tree_speed_mps, 1e-6);
      const bool clear = map.clearance_capped(g, t_goal, opt.goal_min_clearance_m) >= opt.goal_min_clearance_m;
      // The region's circle serves only when the centre itself is occupied at that time, and by a
      // moving obstacle: a goal covered by a static one stays unreachable (a point of the circle
      // behind it may merely be unseen, and "unseen" reads as free in a mapless planner).
      if (k == 0 && !clear && map.static_distance(g) < opt.goal_min_clearance_m) return;
      if (k == 0 && clear && !(dg < n.radius_m)) return;
      if (!(dg < n.radius_m) || !clear) continue;
      if (!edge_clear(map, n.p, n.t_s, g, t_goal)) continue;
      goal_links.push_back({id, edge_cost(n.p, n.t_s, g, t_goal), t_goal, g});
      best_dirty = true;
      return;  // the first admissible point of the region (the centre when it is free)
    }
  }

  int best_link_index() const {
    if (best_dirty) {
      best_link = -1;
      double best = std::numeric_limits<double>::infinity();
      for (std::size_t i = 0; i < goal_links.size(); ++i) {
        const double c = nodes[static_cast<std::size_t>(goal_links[i].node)].cost + goal_links[i].edge_cost;
        if (c < best) {
          best = c;
          best_link = static_cast<int>(i);
        }
      }
      best_dirty = false;
    }
    return best_link;
  }
  double best_cost() const {
    const int b = best_link_index();
    if (b < 0) return std::numeric_limits<double>::infinity();
    const GoalLink& g = goal_links[static_cast<std::size_t>(b)];
    return nodes[static_cast<std::size_t>(g.node)].cost + g.edge_cost;
  }

  // The spheroid's frame depends only on its foci (the problem's start and goal): computed once per
  // pair of foci instead of once per draw.
  mutable st_rrt_detail::SpheroidFrame frame;
  const st_rrt_detail::SpheroidFrame& frame_of(const Vec3& a, const Vec3& b) const {
    if (frame.a != a || frame.b != b) frame = st_rrt_detail::SpheroidFrame(a, b);
    return frame;
  }

  void sample(Rng& rng, Vec3* p, double* t) const {
    const Aabb& bb = prob.bounds;
    const double c_best = best_cost();
    const bool solved = std::isfinite(c_best);
    const double u = rng.uniform();
    if (u < opt.goal_bias) {
      *p = prob.goal;
    } else if (solved && opt.informed) {
      const double major =
          opt.tight_informed_set ? c_best / (1.0 + opt.time_weight_mps / opt.tree_speed_mps) : c_best;
      const st_rrt_detail::SpheroidFrame& f = frame_of(prob.start, prob.goal);
      const double r1 = 0.5 * major;
      const double r2 = 0.5 * std::sqrt(std::max(major * major - f.d * f.d, 0.0));
      Vec3 s;
      *p = st_rrt_detail::InformedSample(rng, f, r1, r2, bb, opt.max_redraws + 1, &s) ? s : st_rrt_detail::InBox(rng, bb.lo, bb.hi);
    } else if (u < opt.goal_bias + opt.local_fraction) {
      const Vec3 half = Vec3::Constant(opt.local_box_half_m);
      Vec3 lo = (prob.start - half).cwiseMax(bb.lo);
      Vec3 hi = (prob.start + half).cwiseMin(bb.hi);
      if (!((lo.array() <= hi.array()).all())) { lo = bb.lo; hi = bb.hi; }
      *p = st_rrt_detail::InBox(rng, lo, hi);
    } else {
      *p = st_rrt_detail::InBox(rng, bb.lo, bb.hi);
    }
    if (solved) {
      *t = prob.t_start_s + rng.uniform() * c_best / opt.time_weight_mps;
    } else {
      const double d = std::max((prob.goal - prob.start).norm(), 1.0);
      *t = prob.t_start_s + rng.uniform() * opt.time_span_factor * d / opt.tree_speed_mps;
    }
  }

  // One sample: steer, check, choose parent, insert, rewire, goal. Returns true when a node was added.
  bool extend(const ClearanceMap& map, Rng& rng) {
    Vec3 p_rand;
    double t_rand = 0.0;
    sample(rng, &p_rand, &t_rand);
    const int i_near = nearest(p_rand, t_rand);
    if (i_near < 0) return false;
    const StNode& nn = nodes[static_cast<std::size_t>(i_near)];
    if (!(nn.radius_m > 0.0)) return false;
    const Vec3 dp = p_rand - nn.p;
    const double dist = dp.norm();
    if (dist < 1e-9) return false;
    const double step = std::min({dist, nn.radius_m, opt.tree_speed_mps * opt.dt_max_s});
    StNode n;
    n.p = nn.p + dp * (step / dist);
    const double dt_sample = (t_rand - nn.t_s) * (step / dist);
    const double dt = std::clamp(std::max(dt_sample, step / opt.tree_speed_mps), opt.dt_min_s, opt.dt_max_s);
    n.t_s = nn.t_s + dt;
    n.clearance_m = node_clearance(map, n.p, n.t_s);
    if (n.clearance_m < opt.r_min_m) return false;
    n.radius_m = radius_from(n.clearance_m);

    // Choose parent: cheapest admissible neighbour (lazy: edge checks in cost order).
    radius_search(n.p, n.t_s, search_radius(n.radius_m, n.t_s));
    // A duplicate of an existing node (repeated goal samples steer to the same state) adds nothing.
    if (!near.empty() && near.front().second < 1e-12) return false;
    cands.clear();
    cands.reserve(near.size() + 1);
    bool near_listed = false;
    for (const auto& [idx, d2] : near) {
      (void)d2;
      const StNode& m = nodes[idx];
      near_listed |= static_cast<int>(idx) == i_near;
      if (!(m.radius_m > 0.0) || !kinematic(m.p, m.t_s, n.p, n.t_s)) continue;
      if (!overlap((n.p - m.p).norm(), m.radius_m, n.radius_m)) continue;
      cands.push_back({m.cost + edge_cost(m.p, m.t_s, n.p, n.t_s), static_cast<int>(idx)});
    }
    if (!near_listed && kinematic(nn.p, nn.t_s, n.p, n.t_s) && overlap(step, nn.radius_m, n.radius_m)) {
      cands.push_back({nn.cost + edge_cost(nn.p, nn.t_s, n.p, n.t_s), i_near});
    }
    std::sort(cands.begin(), cands.end(),
              [](const Cand& a, const Cand& b) { return a.cost < b.cost || (a.cost == b.cost && a.id < b.id); });
    int parent = -1;
    for (const Cand& c : cands) {
      const StNode& m = nodes[static_cast<std::size_t>(c.id)];
      if (edge_clear(map, m.p, m.t_s, n.p, n.t_s)) {
        parent = c.id;
        n.cost = c.cost;
        break;
      }
    }
    if (parent < 0) return false;
    n.parent = parent;
    const int id = add_node(n);

    // Rewire: neighbours later in time that become cheaper through the new node.
    for (const auto& [idx, d2] : near) {
      (void)d2;
      const int m_id = static_cast<int>(idx);
      if (m_id == parent) continue;
      const StNode& nw = nodes[static_cast<std::size_t>(id)];
      const StNode& m = nodes[idx];
      if (m.parent < 0 || !kinematic(nw.p, nw.t_s, m.p, m.t_s)) continue;
      if (!overlap((m.p - nw.p).norm(), nw.radius_m, m.radius_m)) continue;
      const double c = nw.cost + edge_cost(nw.p, nw.t_s, m.p, m.t_s);
      if (!(c < m.cost - 1e-12)) continue;
      if (!edge_clear(map, nw.p, nw.t_s, m.p, m.t_s)) continue;
      reparent(m_id, id, c);
    }
    try_goal(map, id);
    return true;
  }

  // Draw up to `samples` samples (or stop at the first solution / wall-clock cap).
  std::int64_t grow(const ClearanceMap& map, Rng& rng, std::int64_t samples, bool stop_at_first) {
    const auto t0 = std::chrono::steady_clock::now();
    std::int64_t drawn = 0;
    if (!(nodes.front().radius_m > 0.0)) return 0;
    for (; drawn < samples; ++drawn) {
      if (stop_at_first && best_link_index() >= 0) break;
      if (opt.wall_clock_cap_s > 0.0 && (drawn & 63) == 0 && drawn > 0) {
        const double el = std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count();
        if (el > opt.wall_clock_cap_s) break;
      }
      extend(map, rng);
    }
    total_samples += drawn;
    return drawn;
  }

  // Keep only nodes with keep[i] (parents must be kept or reassigned before); renumber, rebuild.
  void compact(const std::vector<char>& keep) {
    std::vector<int> remap(nodes.size(), -1);
    std::vector<StNode> out;
    out.reserve(nodes.size());
    // Parents precede children in time order; process by time so parents are renumbered first.
    std::vector<int> order(nodes.size());
    std::iota(order.begin(), order.end(), 0);
    std::stable_sort(order.begin(), order.end(),
                     [&](int a, int b) { return nodes[static_cast<std::size_t>(a)].t_s < nodes[static_cast<std::size_t>(b)].t_s; });
    // The root must come first even if a kept node shares its time (cannot happen: t_j > t_i).
    for (int i : order) {
      if (!keep[static_cast<std::size_t>(i)]) continue;
      remap[static_cast<std::size_t>(i)] = static_cast<int>(out.size());
      out.push_back(nodes[static_cast<std::size_t>(i)]);
    }
    for (StNode& n : out) n.parent = n.parent >= 0 ? remap[static_cast<std::size_t>(n.parent)] : -1;
    std::vector<GoalLink> links;
    for (const GoalLink& g : goal_links) {
      if (keep[static_cast<std::size_t>(g.node)]) links.push_back({remap[static_cast<std::size_t>(g.node)], g.edge_cost, g.t_goal_s, g.p});
    }
    nodes = std::move(out);
    goal_links = std::move(links);
    children.assign(nodes.size(), {});
    for (std::size_t i = 0; i < nodes.size(); ++i) {
      if (nodes[i].parent >= 0) children[static_cast<std::size_t>(nodes[i].parent)].push_back(static_cast<int>(i));
    }
    // Costs from the root (nodes are in time order, so parents come first).
    if (!nodes.empty()) nodes[0].cost = 0.0;
    for (std::size_t i = 1; i < nodes.size(); ++i) {
      const StNode& p = nodes[static_cast<std::size_t>(nodes[i].parent)];
      nodes[i].cost = p.cost + edge_cost(p.p, p.t_s, nodes[i].p, nodes[i].t_s);
    }
    best_dirty = true;
    rebuild_index();
  }

  StRrtResult result(StRrtStatus fallback, std::int64_t drawn) const;
};

StRrtStar::StRrtStar(const StRrtOptions& options) : impl_(std::make_unique<Impl>(options)) {}
StRrtStar::~StRrtStar() = default;
StRrtStar::StRrtStar(StRrtStar&&) noexcept = default;
StRrtStar& StRrtStar::operator=(StRrtStar&&) noexcept = default;

StRrtResult StRrtStar::Impl::result(StRrtStatus fallback, std::int64_t drawn) const {
  StRrtResult r;
  r.samples = drawn;
  r.num_nodes = static_cast<int>(nodes.size());
  r.best_cost = best_cost();
  r.status = std::isfinite(r.best_cost) ? StRrtStatus::kSolved : fallback;
  return r;
}

StRrtResult StRrtStar::plan(const StRrtProblem& problem, const ClearanceMap& map, Rng& rng,
                            std::int64_t max_samples) {
  Impl& m = *impl_;
  m.prob = problem;
  m.nodes.clear();
  m.children.clear();
  m.goal_links.clear();
  m.best_dirty = true;
  m.total_samples = 0;
  m.has_tree = false;
  const Aabb& bb = problem.bounds;
  if (!problem.start.allFinite() || !problem.goal.allFinite() || !std::isfinite(problem.t_start_s) ||
      !bb.lo.allFinite() || !bb.hi.allFinite() || !((bb.lo.array() <= bb.hi.array()).all())) {
    return m.result(StRrtStatus::kInvalidInput, 0);
  }
  m.rebuild_index();
  StNode root;
  root.p = problem.start;
  root.t_s = problem.t_start_s;
  root.clearance_m = m.node_clearance(map, root.p, root.t_s);
  root.radius_m = m.radius_from(root.clearance_m);
  m.add_node(root);
  m.has_tree = true;
  if (!(root.radius_m > 0.0)) return m.result(StRrtStatus::kStartBlocked, 0);
  m.try_goal(map, 0);
  const std::int64_t drawn = m.grow(map, rng, max_samples, m.opt.stop_at_first_solution);
  StRrtResult r = m.result(StRrtStatus::kNoSolution, drawn);
  r.path = best_path();
  return r;
}

StRrtResult StRrtStar::refine(const ClearanceMap& map, Rng& rng, std::int64_t samples) {
  Impl& m = *impl_;
  if (!m.has_tree || m.nodes.empty()) return m.result(StRrtStatus::kInvalidInput, 0);
  if (!(m.nodes.front().radius_m > 0.0)) return m.result(StRrtStatus::kStartBlocked, 0);
  const std::int64_t drawn = m.grow(map, rng, samples, false);
  StRrtResult r = m.result(StRrtStatus::kNoSolution, drawn);
  r.path = best_path();
  return r;
}

bool StRrtStar::reroot(int id, double t_root_s) {
  Impl& m = *impl_;
  if (!m.has_tree || id < 0 || id >= static_cast<int>(m.nodes.size()) || !std::isfinite(t_root_s)) return false;
  std::vector<char> keep(m.nodes.size(), 0);
  std::vector<int> stack{id};
  while (!stack.empty()) {
    const int k = stack.back();
    stack.pop_back();
    keep[static_cast<std::size_t>(k)] = 1;
    for (int c : m.children[static_cast<std::size_t>(k)]) stack.push_back(c);
  }
  const double delta = t_root_s - m.nodes[static_cast<std::size_t>(id)].t_s;
  for (std::size_t i = 0; i < m.nodes.size(); ++i) {
    if (keep[i]) m.nodes[i].t_s += delta;
  }
  for (GoalLink& g : m.goal_links) g.t_goal_s += delta;
  m.nodes[static_cast<std::size_t>(id)].parent = -1;
  m.compact(keep);
  m.prob.start = m.nodes.front().p;
  m.prob.t_start_s = m.nodes.front().t_s;
  return true;
}

bool StRrtStar::reroot_at(const Vec3& p, double t_s, const ClearanceMap& map) {
  Impl& m = *impl_;
  if (!m.has_tree || !p.allFinite() || !std::isfinite(t_s)) return false;
  StNode root;
  root.p = p;
  root.t_s = t_s;
  root.clearance_m = m.node_clearance(map, p, t_s);
  root.radius_m = m.radius_from(root.clearance_m);
  if (!(root.radius_m > 0.0)) return false;
  // Time order: parents before children.
  std::vector<int> order(m.nodes.size());
  std::iota(order.begin(), order.end(), 0);
  std::stable_sort(order.begin(), order.end(), [&](int a, int b) {
    return m.nodes[static_cast<std::size_t>(a)].t_s < m.nodes[static_cast<std::size_t>(b)].t_s;
  });
  const int old_n = static_cast<int>(m.nodes.size());
  std::vector<char> keep(static_cast<std::size_t>(old_n) + 1, 0);
  const int new_root = old_n;  // appended below, renumbered to 0 by compact()
  std::vector<int> new_parent(static_cast<std::size_t>(old_n), -1);
  for (int i : order) {
    const StNode& n = m.nodes[static_cast<std::size_t>(i)];
    if (!(n.t_s > t_s)) continue;
    if (n.parent >= 0 && keep[static_cast<std::size_t>(n.parent)]) {
      keep[static_cast<std::size_t>(i)] = 1;
      new_parent[static_cast<std::size_t>(i)] = n.parent;
    } else if (m.edge_admissible(map, root, n)) {
      keep[static_cast<std::size_t>(i)] = 1;
      new_parent[static_cast<std::size_t>(i)] = new_root;
    }
  }
  for (int i = 0; i < old_n; ++i) {
    if (keep[static_cast<std::size_t>(i)]) m.nodes[static_cast<std::size_t>(i)].parent = new_parent[static_cast<std::size_t>(i)];
  }
  m.nodes.push_back(root);
  m.children.emplace_back();
  keep[static_cast<std::size_t>(new_root)] = 1;
  m.compact(keep);
  m.prob.start = p;
  m.prob.t_start_s = t_s;
  m.try_goal(map, 0);
  return true;
}

StRrtEvaluation StRrtStar::evaluate(const ClearanceMap& map, bool repair) {
  Impl& m = *impl_;
  StRrtEvaluation ev;
  if (!m.has_tree || m.nodes.empty()) return ev;
  // The best path before, to tell whether it survives unchanged.
  const std::vector<int> old_ids = best_path_ids();
  const int old_link = m.best_link_index();
  const int n = static_cast<int>(m.nodes.size());
  std::vector<int> order(static_cast<std::size_t>(n));
  std::iota(order.begin(), order.end(), 0);
  std::stable_sort(order.begin(), order.end(), [&](int a, int b) {
    return m.nodes[static_cast<std::size_t>(a)].t_s < m.nodes[static_cast<std::size_t>(b)].t_s;
  });
  std::vector<char> keep(static_cast<std::size_t>(n), 0);
  std::vector<char> same_parent(static_cast<std::size_t>(n), 0);
  // Re-check every node's clearance and radius first (edges need both end radii).
  for (StNode& nd : m.nodes) {
    nd.clearance_m = m.node_clearance(map, nd.p, nd.t_s);
    nd.radius_m = m.radius_from(nd.clearance_m);
  }
  for (int i : order) {
    StNode& nd = m.nodes[static_cast<std::size_t>(i)];
    if (nd.parent < 0) {  // the root: never pruned
      keep[static_cast<std::size_t>(i)] = 1;
      same_parent[static_cast<std::size_t>(i)] = 1;
      continue;
    }
    if (nd.clearance_m < m.opt.r_min_m) continue;
    const StNode& par = m.nodes[static_cast<std::size_t>(nd.parent)];
    if (keep[static_cast<std::size_t>(nd.parent)] && m.edge_admissible(map, par, nd)) {
      keep[static_cast<std::size_t>(i)] = 1;
      same_parent[static_cast<std::size_t>(i)] = 1;
      continue;
    }
    if (!repair) continue;
    // Orphan: cheapest admissible surviving node earlier in time.
    m.radius_search(nd.p, nd.t_s, m.search_radius(nd.radius_m, nd.t_s));
    int best = -1;
    double best_c = std::numeric_limits<double>::infinity();
    for (const auto& [idx, d2] : m.near) {
      (void)d2;
      if (!keep[idx]) continue;
      const StNode& q = m.nodes[idx];
      const double c = q.cost + m.edge_cost(q.p, q.t_s, nd.p, nd.t_s);
      if (c < best_c && m.edge_admissible(map, q, nd)) {
        best_c = c;
        best = static_cast<int>(idx);
      }
    }
    if (best >= 0) {
      nd.parent = best;
      nd.cost = best_c;  // provisional; compact() recomputes from the root
      keep[static_cast<std::size_t>(i)] = 1;
      ++ev.reconnected;
    }
  }
  // Goal links: recheck against the new map.
  std::vector<char> link_ok(m.goal_links.size(), 0);
  for (std::size_t k = 0; k < m.goal_links.size(); ++k) {
    const GoalLink& g = m.goal_links[k];
    const StNode& nd = m.nodes[static_cast<std::size_t>(g.node)];
    link_ok[k] = keep[static_cast<std::size_t>(g.node)] && (g.p - nd.p).norm() < nd.radius_m &&
                 map.clearance_capped(g.p, g.t_goal_s, m.opt.goal_min_clearance_m) >= m.opt.goal_min_clearance_m &&
                 m.edge_clear(map, nd.p, nd.t_s, g.p, g.t_goal_s);
  }
  ev.best_path_valid = old_link >= 0 && link_ok[static_cast<std::size_t>(old_link)];
  for (int id : old_ids) ev.best_path_valid = ev.best_path_valid && keep[static_cast<std::size_t>(id)] && same_parent[static_cast<std::size_t>(id)];
  std::vector<GoalLink> links;
  for (std::size_t k = 0; k < m.goal_links.size(); ++k) {
    if (link_ok[k]) links.push_back(m.goal_links[k]);
  }
  m.goal_links = std::move(links);
  for (char k : keep) ev.pruned += k ? 0 : 1;
  m.compact(keep);
  ev.best_cost = m.best_cost();
  ev.has_solution = std::isfinite(ev.best_cost);
  return ev;
}

void StRrtStar::set_goal(const Vec3& goal, const ClearanceMap& map) {
  Impl& m = *impl_;
  m.prob.goal = goal;
  m.goal_links.clear();
  m.best_dirty = true;
  for (int i = 0; i < static_cast<int>(m.nodes.size()); ++i) m.try_goal(map, i);
}

std::vector<Vec3> GoalRegionPoints(const Vec3& goal, const Vec3& from, double radius_m) {
  std::vector<Vec3> out{goal};
  if (!(radius_m > 0.0)) return out;
  Vec3 u = from - goal;
  u.z() = 0.0;
  u = u.norm() > 1e-9 ? Vec3(u / u.norm()) : Vec3::UnitX();
  for (int k = 0; k < 8; ++k) out.push_back(goal + radius_m * AlternatingHeading(u, k, 8));
  return out;
}

bool StRrtStar::has_solution() const { return impl_->best_link_index() >= 0; }
double StRrtStar::best_cost() const { return impl_->best_cost(); }

std::vector<int> StRrtStar::best_path_ids() const {
  std::vector<int> ids;
  const int b = impl_->best_link_index();
  if (b < 0) return ids;
  for (int k = impl_->goal_links[static_cast<std::size_t>(b)].node; k >= 0; k = impl_->nodes[static_cast<std::size_t>(k)].parent) {
    ids.push_back(k);
  }
  std::reverse(ids.begin(), ids.end());
  return ids;
}

std::vector<PathNode> StRrtStar::best_path() const {
  std::vector<PathNode> path;
  const int b = impl_->best_link_index();
  if (b < 0) return path;
  for (int id : best_path_ids()) {
    const StNode& n = impl_->nodes[static_cast<std::size_t>(id)];
    path.push_back({n.p, n.t_s});
  }
  const GoalLink& g = impl_->goal_links[static_cast<std::size_t>(b)];
  path.push_back({g.p, g.t_goal_s});
  return path;
}

double StRrtStar::best_goal_time_s() const {
  const int b = impl_->best_link_index();
  return b < 0 ? std::nan("") : impl_->goal_links[static_cast<std::size_t>(b)].t_goal_s;
}

const std::vector<StNode>& StRrtStar::nodes() const { return impl_->nodes; }
int StRrtStar::num_nodes() const { return static_cast<int>(impl_->nodes.size()); }
const StRrtProblem& StRrtStar::problem() const { return impl_->prob; }
const StRrtOptions& StRrtStar::options() const { return impl_->opt; }
std::int64_t StRrtStar::total_samples() const { return impl_->total_samples; }

double StRrtStar::heuristic(const Vec3& a, const Vec3& b) const {
  return (b - a).norm() * (1.0 + impl_->opt.time_weight_mps / impl_->opt.tree_speed_mps);
}
bool StRrtStar::kinematically_admissible(const Vec3& a, double ta_s, const Vec3& b, double tb_s) const {
  return impl_->kinematic(a, ta_s, b, tb_s);
}
bool StRrtStar::spheres_connect(double d_m, double ra_m, double rb_m) const {
  return impl_->overlap(d_m, ra_m, rb_m);
}
double StRrtStar::neighbour_radius(double r_new_m, double t_s) const { return impl_->search_radius(r_new_m, t_s); }

}  // namespace spot
