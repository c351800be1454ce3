#include <gtest/gtest.h>

#include "core/common/rng.hpp"
#include "core/plan/map_edge_checker.hpp"
#include "tests/map/map_test_util.hpp"
#include "tests/plan/checker_test_room.hpp"

namespace revisit::plan {
namespace {

using test::cylinder_config;
using test::fill_random;
using test::MapBlocks;

class CheckerBlockSource : public ::testing::TestWithParam<bool> {};

TEST_P(CheckerBlockSource, GivesTheSameVerdictAsPerVoxelStateQueries) {
  map::test::OwnedMap owned(map::test::small_config());
  ASSERT_EQ(owned.init_status, Status::kOk);
  Rng rng(77);
  fill_random(owned.map, rng);
  MapBlocks blocks(&owned.map);
  MapEdgeChecker by_state, by_block;
  ASSERT_EQ(by_state.init(cylinder_config(GetParam()), &owned.map), Status::kOk);
  ASSERT_EQ(by_block.init(cylinder_config(GetParam()), &owned.map), Status::kOk);
  by_block.set_block_source(&blocks);
  int free_count = 0, blocked_count = 0;
  for (int e = 0; e < 3000; ++e) {
    const Vec3f a{rng.uniform(-2.8f, 2.8f), rng.uniform(-2.8f, 2.8f), rng.uniform(0.3f, 2.2f)};
    const Vec3f b{a.x + rng.uniform(-1.5f, 1.5f), a.y + rng.uniform(-1.5f, 1.5f),
                  a.z + rng.uniform(-0.5f, 0.5f)};
    const bool expected = by_state.edge_free(a, b);
    ASSERT_EQ(by_block.edge_free(a, b), expected) << "edge " << e;
    free_count += expected;
    blocked_count += !expected;
  }
  EXPECT_GT(free_count, 100);
  EXPECT_GT(blocked_count, 100);
  EXPECT_EQ(by_block.stats().voxels_visited, by_state.stats().voxels_visited);
  EXPECT_GT(by_block.stats().block_lookups, 0u);
  EXPECT_LT(by_block.stats().block_lookups * 4, by_block.stats().voxels_visited);
}

INSTANTIATE_TEST_SUITE_P(UnknownBlockedOrTraversable, CheckerBlockSource, ::testing::Bool());

TEST(CheckerBlockSource, SetMapForgetsTheBlockSource) {
  map::test::OwnedMap owned(map::test::small_config());
  ASSERT_EQ(owned.init_status, Status::kOk);
  MapBlocks blocks(&owned.map);
  MapEdgeChecker checker;
  ASSERT_EQ(checker.init(cylinder_config(false), &owned.map), Status::kOk);
  checker.set_block_source(&blocks);
  EXPECT_FALSE(checker.edge_free({0.0f, 0.0f, 1.0f}, {1.0f, 0.0f, 1.0f}));  // all unknown
  EXPECT_GT(checker.stats().block_lookups, 0u);
  ASSERT_EQ(checker.set_map(&owned.map), Status::kOk);
  checker.reset_stats();
  EXPECT_FALSE(checker.edge_free({0.0f, 0.0f, 1.0f}, {1.0f, 0.0f, 1.0f}));
  EXPECT_EQ(checker.stats().block_lookups, 0u);
}

}  // namespace
}  // namespace revisit::plan
