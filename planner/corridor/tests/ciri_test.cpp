// CIRI polytopes: seed containment, the exact clearance guarantee, failure statuses.
#include <gtest/gtest.h>

#include <algorithm>
#include <cstdio>
#include <numeric>
#include <string>
#include <cstring>

#include <Eigen/Eigenvalues>
#include <Eigen/Geometry>

#include "spot/corridor/ciri.hpp"
#include "spot/corridor/ellipsoid.hpp"
#include "test_util.hpp"

namespace spot {
namespace {

// FNV-1a over the bytes of doubles, as 16 hex digits (the recorded hashes of the tests below).
struct Fnv1a {
  std::uint64_t h = 1469598103934665603ull;
  void add(double v) {
    unsigned char bytes[8];
    std::memcpy(bytes, &v, 8);
    for (unsigned char c : bytes) {
      h ^= c;
      h *= 1099511628211ull;
    }
  }
  std::string hex() const {
    char text[17];
    std::snprintf(text, sizeof text, "%016llx", static_cast<unsigned long long>(h));
    return text;
  }
};

double SegmentDistance(const Vec3& a, const Vec3& b, const Vec3& p) {
  const Vec3 ab = b - a;
  const double s = ab.squaredNorm() > 0 ? std::clamp((p - a).dot(ab) / ab.squaredNorm(), 0.0, 1.0) : 0.0;
  return (a + s * ab - p).norm();
}

// A random seed segment at least `clear` from every point (nullopt-like: false when none found).
bool RandomFreeSegment(Rng& rng, const std::vector<Vec3>& pts, double clear, Vec3* a, Vec3* b) {
  for (int attempt = 0; attempt < 200; ++attempt) {
    *a = Vec3{rng.uniform(-3, 3), rng.uniform(-3, 3), rng.uniform(-1, 1)};
    const double length = rng.uniform(0.0, 2.5);
    *b = *a + length * test::RandomUnit(rng);
    bool ok = true;
    for (const Vec3& p : pts) ok = ok && SegmentDistance(*a, *b, p) >= clear;
    if (ok) return true;
  }
  return false;
}

TEST(Ciri, PolytopeContainsSeedAndEveryPointIsARobotRadiusOutside) {
  for (const bool codes : {false, true}) {
  SCOPED_TRACE(codes ? "SPOT's and SUPER's seed and FIRI's MVIE (WithCodesCiri)" : "the default");
  Rng rng(2024);
  const Aabb world{Vec3(-4, -4, -2), Vec3(4, 4, 2)};
  int built = 0;
  for (int trial = 0; trial < 500; ++trial) {
    const std::vector<Vec3> pts = test::RandomSphereCloud(rng, world, 8, 40);
    CorridorOptions opt;
    if (codes) opt = WithCodesCiri(opt);
    opt.robot_radius_m = rng.uniform(0.1, 0.5);
    opt.iterations = 1 + static_cast<int>(rng.uniform_int(4));
    Vec3 a, b;
    if (!RandomFreeSegment(rng, pts, opt.robot_radius_m, &a, &b)) continue;
    const PolytopeResult r = BuildPolytope(a, b, pts, SeedBox(a, b, opt), opt);
    ASSERT_EQ(r.status, CorridorStatus::kSuccess) << r.message;
    ++built;
    EXPECT_TRUE(r.polytope.contains(a, 1e-9));
    EXPECT_TRUE(r.polytope.contains(b, 1e-9));
    for (const Vec3& p : pts) ASSERT_GE(r.polytope.max_violation(p), opt.robot_radius_m - 1e-9) << "trial " << trial;
  }
  EXPECT_GT(built, 450);
  }
}

// SPOT's and SUPER's seed ellipsoid: centred on the seed, its axis along the seed of half the
// seed's length, no cross axis above the code's start f^2 / (f + r), and no obstacle point inside
// (each loop stops once none is); a seed up to 0.1 m long gets the unit ball.
TEST(Ciri, SupersSeedEllipsoidHalvesTheSeedAndHoldsNoPoint) {
  Rng rng(77);
  const Aabb world{Vec3(-4, -4, -2), Vec3(4, 4, 2)};
  int with_points_near = 0;
  for (int trial = 0; trial < 300; ++trial) {
    const std::vector<Vec3> pts = test::RandomSphereCloud(rng, world, 10, 40);
    const Vec3 a{rng.uniform(-2, 2), rng.uniform(-2, 2), rng.uniform(-1, 1)};
    const double length = trial % 10 == 0 ? rng.uniform(0.0, 0.1) : rng.uniform(0.11, 3.0);
    const Vec3 b = a + length * test::RandomUnit(rng);
    const double r = rng.uniform(0.1, 0.5);
    const Ellipsoid e = SupersSeedEllipsoid(a, b, pts, r);
    EXPECT_LT((e.center - 0.5 * (a + b)).norm(), 1e-12);
    if (!(length > 0.1)) {
      EXPECT_EQ(e.L, Mat3::Identity());
      continue;
    }
    const double f = 0.5 * length, cross = f * f / (f + r);
    const Mat3 shape = e.L * e.L.transpose();
    const Vec3 u = (b - a) / length;
    // The seed's direction is an axis of length f: shape u = f^2 u.
    EXPECT_LT((shape * u - f * f * u).norm(), 1e-9 * f * f) << "trial " << trial;
    const Eigen::SelfAdjointEigenSolver<Mat3> eig(shape);
    int at_f = 0;
    for (int k = 0; k < 3; ++k) {
      const double axis = std::sqrt(eig.eigenvalues()(k));
      if (std::abs(axis - f) < 1e-9 * f) {
        ++at_f;
        continue;
      }
      EXPECT_LE(axis, cross * (1 + 1e-12)) << "trial " << trial;
    }
    EXPECT_GE(at_f, 1);
    bool shrunk = false;
    for (const Vec3& p : pts) {
      EXPECT_GT(e.metric_distance(p), 1.0 - 1e-9) << "trial " << trial;
      shrunk |= (p - e.center).norm() < f;
    }
    with_points_near += shrunk;
  }
  EXPECT_GT(with_points_near, 30);  // the shrinking loops ran
}

// SupersSeedEllipsoid's first pass keeps only the points inside SupersSeedBox, which gives the
// same result exactly when the box holds every point whose computed metric distance (the pass's
// expression) is at most 1. Points on the boundary of seed-shaped and of random ellipsoids, at the
// extremes of their bounding boxes and in random directions, scaled by 1 - 1e-9, 1 - 1e-12, 1 and
// 1 + 1e-12 (so that the computed distance falls on either side of 1). A box 1e-9 too tight fails.
TEST(Ciri, SupersSeedBoxHoldsEveryPointTheFullTestKeeps) {
  Rng rng(4242);
  int kept = 0;
  for (int scene = 0; scene < 400; ++scene) {
    Vec3 c, axes;
    Mat3 rot;
    if (scene % 2 == 0) {  // as SupersSeedEllipsoid starts
      const Vec3 a{rng.uniform(-2, 2), rng.uniform(-2, 2), rng.uniform(-1, 1)};
      const Vec3 b = a + rng.uniform(0.12, 3.0) * test::RandomUnit(rng);
      const double r = rng.uniform(0.1, 0.5), f = 0.5 * (a - b).norm();
      c = 0.5 * (a + b);
      axes = Vec3(f, f * (f / (f + r)), f * (f / (f + r)));
      rot = Eigen::Quaterniond::FromTwoVectors(Vec3::UnitX(), b - a).toRotationMatrix();
    } else {
      c = Vec3{rng.uniform(-100, 100), rng.uniform(-100, 100), rng.uniform(-10, 10)};
      axes = Vec3{rng.uniform(0.01, 3), rng.uniform(0.01, 3), rng.uniform(0.01, 3)};
      rot = Eigen::Quaterniond(rng.normal(), rng.normal(), rng.normal(), rng.normal()).normalized().toRotationMatrix();
    }
    const Aabb box = SupersSeedBox(c, rot, axes);
    const Mat3 shape = rot * axes.cwiseAbs2().asDiagonal() * rot.transpose();
    std::vector<Vec3> dirs;
    for (int k = 0; k < 3; ++k) {
      const Vec3 ext = shape.col(k) / std::sqrt(shape(k, k));  // the boundary point extreme in axis k
      dirs.push_back(ext);
      dirs.push_back(-ext);
    }
    for (int k = 0; k < 8; ++k) {
      const Vec3 u = test::RandomUnit(rng);
      dirs.push_back(shape * u / std::sqrt(u.dot(shape * u)));
    }
    const Vec3 inv_r = axes.cwiseInverse();
    for (const Vec3& d : dirs) {
      for (double s : {1.0 - 1e-9, 1.0 - 1e-12, 1.0, 1.0 + 1e-12}) {
        const Vec3 p = c + s * d;
        if (!(inv_r.cwiseProduct(rot.transpose() * (p - c)).norm() <= 1.0)) continue;
        ++kept;
        EXPECT_TRUE(p[0] >= box.lo[0] && p[0] <= box.hi[0] && p[1] >= box.lo[1] && p[1] <= box.hi[1] &&
                    p[2] >= box.lo[2] && p[2] <= box.hi[2])
            << "scene " << scene << " scale " << s;
      }
    }
  }
  EXPECT_GT(kept, 4000);
}

// The planes of 40 random scenes (200 to 3 200 points, a cleared tube around the seed), hashed bit
// for bit: the hash was recorded with the earlier plane generation (every point sorted by its
// ellipsoid distance, then kept or dropped in that order), which the nearest-remaining-point pass
// must reproduce exactly (same planes, same order). Re-recorded on 2026-12-23, when the MVIE's
// interior point became the exact LP (mvie_detail::InteriorPoint), which moves the later rounds.
TEST(Ciri, PlanesOfRandomScenesMatchTheRecordedHashOfTheSortedPass) {
  Fnv1a hash;
  auto mix = [&](double v) { hash.add(v); };
  Rng rng(2024);
  int ok = 0;
  for (int scene = 0; scene < 40; ++scene) {
    std::vector<Vec3> pts;
    const int n = 200 + static_cast<int>(rng.uniform_int(3000));
    for (int i = 0; i < n; ++i) pts.push_back(Vec3{rng.uniform(-4, 4), rng.uniform(-4, 4), rng.uniform(-2, 2)});
    const Vec3 a{rng.uniform(-0.3, 0.3), rng.uniform(-0.3, 0.3), 0.0};
    const Vec3 b = a + Vec3{rng.uniform(-1, 1), rng.uniform(-1, 1), rng.uniform(-0.2, 0.2)};
    std::vector<Vec3> kept;
    for (const Vec3& p : pts) {
      if (SegmentDistance(a, b, p) > 0.8) kept.push_back(p);
    }
    CorridorOptions o;
    const PolytopeResult r = BuildPolytope(a, b, kept, SeedBox(a, b, o), o);
    mix(static_cast<double>(r.status));
    ok += r.status == CorridorStatus::kSuccess ? 1 : 0;
    for (int i = 0; i < r.polytope.A.size(); ++i) mix(r.polytope.A(i));
    for (int i = 0; i < r.polytope.b.size(); ++i) mix(r.polytope.b(i));
  }
  EXPECT_EQ(ok, 40);
  EXPECT_EQ(hash.hex(), "4a9590c070832a18");
}

// The plane pass of one round by the definition (every point sorted by its ellipsoid-metric
// distance, ties by index; each point not yet dropped makes its plane and drops every point whose
// robot-radius sphere lies beyond it), with the expressions of ciri.cpp.
HPolytope SortedPassPlanes(const Vec3& a, const Vec3& b, const std::vector<Vec3>& points, const Aabb& box,
                           const Ellipsoid& ell, double r) {
  HPolytope poly = HPolytope::FromAabb(box);
  std::vector<Vec3> near;
  for (const Vec3& p : points) {
    if ((p.array() > box.lo.array() - r).all() && (p.array() < box.hi.array() + r).all()) near.push_back(p);
  }
  const int n = static_cast<int>(near.size());
  std::vector<Vec3> local(n);
  std::vector<double> dist(n);
  for (int i = 0; i < n; ++i) {
    local[i] = ell.L.triangularView<Eigen::Lower>().solve(near[i] - ell.center);
    dist[i] = local[i].squaredNorm();
  }
  std::vector<int> order(n);
  std::iota(order.begin(), order.end(), 0);
  std::stable_sort(order.begin(), order.end(), [&](int i, int j) { return dist[i] < dist[j]; });
  std::vector<char> dropped(n, 0);
  for (int idx : order) {
    if (dropped[idx]) continue;
    const Vec3& p = near[idx];
    Vec3 normal = ell.L.transpose().triangularView<Eigen::Upper>().solve(local[idx]);
    const double nn = normal.norm();
    bool use_fallback = !(nn > 1e-12);
    double offset = 0.0;
    if (!use_fallback) {
      normal /= nn;
      offset = normal.dot(p) - r;
      use_fallback = normal.dot(a) > offset || normal.dot(b) > offset;
    }
    if (use_fallback) {
      const Vec3 ab = b - a;
      const double len2 = ab.squaredNorm();
      const Vec3 c = len2 <= 0.0 ? a : Vec3(a + std::clamp((p - a).dot(ab) / len2, 0.0, 1.0) * ab);
      normal = (p - c).normalized();
      offset = normal.dot(p) - r;
    }
    poly.add_halfspace(normal, offset);
    dropped[idx] = 1;
    for (int j = 0; j < n; ++j) dropped[j] = dropped[j] || normal.dot(near[j]) - offset >= r;
  }
  return poly;
}

// got's planes are want's, bit for bit: the same count, then every entry of A and b equal.
::testing::AssertionResult SamePlanes(const HPolytope& got, const HPolytope& want) {
  if (got.A.rows() != want.A.rows())
    return ::testing::AssertionFailure() << got.A.rows() << " faces, want " << want.A.rows();
  for (int i = 0; i < want.A.size(); ++i)
    if (!(got.A(i) == want.A(i))) return ::testing::AssertionFailure() << "A entry " << i << ": " << got.A(i) << " vs " << want.A(i);
  for (int i = 0; i < want.b.size(); ++i)
    if (!(got.b(i) == want.b(i))) return ::testing::AssertionFailure() << "b entry " << i << ": " << got.b(i) << " vs " << want.b(i);
  return ::testing::AssertionSuccess();
}

// BuildPolytope's plane pass visits blocks of consecutive points and decides whole blocks by their
// bounding boxes (ciri.cpp): its planes must be the definition's, bit for bit, for the last round's
// ellipsoid (the seed one with 1 round, an MVIE with 4), on scenes made like a time window's points
// (each obstacle point repeated along its short predicted track, so consecutive points are close
// and most blocks lie wholly beyond or before a plane) and on scattered points.
TEST(Ciri, BlockwisePlanePassEqualsTheSortedPassOnWindowLikeScenes) {
  Rng rng(77);
  int compared = 0;
  for (int scene = 0; scene < 60; ++scene) {
    std::vector<Vec3> pts;
    const bool scattered = scene % 5 == 4;
    const int tracks = 40 + static_cast<int>(rng.uniform_int(400));
    for (int k = 0; k < tracks; ++k) {
      const Vec3 p{rng.uniform(-4, 4), rng.uniform(-4, 4), rng.uniform(-2, 2)};
      const Vec3 v = rng.uniform(0.0, 1.5) * test::RandomUnit(rng);
      const int copies = scattered ? 1 : 5 + static_cast<int>(rng.uniform_int(20));
      for (int c = 0; c < copies; ++c) pts.push_back(p + v * (0.1 * c));
    }
    const Vec3 a{rng.uniform(-0.3, 0.3), rng.uniform(-0.3, 0.3), 0.0};
    const Vec3 b = a + Vec3{rng.uniform(-1.5, 1.5), rng.uniform(-1.5, 1.5), rng.uniform(-0.3, 0.3)};
    CorridorOptions o;
    o.robot_radius_m = rng.uniform(0.2, 0.5);
    o.box_margin_m = rng.uniform(1.0, 3.0);
    std::vector<Vec3> kept;
    for (const Vec3& p : pts) {
      if (SegmentDistance(a, b, p) > o.robot_radius_m + 0.05) kept.push_back(p);
    }
    for (int rounds : {1, 4}) {
      o.iterations = rounds;
      const Aabb box = SeedBox(a, b, o);
      const PolytopeResult r = BuildPolytope(a, b, kept, box, o);
      if (r.status != CorridorStatus::kSuccess) continue;
      const HPolytope want = SortedPassPlanes(a, b, kept, box, r.ellipsoid, o.robot_radius_m);
      ASSERT_TRUE(SamePlanes(r.polytope, want)) << "scene " << scene << " rounds " << rounds;
      ++compared;
    }
  }
  EXPECT_GE(compared, 100);
}

// The plane pass evaluates a block's ellipsoid distances only when a lower bound from the block's
// box says it could hold the nearest remaining point (ciri.cpp). Every round's planes must still be
// the definition's, bit for bit, where that bound or the tie rule could go wrong: exact distance ties
// between blocks (mirror images about the seed midpoint, which is exactly the origin, so the seed
// ellipsoid gives p and -p the same distance; exact duplicates far apart in index order), long seeds
// between close walls (elongated MVIEs, where a box's Euclidean distance says least), a == b (a
// round seed ellipsoid) and coordinates near 1e3 (a scene shifted far from the origin). Round k is
// the last round of a k-round run, so each of rounds 1 to 4 is compared with its own ellipsoid.
TEST(Ciri, LazyBlockDistancesKeepTheSortedPassOnTiesElongatedEllipsoidsAndFarScenes) {
  Rng rng(4242);
  int compared = 0, tied = 0;
  for (int scene = 0; scene < 48; ++scene) {
    const int kind = scene % 4;
    std::vector<Vec3> pts;
    Vec3 a, b;
    CorridorOptions o;
    o.robot_radius_m = rng.uniform(0.15, 0.4);
    o.box_margin_m = rng.uniform(1.0, 2.5);
    if (kind == 0) {  // mirror pairs p, -p in different blocks, either one first
      // The first half is short tracks (compact blocks, evaluated when their bound is reached),
      // the second their mirror images shuffled (wide blocks, bound 0, evaluated first), so a tie
      // is often met with the higher index already the candidate; every other scene flips half the
      // pairs, so the lower index is then in the wide blocks.
      b = rng.uniform(0.2, 1.5) * test::RandomUnit(rng);
      a = -b;
      std::vector<Vec3> half;
      const int tracks = 20 + static_cast<int>(rng.uniform_int(100));
      for (int k = 0; k < tracks; ++k) {
        const Vec3 p{rng.uniform(-4, 4), rng.uniform(-4, 4), rng.uniform(-2, 2)};
        const Vec3 v = rng.uniform(0.0, 1.0) * test::RandomUnit(rng);
        const int copies = 3 + static_cast<int>(rng.uniform_int(20));
        for (int c = 0; c < copies; ++c) {
          const Vec3 q = p + v * (0.05 * c);
          if (SegmentDistance(a, b, q) > o.robot_radius_m + 0.05) half.push_back(q);
        }
      }
      std::vector<Vec3> second;
      const bool flip = scene % 8 == 4;
      for (Vec3& p : half) {
        if (flip && rng.uniform() < 0.5) p = -p;
        second.push_back(-p);
      }
      for (std::size_t i = second.size(); i > 1; --i) std::swap(second[i - 1], second[rng.uniform_int(i)]);
      pts = half;
      pts.insert(pts.end(), second.begin(), second.end());
    } else {
      const Mat3 rot = Eigen::Quaterniond(rng.normal(), rng.normal(), rng.normal(), rng.normal()).normalized().toRotationMatrix();
      const Vec3 shift = kind == 2 ? Vec3(rng.uniform(-1500, 1500), rng.uniform(-1500, 1500), rng.uniform(200, 900))
                                   : Vec3::Zero();
      auto place = [&](const Vec3& p) { return Vec3(rot * p + shift); };
      const double half_len = kind == 1 ? rng.uniform(2.0, 4.0) : kind == 3 ? 0.0 : rng.uniform(0.0, 1.5);
      a = place(Vec3(-half_len, 0, 0));
      b = kind == 3 ? a : place(Vec3(half_len, 0, 0));
      const double wall = rng.uniform(0.6, 1.1);
      const int tracks = 40 + static_cast<int>(rng.uniform_int(300));
      std::vector<Vec3> local;
      for (int k = 0; k < tracks; ++k) {
        Vec3 p{rng.uniform(-half_len - 2, half_len + 2), rng.uniform(-3, 3), rng.uniform(-1.5, 1.5)};
        if (kind == 1 && k % 3 != 0) p.y() = (k % 2 == 0 ? wall : -wall) + rng.uniform(-0.05, 0.3) * (k % 2 == 0 ? 1 : -1);
        const Vec3 v = rng.uniform(0.0, 1.0) * test::RandomUnit(rng);
        const int copies = 3 + static_cast<int>(rng.uniform_int(20));
        for (int c = 0; c < copies; ++c) local.push_back(p + v * (0.05 * c));
      }
      for (const Vec3& p : local) {
        const Vec3 w = place(p);
        if (SegmentDistance(a, b, w) > o.robot_radius_m + 0.05) pts.push_back(w);
      }
      if (kind == 3) {  // every point again, shuffled, after the originals
        std::vector<Vec3> copy = pts;
        for (std::size_t i = copy.size(); i > 1; --i) std::swap(copy[i - 1], copy[rng.uniform_int(i)]);
        pts.insert(pts.end(), copy.begin(), copy.end());
      }
    }
    for (int rounds = 1; rounds <= 4; ++rounds) {
      o.iterations = rounds;
      const Aabb box = SeedBox(a, b, o);
      const PolytopeResult r = BuildPolytope(a, b, pts, box, o);
      if (r.status != CorridorStatus::kSuccess) continue;
      const HPolytope want = SortedPassPlanes(a, b, pts, box, r.ellipsoid, o.robot_radius_m);
      ASSERT_TRUE(SamePlanes(r.polytope, want)) << "scene " << scene << " rounds " << rounds;
      ++compared;
      if (kind == 0 && rounds == 1) {
        // The ties are real: the seed ellipsoid gives some mirror pair the same distance.
        const auto l = r.ellipsoid.L.triangularView<Eigen::Lower>();
        const double d = l.solve(pts[0] - r.ellipsoid.center).squaredNorm();
        tied += d == l.solve(-pts[0] - r.ellipsoid.center).squaredNorm() ? 1 : 0;
      }
    }
  }
  EXPECT_GE(compared, 150);
  EXPECT_EQ(tied, 12);
}

// Coordinates beyond 1e100 from the ellipsoid centre make ciri.cpp give up the distance bound
// (DistancesStayFinite) and evaluate every block up front, the former pass: its planes must equal
// the definition's too, for the seed ellipsoid of a 3e100-long seed among points spread as widely.
TEST(Ciri, EagerPassOfAGiantSceneEqualsTheSortedPass) {
  Rng rng(99);
  int compared = 0;
  for (int scene = 0; scene < 10; ++scene) {
    const double s = 1e100;
    const Vec3 a = Vec3::Zero(), b{3.0 * s, 0.0, 0.0};
    CorridorOptions o;
    o.iterations = 1;
    o.box_margin_m = s;
    std::vector<Vec3> pts;
    while (pts.size() < 300) {
      const Vec3 p{rng.uniform(-s, 4.0 * s), rng.uniform(-s, s), rng.uniform(-s, s)};
      if (SegmentDistance(a, b, p) > 0.05 * s) pts.push_back(p);
    }
    const Aabb box = SeedBox(a, b, o);
    const PolytopeResult r = BuildPolytope(a, b, pts, box, o);
    ASSERT_EQ(r.status, CorridorStatus::kSuccess) << r.message;
    const HPolytope want = SortedPassPlanes(a, b, pts, box, r.ellipsoid, o.robot_radius_m);
    ASSERT_TRUE(SamePlanes(r.polytope, want)) << "scene " << scene;
    compared += want.A.rows() > 6 ? 1 : 0;  // planes beyond the box faces
  }
  EXPECT_EQ(compared, 10);
}

// The seed-collision verdict (ciri.cpp skips the closest-point test for points outside the
// segment's own box grown by r): equal to the closest-point test over every point, on points put
// at distances within 0.1 % of r from random segments, around the ends and along the sides.
TEST(Ciri, SeedCollisionVerdictEqualsTheClosestPointTestOfEveryPoint) {
  Rng rng(5);
  int hits = 0, misses = 0;
  for (int trial = 0; trial < 3000; ++trial) {
    const Vec3 a{rng.uniform(-2, 2), rng.uniform(-2, 2), rng.uniform(-1, 1)};
    const Vec3 b = trial % 7 == 0 ? a : Vec3(a + rng.uniform(0.0, 2.0) * test::RandomUnit(rng));
    CorridorOptions o;
    o.robot_radius_m = rng.uniform(0.1, 0.6);
    const double r = o.robot_radius_m;
    const Vec3 on = a + rng.uniform(-0.2, 1.2) * (b - a);
    const std::vector<Vec3> pts{on + r * (1.0 + rng.uniform(-1e-3, 1e-3)) * test::RandomUnit(rng)};
    bool oracle = false;
    for (const Vec3& p : pts) {
      const Vec3 ab = b - a;
      const double len2 = ab.squaredNorm();
      const Vec3 c = len2 <= 0.0 ? a : Vec3(a + std::clamp((p - a).dot(ab) / len2, 0.0, 1.0) * ab);
      oracle = oracle || (c - p).squaredNorm() < r * r;
    }
    const PolytopeResult res = BuildPolytope(a, b, pts, SeedBox(a, b, o), o);
    ASSERT_EQ(res.status == CorridorStatus::kSeedInCollision, oracle) << "trial " << trial;
    (oracle ? hits : misses) += 1;
  }
  EXPECT_GT(hits, 500);
  EXPECT_GT(misses, 500);
}

TEST(Ciri, PolytopeIsLargeInOpenSpace) {
  // No obstacles: the polytope is the seed box itself.
  CorridorOptions opt;
  const Vec3 a(0, 0, 0), b(2, 0, 0);
  const PolytopeResult r = BuildPolytope(a, b, {}, SeedBox(a, b, opt), opt);
  ASSERT_EQ(r.status, CorridorStatus::kSuccess);
  EXPECT_TRUE(r.polytope.contains(Vec3(-0.99, 0.99, -0.99)));
  EXPECT_TRUE(r.polytope.contains(Vec3(2.99, -0.99, 0.99)));
  EXPECT_FALSE(r.polytope.contains(Vec3(3.01, 0, 0)));
}

TEST(Ciri, PointWithinRobotRadiusOfSeedFails) {
  CorridorOptions opt;
  const Vec3 a(0, 0, 0), b(2, 0, 0);
  const PolytopeResult r = BuildPolytope(a, b, {Vec3(1.0, 0.4, 0.0)}, SeedBox(a, b, opt), opt);
  EXPECT_EQ(r.status, CorridorStatus::kSeedInCollision);
  EXPECT_STREQ(to_string(r.status), "seed_in_collision");
}

TEST(Ciri, NonFiniteInputIsReported) {
  CorridorOptions opt;
  const Vec3 a(0, 0, 0), b(2, 0, 0);
  const double nan = std::numeric_limits<double>::quiet_NaN();
  EXPECT_EQ(BuildPolytope(a, b, {Vec3(nan, 0, 0)}, SeedBox(a, b, opt), opt).status, CorridorStatus::kInvalidInput);
  EXPECT_EQ(BuildPolytope(Vec3(nan, 0, 0), b, {}, SeedBox(a, b, opt), opt).status, CorridorStatus::kInvalidInput);
}

TEST(Ciri, ConsecutivePolytopesOfAStaticCorridorIntersect) {
  Rng rng(5);
  const Aabb world{Vec3(-4, -4, -2), Vec3(4, 4, 2)};
  for (int trial = 0; trial < 50; ++trial) {
    const std::vector<Vec3> pts = test::RandomSphereCloud(rng, world, 6, 30);
    CorridorOptions opt;
    opt.robot_radius_m = 0.2;
    std::vector<Vec3> path;
    Vec3 a, b;
    if (!RandomFreeSegment(rng, pts, 0.2, &a, &b)) continue;
    path = {a, b};
    for (int k = 0; k < 3; ++k) {
      const double step = rng.uniform(0.3, 1.5);
      Vec3 c = path.back() + step * test::RandomUnit(rng);
      bool ok = true;
      for (const Vec3& p : pts) ok = ok && SegmentDistance(path.back(), c, p) >= 0.2;
      if (ok) path.push_back(c);
    }
    const CorridorResult r = BuildCorridor(path, pts, opt);
    ASSERT_EQ(r.status, CorridorStatus::kSuccess) << r.message;
    ASSERT_EQ(r.polytopes.size() + 1, path.size());
    for (size_t k = 0; k + 1 < r.polytopes.size(); ++k) {
      HPolytope both = r.polytopes[k];
      both.A.conservativeResize(both.A.rows() + r.polytopes[k + 1].A.rows(), 3);
      both.A.bottomRows(r.polytopes[k + 1].A.rows()) = r.polytopes[k + 1].A;
      both.b.conservativeResize(both.b.size() + r.polytopes[k + 1].b.size());
      both.b.tail(r.polytopes[k + 1].b.size()) = r.polytopes[k + 1].b;
      EXPECT_TRUE(both.contains(path[k + 1], 1e-9));  // the shared node is in both
    }
  }
}

}  // namespace
}  // namespace spot
