// Queries: keys, segment query, iteration, statistics, raw block restore.
#include <gtest/gtest.h>

#include <cmath>
#include <vector>

#include "core/common/rng.hpp"
#include "core/map/voxel_ray.hpp"
#include "tests/map/map_test_util.hpp"

namespace revisit::map {
namespace {

TEST(Queries, KeysFollowFloorOfCoordinateOverResolution) {
  test::OwnedMap om(test::small_config(0.25f));
  const DynamicMap& m = om.map;
  EXPECT_EQ(m.key_of(Eigen::Vector3f(0.0f, 0.24f, 0.25f)), (VoxelKey{0, 0, 1}));
  EXPECT_EQ(m.key_of(Eigen::Vector3f(-0.01f, -0.25f, -0.26f)), (VoxelKey{-1, -1, -2}));
  VoxelKey k;
  EXPECT_EQ(m.key_of(Eigen::Vector3f(1e9f, 0, 0), k), Status::kOutOfBounds);
  EXPECT_EQ(m.key_of(Eigen::Vector3f(std::nanf(""), 0, 0), k), Status::kOutOfBounds);
  EXPECT_EQ(m.key_of(m.center_of({-7, 3, 100})), (VoxelKey{-7, 3, 100}));
}

// A wall at x = 10 (voxels), free space before it.
void build_wall(DynamicMap& m) {
  std::vector<Eigen::Vector3f> pts;
  for (int y = -5; y <= 5; ++y) {
    for (int z = -5; z <= 5; ++z) pts.push_back(test::centre({10, y, z}, m.resolution_m()));
  }
  const Eigen::Vector3f o = test::centre({0, 0, 0}, m.resolution_m());
  ASSERT_EQ(m.insert_scan(o, pts.data(), pts.size(), 10.0f), Status::kOk);
}

TEST(Queries, SegmentQueryFindsTheFirstOccupiedVoxel) {
  test::OwnedMap om(test::small_config());
  DynamicMap& m = om.map;
  build_wall(m);
  SegmentHit hit;
  const Eigen::Vector3f from(0.05f, 0.05f, 0.05f);
  const Eigen::Vector3f to(2.05f, 0.05f, 0.05f);
  ASSERT_EQ(m.first_blocking(from, to, false, hit), Status::kOk);
  ASSERT_TRUE(hit.found);
  EXPECT_EQ(hit.key, (VoxelKey{10, 0, 0}));
  EXPECT_EQ(hit.state, VoxelState::kOccupied);
  EXPECT_NEAR(hit.distance_m, 0.95f, 1e-4f);
}

TEST(Queries, SegmentQueryReportsUnknownOnlyWhenAsked) {
  test::OwnedMap om(test::small_config());
  DynamicMap& m = om.map;
  build_wall(m);
  // Along y at x = 0.05 the free region ends at the wall's side rays; beyond is unknown.
  const Eigen::Vector3f from(0.25f, 0.05f, 0.05f);
  const Eigen::Vector3f to(0.25f, 3.05f, 0.05f);
  SegmentHit hit;
  ASSERT_EQ(m.first_blocking(from, to, false, hit), Status::kOk);
  EXPECT_FALSE(hit.found);
  ASSERT_EQ(m.first_blocking(from, to, true, hit), Status::kOk);
  ASSERT_TRUE(hit.found);
  EXPECT_EQ(hit.state, VoxelState::kUnknown);
  EXPECT_EQ(m.state(hit.key), VoxelState::kUnknown);
  EXPECT_EQ(m.state({hit.key.x, hit.key.y - 1, hit.key.z}), VoxelState::kFree);
}

TEST(Queries, SegmentQueryInFreeSpaceFindsNothingAndRejectsBadEndpoints) {
  test::OwnedMap om(test::small_config());
  DynamicMap& m = om.map;
  build_wall(m);
  SegmentHit hit;
  ASSERT_EQ(m.first_blocking({0.05f, 0.05f, 0.05f}, {0.85f, 0.05f, 0.05f}, true, hit), Status::kOk);
  EXPECT_FALSE(hit.found);
  EXPECT_EQ(m.first_blocking({0, 0, 0}, {std::nanf(""), 0, 0}, true, hit), Status::kOutOfBounds);
}

TEST(Queries, IterationVisitsEveryKnownVoxelOnce) {
  test::OwnedMap om(test::small_config());
  DynamicMap& m = om.map;
  build_wall(m);
  std::uint64_t known = 0;
  std::uint64_t occupied = 0;
  m.for_each_known_voxel([&](const VoxelKey& k, const Voxel& v) {
    ++known;
    occupied += state_of(v) == VoxelState::kOccupied;
    EXPECT_EQ(m.find_voxel(k), &v);
  });
  EXPECT_EQ(known, m.stats().known_voxels);
  EXPECT_EQ(occupied, 121u);
  std::uint32_t blocks = 0;
  m.for_each_block([&](const VoxelKey& b, const Voxel* v) {
    EXPECT_EQ(v, m.block_voxels(blocks));
    EXPECT_EQ(b, m.block_key(blocks));
    ++blocks;
  });
  EXPECT_EQ(blocks, m.stats().blocks_used);
}

TEST(Queries, StatsCountMemoryOfUsedBlocksPlusFixedParts) {
  test::OwnedMap om(test::small_config());
  DynamicMap& m = om.map;
  const MapStats empty = m.stats();
  EXPECT_EQ(empty.bytes_reserved, DynamicMap::required_bytes(m.config()));
  build_wall(m);
  const MapStats s = m.stats();
  EXPECT_GT(s.blocks_used, 0u);
  EXPECT_EQ(s.block_capacity, m.config().block_capacity);
  EXPECT_GT(s.bytes_in_use - empty.bytes_in_use,
            std::size_t{s.blocks_used} * kBlockVoxels * sizeof(Voxel));
  EXPECT_LE(s.bytes_in_use, s.bytes_reserved);
  EXPECT_EQ(s.scans_inserted, 1u);
  EXPECT_EQ(s.points_inserted, 121u);
}

TEST(Queries, RestoredBlocksReproduceTheMapExactly) {
  test::OwnedMap a(test::small_config(0.1f, OccupancyParams::fast_preset()));
  test::OwnedMap b(test::small_config(0.1f, OccupancyParams::fast_preset()));
  ASSERT_EQ(a.map.begin_session(), Status::kOk);
  build_wall(a.map);
  ASSERT_EQ(a.map.end_session(), Status::kOk);
  ASSERT_EQ(a.map.begin_session(), Status::kOk);
  ASSERT_EQ(test::observe_miss(a.map, {10, 0, 0}), Status::kOk);
  ASSERT_EQ(test::observe_miss(a.map, {10, 0, 0}), Status::kOk);
  ASSERT_EQ(test::observe_miss(a.map, {10, 0, 0}), Status::kOk);
  ASSERT_EQ(a.map.end_session(), Status::kOk);
  a.map.for_each_block([&](const VoxelKey& k, const Voxel* v) {
    ASSERT_EQ(b.map.restore_block(k, v), Status::kOk);
  });
  ASSERT_EQ(b.map.restore_session_counter(a.map.current_session()), Status::kOk);
  EXPECT_EQ(b.map.stats().known_voxels, a.map.stats().known_voxels);
  a.map.for_each_known_voxel([&](const VoxelKey& k, const Voxel& v) {
    const Voxel* w = b.map.find_voxel(k);
    ASSERT_NE(w, nullptr);
    EXPECT_EQ(std::memcmp(w, &v, sizeof(Voxel)), 0);
  });
  EXPECT_GT(b.map.p_of({10, 0, 0}), 0.5f);
  EXPECT_EQ(b.map.current_session(), 2u);
  b.map.clear();
  EXPECT_EQ(b.map.stats().known_voxels, 0u);
  EXPECT_EQ(b.map.state({10, 0, 0}), VoxelState::kUnknown);
}

TEST(Queries, RestoreRejectsBadBlocksAndOpenSessions) {
  test::OwnedMap om(test::small_config());
  Voxel v[kBlockVoxels];
  for (Voxel& x : v) x = kUnknownVoxel;
  EXPECT_EQ(om.map.restore_block({1 << 17, 0, 0}, v), Status::kOutOfBounds);
  ASSERT_EQ(om.map.begin_session(), Status::kOk);
  EXPECT_EQ(om.map.restore_block({0, 0, 0}, v), Status::kWrongState);
}

}  // namespace
}  // namespace revisit::map

