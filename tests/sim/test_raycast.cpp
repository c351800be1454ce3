#include <gtest/gtest.h>

#include <cmath>

#include "core/common/rng.hpp"
#include "ports/linux/sim/raycast.hpp"

namespace revisit::sim {
namespace {

World random_world(Rng& rng, int boxes) {
  World w;
  for (int i = 0; i < boxes; ++i) {
    WorldBox b;
    b.name = "b" + std::to_string(i);
    const Eigen::Vector3d c(rng.uniform(-4, 4), rng.uniform(-4, 4), rng.uniform(-4, 4));
    const Eigen::Vector3d h(rng.uniform(0.05f, 1.5f), rng.uniform(0.05f, 1.5f),
                            rng.uniform(0.05f, 1.5f));
    b.min = c - h;
    b.max = c + h;
    w.boxes.push_back(b);
  }
  w.reset_presence();
  return w;
}

// Reference: march along the ray in small steps to the first point inside a box, then bisect
// between the last outside and first inside step. Plain doubles, no slab arithmetic.
bool inside_any(const World& w, const double p[3]) {
  for (const WorldBox& b : w.boxes) {
    bool in = true;
    for (int a = 0; a < 3; ++a) in = in && p[a] >= b.min[a] && p[a] <= b.max[a];
    if (in) return true;
  }
  return false;
}

double march(const World& w, const Eigen::Vector3d& o, const Eigen::Vector3d& d, double t_max,
             double step) {
  const auto at = [&](double t, double p[3]) {
    for (int a = 0; a < 3; ++a) p[a] = o[a] + t * d[a];
  };
  double p[3];
  double outside = 0.0;
  for (double t = 0.0; t <= t_max; t += step) {
    at(t, p);
    if (!inside_any(w, p)) {
      outside = t;
      continue;
    }
    if (t == 0.0) return 0.0;
    double inside = t;
    for (int i = 0; i < 40; ++i) {
      const double mid = 0.5 * (outside + inside);
      at(mid, p);
      (inside_any(w, p) ? inside : outside) = mid;
    }
    return inside;
  }
  return -1.0;
}

TEST(RayCast, MatchesFineRayMarching) {
  Rng rng(3);
  constexpr double kStep = 2e-3;
  int hits = 0;
  for (int trial = 0; trial < 600; ++trial) {
    World w = random_world(rng, 12);
    const Eigen::Vector3d o(rng.uniform(-6, 6), rng.uniform(-6, 6), rng.uniform(-6, 6));
    if (w.occupied(o)) continue;
    const Eigen::Vector3d d =
        Eigen::Vector3d(rng.uniform(-1, 1), rng.uniform(-1, 1), rng.uniform(-1, 1)).normalized();
    const RayHit exact = cast_ray(w, o, d, 12.0);
    const double ref = march(w, o, d, 12.0, kStep);
    if (ref >= 0.0) {
      ASSERT_TRUE(exact.hit) << trial;
      EXPECT_NEAR(exact.t, ref, 1e-9) << trial;
      ++hits;
    } else if (exact.hit) {
      // The march may step over a corner the ray only grazes: the chord must then be shorter
      // than a step (the box is convex, so a point one step past the entry lies outside it).
      const WorldBox& b = w.boxes[exact.box];
      const Eigen::Vector3d p = o + (exact.t + kStep) * d;
      EXPECT_FALSE((p.array() >= b.min.array()).all() && (p.array() <= b.max.array()).all())
          << trial << " " << b.name;
    }
  }
  EXPECT_GT(hits, 50);  // the comparison was actually exercised
}

TEST(RayCast, AxisParallelRaysUseNoInfinities) {
  World w;
  w.boxes.push_back(WorldBox{"b", {1, -1, -1}, {2, 1, 1}, false, 1.0, 1});
  w.reset_presence();
  const RayHit h = cast_ray(w, {0, 0, 0}, {1, 0, 0}, 10.0);
  ASSERT_TRUE(h.hit);
  EXPECT_DOUBLE_EQ(h.t, 1.0);
  EXPECT_FALSE(cast_ray(w, {0, 2, 0}, {1, 0, 0}, 10.0).hit);  // parallel, outside the slab
  // Origin exactly on the slab boundary plane with zero direction component.
  const RayHit edge = cast_ray(w, {0, 1, 0}, {1, 0, 0}, 10.0);
  ASSERT_TRUE(edge.hit);
  EXPECT_DOUBLE_EQ(edge.t, 1.0);
}

TEST(RayCast, OriginInsideABoxHitsAtZero) {
  World w;
  w.boxes.push_back(WorldBox{"b", {-1, -1, -1}, {1, 1, 1}, false, 1.0, 1});
  w.reset_presence();
  const RayHit h = cast_ray(w, {0, 0, 0}, {0, 0, 1}, 5.0);
  ASSERT_TRUE(h.hit);
  EXPECT_EQ(h.t, 0.0);
}

TEST(RayCast, BoxesBeyondMaxRangeAreMissed) {
  World w;
  w.boxes.push_back(WorldBox{"b", {5, -1, -1}, {6, 1, 1}, false, 1.0, 1});
  w.reset_presence();
  EXPECT_FALSE(cast_ray(w, {0, 0, 0}, {1, 0, 0}, 4.99).hit);
  EXPECT_TRUE(cast_ray(w, {0, 0, 0}, {1, 0, 0}, 5.0).hit);
}

TEST(RayCast, NearestOfOverlappingBoxesWinsAndAbsentBoxesAreIgnored) {
  World w;
  w.boxes.push_back(WorldBox{"far", {3, -1, -1}, {4, 1, 1}, false, 1.0, 1});
  w.boxes.push_back(WorldBox{"near", {2, -1, -1}, {3.5, 1, 1}, true, 0.5, 2});
  w.reset_presence();
  RayHit h = cast_ray(w, {0, 0, 0}, {1, 0, 0}, 10.0);
  EXPECT_EQ(h.box, 1);
  EXPECT_DOUBLE_EQ(h.t, 2.0);
  w.present[1] = 0;
  h = cast_ray(w, {0, 0, 0}, {1, 0, 0}, 10.0);
  EXPECT_EQ(h.box, 0);
  EXPECT_DOUBLE_EQ(h.t, 3.0);
}

}  // namespace
}  // namespace revisit::sim
