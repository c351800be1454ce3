#include <gtest/gtest.h>

#include <vector>

#include "core/common/rng.hpp"
#include "core/map/block_source.hpp"
#include "core/plan/map_edge_checker.hpp"
#include "tests/map/map_test_util.hpp"

namespace revisit::plan {
namespace {

// The dynamic map's blocks, as the explorer's DynamicMapSource hands them out.
class MapBlocks final : public map::BlockSource {
 public:
  explicit MapBlocks(const map::DynamicMap* m) : map_(m) {}
  const map::Voxel* block(const map::VoxelKey& b) const override {
    const map::VoxelKey origin = map::block_origin(b);
    return map::DynamicMap::in_extent(origin) ? map_->find_voxel(origin) : nullptr;
  }

 private:
  const map::DynamicMap* map_;
};

// Scans of a 6 x 6 x 2.5 m room around the origin (negative coordinates, many block
// boundaries) with some clutter, from random poses: free, occupied and unknown voxels side by
// side.
void fill_random(map::DynamicMap& m, Rng& rng) {
  for (int s = 0; s < 12; ++s) {
    const Eigen::Vector3f o(rng.uniform(-1.0f, 1.0f), rng.uniform(-1.0f, 1.0f),
                            rng.uniform(0.5f, 1.5f));
    std::vector<Eigen::Vector3f> pts;
    for (int i = 0; i < 1500; ++i) {
      Eigen::Vector3f p(rng.uniform(-3.0f, 3.0f), rng.uniform(-3.0f, 3.0f),
                        rng.uniform(0.0f, 2.5f));
      const std::uint32_t face = rng.below(i % 25 == 0 ? 7u : 6u);  // 6: clutter inside
      if (face < 2) p.x() = face == 0 ? -3.0f : 3.0f;
      if (face == 2 || face == 3) p.y() = face == 2 ? -3.0f : 3.0f;
      if (face == 4 || face == 5) p.z() = face == 4 ? 0.0f : 2.5f;
      pts.push_back(p);
    }
    ASSERT_EQ(m.insert_scan(o, pts.data(), pts.size(), 10.0f), Status::kOk);
  }
}

MapCheckerConfig cylinder_config(bool unknown_traversable) {
  MapCheckerConfig c;
  c.body.shape = BodyConfig::Shape::kCylinder;
  c.body.radius_m = 0.2f;
  c.body.half_height_m = 0.15f;
  c.bounds = {{-3.0f, -3.0f, 0.2f}, {3.0f, 3.0f, 2.3f}};
  c.unknown_traversable = unknown_traversable;
  return c;
}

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