namespace revisit::map {
namespace {

TEST(Queries, StatsReportThePeakScanScratchUse) {
  test::OwnedMap om(test::small_config());
  const Eigen::Vector3f o = test::centre({1, 1, 1}, 0.1f);
  const Eigen::Vector3f p = test::centre({40, 1, 1}, 0.1f);  // blocks x = 0..5
  ASSERT_EQ(om.map.insert_scan(o, &p, 1, 10.0f), Status::kOk);
  EXPECT_EQ(om.map.stats().scan_blocks_peak, 6u);
  const Eigen::Vector3f q = test::centre({3, 1, 1}, 0.1f);
  ASSERT_EQ(om.map.insert_scan(o, &q, 1, 10.0f), Status::kOk);
  EXPECT_EQ(om.map.stats().scan_blocks_peak, 6u);
}

}  // namespace
}  // namespace revisit::map

namespace revisit::map {
namespace {

// The segment query against a per-voxel brute force over the same traversal.
TEST(Queries, SegmentQueryAgreesWithVoxelByVoxelStates) {
  test::OwnedMap om(test::small_config());
  DynamicMap& m = om.map;
  Rng rng(61);
  std::vector<Eigen::Vector3f> pts;
  for (int i = 0; i < 400; ++i) {
    pts.emplace_back(rng.uniform(-2, 2), rng.uniform(-2, 2), rng.uniform(-1, 1));
  }
  ASSERT_EQ(m.insert_scan(Eigen::Vector3f(0.01f, 0.02f, 0.03f), pts.data(), pts.size(), 1.8f),
            Status::kOk);
  for (int n = 0; n < 300; ++n) {
    const Eigen::Vector3f from(rng.uniform(-2, 2), rng.uniform(-2, 2), rng.uniform(-1, 1));
    const Eigen::Vector3f to(rng.uniform(-2, 2), rng.uniform(-2, 2), rng.uniform(-1, 1));
    for (bool unknown_blocks : {false, true}) {
      SegmentHit hit;
      ASSERT_EQ(m.first_blocking(from, to, unknown_blocks, hit), Status::kOk);
      const double inv = 1.0 / 0.1f;
      const double a[3] = {from.x() * inv, from.y() * inv, from.z() * inv};
      const double b[3] = {to.x() * inv, to.y() * inv, to.z() * inv};
      VoxelRay ray(a, b);
      bool found = false;
      VoxelKey first;
      for (;;) {
        const VoxelKey k{ray.key()[0], ray.key()[1], ray.key()[2]};
        const VoxelState s = m.state(k);
        if (s == VoxelState::kOccupied || (unknown_blocks && s == VoxelState::kUnknown)) {
          found = true;
          first = k;
          break;
        }
        if (ray.remaining() == 0) break;
        ray.step();
      }
      ASSERT_EQ(hit.found, found);
      if (found) {
        EXPECT_EQ(hit.key, first);
      }
    }
  }
}

}  // namespace
}  // namespace revisit::map
