// MapEdgeChecker's column grid (set_column_memory + hold_map): the same verdicts as reading the
// map's blocks voxel by voxel, which test_checker_block_source.cpp checks against state().
#include <gtest/gtest.h>

#include <vector>

#include "core/common/rng.hpp"
#include "core/plan/map_edge_checker.hpp"
#include "tests/map/map_test_util.hpp"
#include "tests/plan/checker_test_room.hpp"
#include "tests/support/alloc_counter.hpp"

namespace revisit::plan {
namespace {

using test::cylinder_config;
using test::fill_random;
using test::MapBlocks;

struct Room {
  Room() : owned(map::test::small_config()), blocks(&owned.map) {
    Rng rng(91);
    fill_random(owned.map, rng);
  }
  map::test::OwnedMap owned;
  MapBlocks blocks;
};

std::vector<std::uint64_t> columns_for(const MapCheckerConfig& c) {
  return std::vector<std::uint64_t>(
      MapEdgeChecker::column_words(c.bounds, c.body, c.margin_m, 0.1f));
}

class CheckerColumns : public ::testing::TestWithParam<bool> {};

TEST_P(CheckerColumns, HeldColumnsGiveTheSameVerdictsAsBlockReads) {
  Room room;
  const MapCheckerConfig c = cylinder_config(GetParam());
  MapEdgeChecker by_block, by_column;
  ASSERT_EQ(by_block.init(c, &room.owned.map), Status::kOk);
  ASSERT_EQ(by_column.init(c, &room.owned.map), Status::kOk);
  by_block.set_block_source(&room.blocks);
  by_column.set_block_source(&room.blocks);
  std::vector<std::uint64_t> words = columns_for(c);
  ASSERT_GT(words.size(), 0u);
  by_column.set_column_memory(words.data(), words.size());
  by_column.hold_map();
  ASSERT_TRUE(by_column.columns_ready());
  by_column.reset_stats();  // the checks' counts only, not the fill's block look-ups
  Rng rng(5);
  int blocked_count = 0;
  for (int e = 0; e < 3000; ++e) {
    // End points anywhere in the bounds, right up to their faces.
    const Vec3f a{rng.uniform(-3.0f, 3.0f), rng.uniform(-3.0f, 3.0f), rng.uniform(0.2f, 2.3f)};
    const Vec3f b{rng.uniform(-3.0f, 3.0f), rng.uniform(-3.0f, 3.0f), rng.uniform(0.2f, 2.3f)};
    const bool expected = by_block.edge_free(a, b);
    ASSERT_EQ(by_column.edge_free(a, b), expected) << "edge " << e;
    blocked_count += !expected;
  }
  EXPECT_GT(blocked_count, 100);
  EXPECT_LT(blocked_count, 2900);
  // Same voxels in the same order: the same counts, down to the narrow phase.
  EXPECT_EQ(by_column.stats().voxels_visited, by_block.stats().voxels_visited);
  EXPECT_EQ(by_column.stats().voxels_exact, by_block.stats().voxels_exact);
  EXPECT_EQ(by_column.stats().gjk_calls, by_block.stats().gjk_calls);
  EXPECT_LT(by_column.stats().block_lookups, by_block.stats().block_lookups / 4);
}

INSTANTIATE_TEST_SUITE_P(UnknownBlockedOrTraversable, CheckerColumns, ::testing::Bool());

TEST(CheckerColumns, ReleasedOrSwappedMapReadsTheBlocksAgain) {
  Room room;
  const MapCheckerConfig c = cylinder_config(false);
  MapEdgeChecker checker;
  ASSERT_EQ(checker.init(c, &room.owned.map), Status::kOk);
  std::vector<std::uint64_t> words = columns_for(c);
  checker.set_column_memory(words.data(), words.size());
  EXPECT_FALSE(checker.columns_ready());  // nothing held yet
  checker.hold_map();
  EXPECT_TRUE(checker.columns_ready());
  checker.release_map();
  EXPECT_FALSE(checker.columns_ready());
  checker.hold_map();
  ASSERT_EQ(checker.set_map(&room.owned.map), Status::kOk);
  EXPECT_FALSE(checker.columns_ready());
}

TEST(CheckerColumns, TooFewWordsKeepTheBlockReads) {
  Room room;
  const MapCheckerConfig c = cylinder_config(false);
  MapEdgeChecker checker, plain;
  ASSERT_EQ(checker.init(c, &room.owned.map), Status::kOk);
  ASSERT_EQ(plain.init(c, &room.owned.map), Status::kOk);
  std::vector<std::uint64_t> words = columns_for(c);
  checker.set_column_memory(words.data(), words.size() - 1);
  checker.hold_map();
  EXPECT_FALSE(checker.columns_ready());
  const Vec3f a{-1.0f, -1.0f, 1.0f}, b{1.5f, 1.2f, 1.1f};
  EXPECT_EQ(checker.edge_free(a, b), plain.edge_free(a, b));
}

TEST(CheckerColumns, BoundsTallerThanSixtyFourVoxelsGetNoGrid) {
  MapCheckerConfig c = cylinder_config(false);
  c.bounds.max.z = 7.0f;  // 0.2 .. 7 m plus the body's reach: over 64 voxels of 0.1 m
  EXPECT_EQ(MapEdgeChecker::column_words(c.bounds, c.body, c.margin_m, 0.1f), 0u);
  EXPECT_GT(MapEdgeChecker::column_words(c.bounds, c.body, c.margin_m, 0.2f), 0u);
}

TEST(CheckerColumns, HoldAndChecksNeverAllocate) {
  Room room;
  const MapCheckerConfig c = cylinder_config(false);
  MapEdgeChecker checker;
  ASSERT_EQ(checker.init(c, &room.owned.map), Status::kOk);
  checker.set_block_source(&room.blocks);
  std::vector<std::uint64_t> words = columns_for(c);
  checker.set_column_memory(words.data(), words.size());
  revisit::test::AllocationScope scope;
  checker.hold_map();
  for (int i = 0; i < 20; ++i) {
    checker.edge_free({-2.0f + 0.2f * i, -1.0f, 1.0f}, {1.0f, 2.0f - 0.1f * i, 1.2f});
  }
  checker.release_map();
  EXPECT_EQ(scope.count(), 0u);
}

}  // namespace
}  // namespace revisit::plan
