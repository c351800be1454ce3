// Fixed capacities: a full pool, a full index and a full scan scratch degrade by counted,
// reported loss; the map stays consistent and keeps answering queries.
#include <gtest/gtest.h>

#include <vector>

#include "core/common/rng.hpp"
#include "tests/map/map_test_util.hpp"

namespace revisit::map {
namespace {

std::vector<Eigen::Vector3f> fan(const Eigen::Vector3f& o, int n, float range) {
  std::vector<Eigen::Vector3f> pts;
  Rng rng(41);
  for (int i = 0; i < n; ++i) {
    pts.push_back(o + Eigen::Vector3f(rng.uniform(-1.0f, 1.0f), rng.uniform(-1.0f, 1.0f),
                                      rng.uniform(-1.0f, 1.0f)) *
                          range);
  }
  return pts;
}

// Every voxel of the small map equals the same voxel of the big one.
void expect_subset_of(const DynamicMap& small, const DynamicMap& big) {
  small.for_each_block([&](const VoxelKey& b, const Voxel* v) {
    const VoxelKey o = block_origin(b);
    for (std::uint32_t j = 0; j < kBlockVoxels; ++j) {
      const VoxelKey k{o.x + static_cast<std::int32_t>(j & 7),
                       o.y + static_cast<std::int32_t>((j >> 3) & 7),
                       o.z + static_cast<std::int32_t>(j >> 6)};
      const Voxel* w = big.find_voxel(k);
      ASSERT_NE(w, nullptr);
      ASSERT_EQ(log_odds(v[j]), log_odds(*w));
    }
  });
}

TEST(Capacity, FullPoolReturnsCapacityCountsDropsAndStaysConsistent) {
  MapConfig c = test::small_config();
  c.block_capacity = 3;
  test::OwnedMap small(c);
  test::OwnedMap big(test::small_config());
  const Eigen::Vector3f o(0.05f, 0.05f, 0.05f);
  const std::vector<Eigen::Vector3f> pts = fan(o, 200, 3.0f);
  EXPECT_EQ(small.map.insert_scan(o, pts.data(), pts.size(), 5.0f), Status::kCapacity);
  ASSERT_EQ(big.map.insert_scan(o, pts.data(), pts.size(), 5.0f), Status::kOk);
  const MapStats s = small.map.stats();
  EXPECT_EQ(s.blocks_used, 3u);
  EXPECT_GT(s.dropped_updates, 0u);
  EXPECT_EQ(s.scans_inserted, 1u);
  expect_subset_of(small.map, big.map);
  std::uint64_t known = 0;
  small.map.for_each_known_voxel([&](const VoxelKey&, const Voxel&) { ++known; });
  EXPECT_EQ(known, s.known_voxels);
}

TEST(Capacity, QueriesAndInsertsInsideAllocatedBlocksStillWorkWhenFull) {
  MapConfig c = test::small_config();
  c.block_capacity = 1;
  test::OwnedMap om(c);
  DynamicMap& m = om.map;
  const Eigen::Vector3f o = test::centre({1, 1, 1}, 0.1f);
  const Eigen::Vector3f far = test::centre({30, 1, 1}, 0.1f);
  EXPECT_EQ(m.insert_scan(o, &far, 1, 10.0f), Status::kCapacity);
  EXPECT_EQ(m.state({5, 1, 1}), VoxelState::kFree);      // in the one block
  EXPECT_EQ(m.state({12, 1, 1}), VoxelState::kUnknown);  // dropped
  const Eigen::Vector3f near = test::centre({6, 1, 1}, 0.1f);
  EXPECT_EQ(m.insert_scan(o, &near, 1, 10.0f), Status::kOk);
  EXPECT_EQ(m.state({6, 1, 1}), VoxelState::kOccupied);
  SegmentHit hit;
  ASSERT_EQ(m.first_blocking(o, far, false, hit), Status::kOk);
  EXPECT_TRUE(hit.found);
  EXPECT_EQ(hit.key, (VoxelKey{6, 1, 1}));
}

TEST(Capacity, ProbeLimitOfTheIndexActsLikeAFullPool) {
  MapConfig c = test::small_config();
  c.block_capacity = 64;
  c.hash_capacity = 64;
  c.max_probe = 1;
  test::OwnedMap om(c);
  test::OwnedMap big(test::small_config());
  const Eigen::Vector3f o(0.05f, 0.05f, 0.05f);
  // At most 4^3 blocks: the pool alone would hold them all.
  const std::vector<Eigen::Vector3f> pts = fan(o, 400, 1.2f);
  EXPECT_EQ(om.map.insert_scan(o, pts.data(), pts.size(), 5.0f), Status::kCapacity);
  ASSERT_EQ(big.map.insert_scan(o, pts.data(), pts.size(), 5.0f), Status::kOk);
  ASSERT_LE(big.map.stats().blocks_used, 64u);
  EXPECT_LT(om.map.stats().blocks_used, big.map.stats().blocks_used);
  EXPECT_GT(om.map.stats().dropped_updates, 0u);
  expect_subset_of(om.map, big.map);
  // Every allocated block can be found again through the index.
  om.map.for_each_block(
      [&](const VoxelKey& b, const Voxel* v) { EXPECT_EQ(om.map.find_voxel(block_origin(b)), v); });
}

TEST(Capacity, FullScanScratchFlushesEarlyAndCountsIt) {
  MapConfig c = test::small_config();
  c.scan_block_capacity = 2;
  test::OwnedMap om(c);
  const Eigen::Vector3f o = test::centre({1, 1, 1}, 0.1f);
  const Eigen::Vector3f p = test::centre({40, 1, 1}, 0.1f);  // 6 blocks
  EXPECT_EQ(om.map.insert_scan(o, &p, 1, 10.0f), Status::kOk);
  EXPECT_GT(om.map.stats().scan_flushes, 0u);
  for (std::int32_t x = 1; x < 40; ++x) EXPECT_EQ(om.map.state({x, 1, 1}), VoxelState::kFree);
  EXPECT_EQ(om.map.state({40, 1, 1}), VoxelState::kOccupied);
}

TEST(Capacity, TooSmallBufferIsRejected) {
  const MapConfig c = test::small_config();
  const std::size_t need = DynamicMap::required_bytes(c);
  ASSERT_GT(need, 0u);
  std::vector<std::uint8_t> buf(need);
  DynamicMap m;
  EXPECT_EQ(m.init(c, buf.data(), need / 2), Status::kCapacity);
  EXPECT_FALSE(m.initialised());
  const Eigen::Vector3f o(0, 0, 0);
  EXPECT_EQ(m.insert_scan(o, &o, 1, 1.0f), Status::kNotInitialised);
  EXPECT_EQ(m.begin_session(), Status::kNotInitialised);
  EXPECT_EQ(m.state({0, 0, 0}), VoxelState::kUnknown);
  EXPECT_EQ(m.init(c, buf.data(), need), Status::kOk);
}

TEST(Capacity, InvalidConfigsAreRejected) {
  MapConfig bad[5];
  for (MapConfig& c : bad) c = test::small_config();
  bad[0].resolution_m = 0.0f;
  bad[1].resolution_m = std::nanf("");
  bad[2].block_capacity = 0;
  bad[3].hash_capacity = 16;  // < block_capacity
  bad[4].block_cache_bits = 9;
  for (const MapConfig& c : bad) {
    EXPECT_EQ(DynamicMap::required_bytes(c), 0u);
    std::vector<std::uint8_t> buf(1 << 24);
    DynamicMap m;
    EXPECT_EQ(m.init(c, buf.data(), buf.size()), Status::kInvalidArgument);
  }
}

TEST(Capacity, WorksWithoutTheBlockCache) {
  MapConfig c = test::small_config();
  c.block_cache_bits = 0;
  test::OwnedMap a(c);
  test::OwnedMap b(test::small_config());
  const Eigen::Vector3f o(0.05f, -0.3f, 0.2f);
  const std::vector<Eigen::Vector3f> pts = fan(o, 300, 2.0f);
  ASSERT_EQ(a.map.insert_scan(o, pts.data(), pts.size(), 1.5f), Status::kOk);
  ASSERT_EQ(b.map.insert_scan(o, pts.data(), pts.size(), 1.5f), Status::kOk);
  EXPECT_EQ(a.map.stats().known_voxels, b.map.stats().known_voxels);
  expect_subset_of(a.map, b.map);
}

}  // namespace
}  // namespace revisit::map

