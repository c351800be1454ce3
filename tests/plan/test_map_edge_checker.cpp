#include <gtest/gtest.h>

#include <vector>

#include "core/common/rng.hpp"
#include "core/plan/map_edge_checker.hpp"
#include "tests/plan/dense_voxel_map.hpp"

namespace revisit::plan {
namespace {

using map::VoxelState;
using test::DenseVoxelMap;

constexpr float kRes = 0.1f;

DenseVoxelMap open_map() { return DenseVoxelMap(kRes, {0, 0, 0}, {40, 40, 20}); }

MapCheckerConfig sphere_config(float r = 0.25f) {
  MapCheckerConfig c;
  c.body.shape = BodyConfig::Shape::kSphere;
  c.body.radius_m = r;
  c.bounds = {{0.3f, 0.3f, 0.3f}, {3.7f, 3.7f, 1.7f}};
  return c;
}

TEST(MapEdgeChecker, EdgeThroughFreeSpaceIsFree) {
  DenseVoxelMap m = open_map();
  MapEdgeChecker checker;
  ASSERT_EQ(checker.init(sphere_config(), &m), Status::kOk);
  EXPECT_TRUE(checker.edge_free({0.5f, 0.5f, 1.0f}, {3.5f, 3.0f, 1.2f}));
}

TEST(MapEdgeChecker, OccupiedVoxelOnTheSegmentBlocks) {
  DenseVoxelMap m = open_map();
  m.set({20, 20, 10}, VoxelState::kOccupied);
  MapEdgeChecker checker;
  ASSERT_EQ(checker.init(sphere_config(), &m), Status::kOk);
  EXPECT_FALSE(checker.edge_free({1.0f, 2.05f, 1.05f}, {3.0f, 2.05f, 1.05f}));
}

TEST(MapEdgeChecker, OccupiedVoxelJustWithinTheRadiusBlocks) {
  DenseVoxelMap m = open_map();
  m.set({20, 20, 10}, VoxelState::kOccupied);  // spans y in [2.0, 2.1)
  MapEdgeChecker checker;
  ASSERT_EQ(checker.init(sphere_config(0.25f), &m), Status::kOk);
  // The body's edge passes 0.24 m from the voxel face, then 0.26 m.
  EXPECT_FALSE(checker.edge_free({1.0f, 2.34f, 1.05f}, {3.0f, 2.34f, 1.05f}));
  EXPECT_TRUE(checker.edge_free({1.0f, 2.36f, 1.05f}, {3.0f, 2.36f, 1.05f}));
}

TEST(MapEdgeChecker, UnknownBlocksUnlessConfiguredTraversable) {
  DenseVoxelMap m = open_map();
  m.fill_box({1.9f, 0.0f, 0.0f}, {2.1f, 4.0f, 2.0f}, VoxelState::kUnknown);
  MapEdgeChecker checker;
  MapCheckerConfig c = sphere_config();
  ASSERT_EQ(checker.init(c, &m), Status::kOk);
  EXPECT_FALSE(checker.edge_free({1.0f, 2.0f, 1.0f}, {3.0f, 2.0f, 1.0f}));
  c.unknown_traversable = true;
  ASSERT_EQ(checker.init(c, &m), Status::kOk);
  EXPECT_TRUE(checker.edge_free({1.0f, 2.0f, 1.0f}, {3.0f, 2.0f, 1.0f}));
}

TEST(MapEdgeChecker, EndPointOutsideBoundsIsBlocked) {
  DenseVoxelMap m = open_map();
  MapEdgeChecker checker;
  ASSERT_EQ(checker.init(sphere_config(), &m), Status::kOk);
  EXPECT_FALSE(checker.edge_free({1.0f, 1.0f, 1.0f}, {1.0f, 1.0f, 1.9f}));
  EXPECT_FALSE(checker.edge_free({1.0f, 1.0f, 1.0f}, {NAN, 1.0f, 1.0f}));
  EXPECT_EQ(checker.stats().edges_out_of_bounds, 2u);
}

TEST(MapEdgeChecker, InitRefusesBadBodyAndNullMap) {
  DenseVoxelMap m = open_map();
  MapEdgeChecker checker;
  MapCheckerConfig c = sphere_config();
  EXPECT_EQ(checker.init(c, nullptr), Status::kInvalidArgument);
  c.body.radius_m = -1.0f;
  EXPECT_EQ(checker.init(c, &m), Status::kInvalidArgument);
}

TEST(MapEdgeChecker, TooManyVoxelsPerEdgeBlocksAndCounts) {
  DenseVoxelMap m = open_map();
  MapEdgeChecker checker;
  MapCheckerConfig c = sphere_config();
  c.max_voxels_per_edge = 100;
  ASSERT_EQ(checker.init(c, &m), Status::kOk);
  EXPECT_FALSE(checker.edge_free({0.5f, 0.5f, 1.0f}, {3.5f, 3.0f, 1.2f}));
  EXPECT_EQ(checker.stats().edges_too_big, 1u);
}

// Random clutter; every random edge is compared with the brute-force reference both ways:
// a real collision (body as configured) must be reported, and an edge that stays clear even
// with the body grown by the margin plus the sampling error must be reported free.
class CheckerVsBruteForce : public ::testing::TestWithParam<BodyConfig::Shape> {};

TEST_P(CheckerVsBruteForce, AgreesOnRandomEdgesInClutter) {
  DenseVoxelMap m = open_map();
  Rng rng(1234);
  for (int i = 0; i < 150; ++i) {
    m.set({static_cast<std::int32_t>(rng.below(40)), static_cast<std::int32_t>(rng.below(40)),
           static_cast<std::int32_t>(rng.below(20))},
          VoxelState::kOccupied);
  }
  const auto blocked = m.keys_in(VoxelState::kOccupied);
  MapCheckerConfig c = sphere_config(0.2f);
  c.body.shape = GetParam();
  c.body.half_extents_m = {0.2f, 0.15f, 0.1f};
  c.body.half_height_m = 0.12f;
  MapEdgeChecker checker;
  ASSERT_EQ(checker.init(c, &m), Status::kOk);
  const double step = 0.002;
  const double slack = checker.margin_m() + step;
  int free_count = 0, hit_count = 0;
  for (int e = 0; e < 4000; ++e) {
    const Vec3f a{rng.uniform(0.5f, 3.5f), rng.uniform(0.5f, 3.5f), rng.uniform(0.5f, 1.5f)};
    const Vec3f b{a.x + rng.uniform(-0.5f, 0.5f), a.y + rng.uniform(-0.5f, 0.5f),
                  a.z + rng.uniform(-0.3f, 0.3f)};
    if (!c.bounds.contains(b)) continue;
    const bool free = checker.edge_free(a, b);
    free_count += free;
    hit_count += !free;
    if (test::brute_force_edge_hits(c.body, 0.0, blocked, kRes, a, b, step)) {
      EXPECT_FALSE(free) << "missed collision, edge " << e;
    }
    if (!test::brute_force_edge_hits(c.body, slack, blocked, kRes, a, b, step)) {
      EXPECT_TRUE(free) << "spurious collision, edge " << e;
    }
  }
  EXPECT_GT(free_count, 50);
  EXPECT_GT(hit_count, 50);
  // The narrow phase ran (the box and the cylinder settle nearly every voxel without GJK).
  EXPECT_GT(checker.stats().gjk_calls + checker.stats().voxels_exact, 0u);
}

INSTANTIATE_TEST_SUITE_P(Bodies, CheckerVsBruteForce,
                         ::testing::Values(BodyConfig::Shape::kSphere, BodyConfig::Shape::kBox,
                                           BodyConfig::Shape::kCylinder));

}  // namespace
}  // namespace revisit::plan
