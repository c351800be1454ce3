// VoxelRay (the traversal insert_scan and first_blocking use) against a brute-force reference:
// every voxel whose open cube the segment crosses must be visited, and only voxels whose closed
// cube the segment touches may be visited.
#include <gtest/gtest.h>

#include <algorithm>
#include <array>
#include <cmath>
#include <cstdlib>
#include <set>
#include <vector>

#include "core/common/rng.hpp"
#include "core/map/voxel_ray.hpp"

namespace revisit::map {
namespace {

using Key = std::array<std::int32_t, 3>;

std::vector<Key> traverse(const double a[3], const double b[3]) {
  VoxelRay ray(a, b);
  std::vector<Key> out;
  out.push_back({ray.key()[0], ray.key()[1], ray.key()[2]});
  while (ray.remaining() > 0) {
    ray.step();
    out.push_back({ray.key()[0], ray.key()[1], ray.key()[2]});
  }
  return out;
}

// Does segment a->b (t in [0,1]) meet the cube [k, k+1]^3, open (interior) or closed?
bool meets(const double a[3], const double b[3], const Key& k, bool open) {
  long double lo = 0.0L;
  long double hi = 1.0L;
  for (int i = 0; i < 3; ++i) {
    const long double ai = a[i];
    const long double d = static_cast<long double>(b[i]) - ai;
    const long double c0 = k[i];
    const long double c1 = c0 + 1.0L;
    if (d == 0.0L) {
      if (open ? !(ai > c0 && ai < c1) : !(ai >= c0 && ai <= c1)) return false;
      continue;
    }
    long double t0 = (c0 - ai) / d;
    long double t1 = (c1 - ai) / d;
    if (t0 > t1) std::swap(t0, t1);
    lo = std::max(lo, t0);
    hi = std::min(hi, t1);
  }
  return open ? lo < hi : lo <= hi;
}

struct Reference {
  std::set<Key> interior;
  std::set<Key> closed;
};

Reference brute_force(const double a[3], const double b[3]) {
  Reference r;
  Key lo;
  Key hi;
  for (int i = 0; i < 3; ++i) {
    lo[i] = static_cast<std::int32_t>(std::floor(std::min(a[i], b[i]))) - 1;
    hi[i] = static_cast<std::int32_t>(std::floor(std::max(a[i], b[i]))) + 1;
  }
  for (std::int32_t x = lo[0]; x <= hi[0]; ++x)
    for (std::int32_t y = lo[1]; y <= hi[1]; ++y)
      for (std::int32_t z = lo[2]; z <= hi[2]; ++z) {
        const Key k{x, y, z};
        if (meets(a, b, k, true)) r.interior.insert(k);
        if (meets(a, b, k, false)) r.closed.insert(k);
      }
  return r;
}

Key floor_key(const double p[3]) {
  return {static_cast<std::int32_t>(std::floor(p[0])), static_cast<std::int32_t>(std::floor(p[1])),
          static_cast<std::int32_t>(std::floor(p[2]))};
}

// Path properties every traversal has: from floor(a) to floor(b), face-connected, no repeats,
// every voxel crossed through its interior is on it and nothing outside the closed cubes.
void expect_exact_traversal(const double a[3], const double b[3]) {
  const std::vector<Key> path = traverse(a, b);
  const Reference ref = brute_force(a, b);
  ASSERT_FALSE(path.empty());
  EXPECT_EQ(path.front(), floor_key(a));
  EXPECT_EQ(path.back(), floor_key(b));
  for (std::size_t i = 1; i < path.size(); ++i) {
    int moved = 0;
    for (int d = 0; d < 3; ++d) moved += std::abs(path[i][d] - path[i - 1][d]);
    EXPECT_EQ(moved, 1) << "step " << i << " is not to a face neighbour";
  }
  const std::set<Key> visited(path.begin(), path.end());
  EXPECT_EQ(visited.size(), path.size()) << "a voxel was visited twice";
  for (const Key& k : ref.interior) {
    EXPECT_TRUE(visited.count(k)) << "missed crossed voxel " << k[0] << "," << k[1] << "," << k[2];
  }
  for (const Key& k : visited) {
    EXPECT_TRUE(ref.closed.count(k))
        << "visited untouched voxel " << k[0] << "," << k[1] << "," << k[2];
  }
}

void random_point(Rng& rng, double centre, double half, double p[3]) {
  for (int i = 0; i < 3; ++i) {
    p[i] = centre + static_cast<double>(rng.uniform(-1.0f, 1.0f)) * half;
  }
}

TEST(VoxelRay, RandomSegmentsVisitExactlyTheCrossedVoxels) {
  Rng rng(11);
  for (int n = 0; n < 400; ++n) {
    double a[3];
    double b[3];
    random_point(rng, 0.0, 12.0, a);
    random_point(rng, 0.0, 12.0, b);
    const Reference ref = brute_force(a, b);
    // A generic segment touches no edge or corner: both reference sets agree.
    ASSERT_EQ(ref.interior, ref.closed);
    const std::vector<Key> path = traverse(a, b);
    EXPECT_EQ(std::set<Key>(path.begin(), path.end()), ref.interior);
    expect_exact_traversal(a, b);
  }
}

TEST(VoxelRay, NegativeCoordinatesUseFloorNotTruncation) {
  const double a[3] = {-0.5, -0.25, -2.75};
  const double b[3] = {-3.2, 0.6, -0.1};
  const std::vector<Key> path = traverse(a, b);
  EXPECT_EQ(path.front(), (Key{-1, -1, -3}));
  EXPECT_EQ(path.back(), (Key{-4, 0, -1}));
  expect_exact_traversal(a, b);
  Rng rng(12);
  for (int n = 0; n < 200; ++n) {
    double p[3];
    double q[3];
    random_point(rng, -20.0, 6.0, p);
    random_point(rng, -20.0, 6.0, q);
    expect_exact_traversal(p, q);
  }
}

TEST(VoxelRay, HugeCoordinatesNearTheExtentLimit) {
  Rng rng(13);
  const double lim = static_cast<double>((1 << 20) - 1);
  for (int n = 0; n < 200; ++n) {
    double p[3];
    double q[3];
    const double centre = (n % 2 == 0 ? 1.0 : -1.0) * (lim - 8.0);
    random_point(rng, centre, 7.5, p);
    random_point(rng, centre, 7.5, q);
    expect_exact_traversal(p, q);
  }
  const double a[3] = {lim + 0.9, -lim + 0.1, 3.5};
  const double b[3] = {lim - 4.2, -lim + 3.3, 1.5};
  expect_exact_traversal(a, b);
}

TEST(VoxelRay, AxisAlignedRayVisitsOneLine) {
  for (int axis = 0; axis < 3; ++axis) {
    for (double dir : {1.0, -1.0}) {
      double a[3] = {2.5, -3.5, 7.5};
      double b[3] = {2.5, -3.5, 7.5};
      b[axis] += dir * 6.0;
      const std::vector<Key> path = traverse(a, b);
      ASSERT_EQ(path.size(), 7u);
      for (std::size_t i = 0; i < path.size(); ++i) {
        Key expect = floor_key(a);
        expect[axis] += static_cast<std::int32_t>(dir) * static_cast<std::int32_t>(i);
        EXPECT_EQ(path[i], expect);
      }
    }
  }
}

TEST(VoxelRay, RayLyingOnAVoxelFaceStaysInTheUpperVoxel) {
  // y = 1 exactly belongs to voxel 1 ([1, 2)), z = -2 to voxel -2.
  const double a[3] = {0.5, 1.0, -2.0};
  const double b[3] = {4.5, 1.0, -2.0};
  const std::vector<Key> path = traverse(a, b);
  ASSERT_EQ(path.size(), 5u);
  for (std::int32_t i = 0; i < 5; ++i)
    EXPECT_EQ(path[static_cast<std::size_t>(i)], (Key{i, 1, -2}));
  expect_exact_traversal(a, b);
}

TEST(VoxelRay, RaysThroughEdgesAndCorners) {
  const double cases[][6] = {
      {0.5, 0.5, 0.5, 3.5, 3.5, 0.5},       // through xy edges
      {0.5, 0.5, 0.5, 4.5, 4.5, 4.5},       // through corners
      {3.5, 0.5, 0.5, 0.5, 3.5, 0.5},       // mixed directions, edges
      {-0.5, -0.5, -0.5, -4.5, 3.5, -4.5},  // negative, corners
      {0.0, 0.0, 0.0, 3.0, 3.0, 3.0},       // starts and ends on corners
      {1.0, 2.0, 0.5, 5.0, 2.0, 0.5},       // along a face from an edge
      {0.25, 0.5, 0.75, 2.25, 2.5, 2.75},   // corner-to-corner offsets
  };
  for (const auto& c : cases) {
    const double a[3] = {c[0], c[1], c[2]};
    const double b[3] = {c[3], c[4], c[5]};
    SCOPED_TRACE(::testing::Message() << a[0] << "," << a[1] << "," << a[2] << " -> " << b[0] << ","
                                      << b[1] << "," << b[2]);
    expect_exact_traversal(a, b);
  }
}

TEST(VoxelRay, SegmentInsideOneVoxelHasNoSteps) {
  const double a[3] = {1.1, 2.2, 3.3};
  const double b[3] = {1.9, 2.8, 3.05};
  VoxelRay ray(a, b);
  EXPECT_EQ(ray.remaining(), 0u);
  EXPECT_EQ((Key{ray.key()[0], ray.key()[1], ray.key()[2]}), (Key{1, 2, 3}));
}

TEST(VoxelRay, StepCountIsTheManhattanDistanceOfTheEndKeys) {
  Rng rng(14);
  for (int n = 0; n < 100; ++n) {
    double a[3];
    double b[3];
    random_point(rng, 3.0, 30.0, a);
    random_point(rng, 3.0, 30.0, b);
    const Key ka = floor_key(a);
    const Key kb = floor_key(b);
    const std::uint32_t manhattan = static_cast<std::uint32_t>(
        std::abs(ka[0] - kb[0]) + std::abs(ka[1] - kb[1]) + std::abs(ka[2] - kb[2]));
    EXPECT_EQ(VoxelRay(a, b).remaining(), manhattan);
  }
}

}  // namespace
}  // namespace revisit::map