namespace revisit::map {
namespace {

TEST(Capacity, DroppedUpdatesCountEveryLostVoxelUpdate) {
  MapConfig c = test::small_config();
  c.block_capacity = 1;
  test::OwnedMap om(c);
  // Voxels 1..29 on x get a miss, 30 a hit; block 0 holds x = 0..7, so 7 updates land and
  // 22 misses + 1 hit are dropped.
  const Eigen::Vector3f o = test::centre({1, 1, 1}, 0.1f);
  const Eigen::Vector3f p = test::centre({30, 1, 1}, 0.1f);
  EXPECT_EQ(om.map.insert_scan(o, &p, 1, 10.0f), Status::kCapacity);
  EXPECT_EQ(om.map.stats().dropped_updates, 23u);
  EXPECT_EQ(om.map.stats().known_voxels, 7u);
  // Back into the pool after the dropped stretch: x = 9..0 on the way back.
  const Eigen::Vector3f q = test::centre({-20, 1, 1}, 0.1f);
  const Eigen::Vector3f far = test::centre({12, 1, 1}, 0.1f);
  EXPECT_EQ(om.map.insert_scan(far, &q, 1, 10.0f), Status::kCapacity);
  // Misses at x = 12..-19 (32), of which x = 0..7 land (8): 24 + 1 hit dropped.
  EXPECT_EQ(om.map.stats().dropped_updates, 23u + 25u);
  EXPECT_EQ(om.map.stats().known_voxels, 8u);
}

}  // namespace
}  // namespace revisit::map

namespace revisit::map {
namespace {

TEST(Capacity, EarlyFlushesKeepTheSetOfObservedVoxels) {
  MapConfig c = test::small_config();
  c.scan_block_capacity = 3;
  test::OwnedMap small(c);
  test::OwnedMap big(test::small_config());
  const Eigen::Vector3f o(0.05f, 0.05f, 0.05f);
  const std::vector<Eigen::Vector3f> pts = fan(o, 300, 2.0f);
  ASSERT_EQ(small.map.insert_scan(o, pts.data(), pts.size(), 5.0f), Status::kOk);
  ASSERT_EQ(big.map.insert_scan(o, pts.data(), pts.size(), 5.0f), Status::kOk);
  EXPECT_GT(small.map.stats().scan_flushes, 0u);
  EXPECT_EQ(small.map.stats().known_voxels, big.map.stats().known_voxels);
  big.map.for_each_known_voxel([&](const VoxelKey& k, const Voxel&) {
    EXPECT_NE(small.map.state(k), VoxelState::kUnknown);
  });
}

}  // namespace
}  // namespace revisit::map
