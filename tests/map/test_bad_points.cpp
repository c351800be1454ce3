// Bad input is skipped and counted by reason; it never touches a voxel.
#include <gtest/gtest.h>

#include <cmath>
#include <limits>

#include "tests/map/map_test_util.hpp"

namespace revisit::map {
namespace {

constexpr float kNan = std::numeric_limits<float>::quiet_NaN();
constexpr float kInf = std::numeric_limits<float>::infinity();

TEST(BadPoints, NonFinitePointsAreCounted) {
  test::OwnedMap om(test::small_config());
  const Eigen::Vector3f o(0, 0, 0);
  const Eigen::Vector3f pts[] = {{kNan, 0, 0}, {0, kInf, 0}, {0, 0, -kInf}, {1, 1, kNan}};
  EXPECT_EQ(om.map.insert_scan(o, pts, 4, 5.0f), Status::kOk);
  const MapStats s = om.map.stats();
  EXPECT_EQ(s.rejected_non_finite, 4u);
  EXPECT_EQ(s.points_inserted, 0u);
  EXPECT_EQ(s.known_voxels, 0u);
  EXPECT_EQ(s.blocks_used, 0u);
}

TEST(BadPoints, PointsBeyondTheExtentAreCounted) {
  test::OwnedMap om(test::small_config(1.0f));
  const Eigen::Vector3f o(0.5f, 0.5f, 0.5f);
  const Eigen::Vector3f pts[] = {{1048576.5f, 0, 0}, {0, -1048577.0f, 0}, {0, 0, 3e38f}};
  EXPECT_EQ(om.map.insert_scan(o, pts, 3, kInf), Status::kOk);
  EXPECT_EQ(om.map.stats().rejected_out_of_extent, 3u);
  EXPECT_EQ(om.map.stats().known_voxels, 0u);
  // The last voxel inside the extent is fine.
  const Eigen::Vector3f near_edge(1048570.5f, 0.5f, 0.5f);
  const Eigen::Vector3f edge(1048575.5f, 0.5f, 0.5f);
  EXPECT_EQ(om.map.insert_scan(near_edge, &edge, 1, kInf), Status::kOk);
  EXPECT_EQ(om.map.state({(1 << 20) - 1, 0, 0}), VoxelState::kOccupied);
}

TEST(BadPoints, APointTooFarForFloatLengthsIsCutAtMaxRangeAlongItsRay) {
  test::OwnedMap om(test::small_config());
  const Eigen::Vector3f o(0.05f, 0.05f, 0.05f);
  const Eigen::Vector3f far(3e19f, 0.05f, 0.05f);  // |far - o|^2 overflows float
  EXPECT_EQ(om.map.insert_scan(o, &far, 1, 1.0f), Status::kOk);
  EXPECT_EQ(om.map.state_at(Eigen::Vector3f(0.55f, 0.05f, 0.05f)), VoxelState::kFree);
  EXPECT_EQ(om.map.state_at(Eigen::Vector3f(0.95f, 0.05f, 0.05f)), VoxelState::kFree);
  EXPECT_EQ(om.map.state_at(Eigen::Vector3f(1.15f, 0.05f, 0.05f)), VoxelState::kUnknown);
}

TEST(BadPoints, ResolutionsOutsideTheSupportedRangeAreRefused) {
  for (const float res : {0.0f, -0.1f, 1e-5f, 2e3f, kNan, kInf}) {
    MapConfig c = test::small_config();
    c.resolution_m = res;
    EXPECT_EQ(DynamicMap::required_bytes(c), 0u) << res;
  }
}

TEST(BadPoints, ZeroLengthRaysAreCounted) {
  test::OwnedMap om(test::small_config());
  const Eigen::Vector3f o(0.33f, -0.21f, 1.7f);
  const Eigen::Vector3f pts[] = {o, o};
  EXPECT_EQ(om.map.insert_scan(o, pts, 2, 5.0f), Status::kOk);
  EXPECT_EQ(om.map.stats().rejected_zero_length, 2u);
  EXPECT_EQ(om.map.stats().known_voxels, 0u);
}

TEST(BadPoints, NonFiniteOriginRejectsTheWholeScan) {
  test::OwnedMap om(test::small_config());
  const Eigen::Vector3f o(kNan, 0, 0);
  const Eigen::Vector3f pts[] = {{1, 0, 0}, {2, 0, 0}, {3, 0, 0}};
  EXPECT_EQ(om.map.insert_scan(o, pts, 3, 5.0f), Status::kInvalidArgument);
  EXPECT_EQ(om.map.stats().rejected_non_finite, 3u);
  EXPECT_EQ(om.map.stats().scans_inserted, 0u);
  EXPECT_EQ(om.map.stats().known_voxels, 0u);
}

TEST(BadPoints, OriginBeyondTheExtentRejectsTheWholeScan) {
  test::OwnedMap om(test::small_config());
  const Eigen::Vector3f o(2e5f, 0, 0);  // 2e6 voxels
  const Eigen::Vector3f pts[] = {{2e5f + 1.0f, 0, 0}, {2e5f, 1.0f, 0}};
  EXPECT_EQ(om.map.insert_scan(o, pts, 2, 5.0f), Status::kOutOfBounds);
  EXPECT_EQ(om.map.stats().rejected_out_of_extent, 2u);
  EXPECT_EQ(om.map.stats().known_voxels, 0u);
}

TEST(BadPoints, BadMaxRangeOrNullPointsAreInvalidArguments) {
  test::OwnedMap om(test::small_config());
  const Eigen::Vector3f o(0, 0, 0);
  const Eigen::Vector3f p(1, 0, 0);
  EXPECT_EQ(om.map.insert_scan(o, &p, 1, 0.0f), Status::kInvalidArgument);
  EXPECT_EQ(om.map.insert_scan(o, &p, 1, -1.0f), Status::kInvalidArgument);
  EXPECT_EQ(om.map.insert_scan(o, &p, 1, kNan), Status::kInvalidArgument);
  EXPECT_EQ(om.map.insert_scan(o, static_cast<const Eigen::Vector3f*>(nullptr), 1, 1.0f),
            Status::kInvalidArgument);
  EXPECT_EQ(om.map.stats().known_voxels, 0u);
}

TEST(BadPoints, GoodPointsOfAMixedScanAreStillInserted) {
  test::OwnedMap om(test::small_config());
  const Eigen::Vector3f o(0.05f, 0.05f, 0.05f);
  const Eigen::Vector3f pts[] = {{kNan, 0, 0}, {0.55f, 0.05f, 0.05f}, o, {1e9f, 0, 0}};
  EXPECT_EQ(om.map.insert_scan(o, pts, 4, kInf), Status::kOk);
  const MapStats s = om.map.stats();
  EXPECT_EQ(s.rejected_non_finite, 1u);
  EXPECT_EQ(s.rejected_zero_length, 1u);
  EXPECT_EQ(s.rejected_out_of_extent, 1u);
  EXPECT_EQ(s.points_inserted, 1u);
  EXPECT_EQ(om.map.state({5, 0, 0}), VoxelState::kOccupied);
  EXPECT_EQ(s.known_voxels, 6u);
}

}  // namespace
}  // namespace revisit::map
