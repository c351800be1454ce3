// Hostile input: random magnitudes over many decades, NaN/inf mixed in, origins at the edge of
// the extent, tiny pools. The map must stay self-consistent after every call.
#include <gtest/gtest.h>

#include <cmath>
#include <limits>
#include <vector>

#include "core/common/rng.hpp"
#include "tests/map/map_test_util.hpp"

namespace revisit::map {
namespace {

float wild(Rng& rng) {
  const float mag = std::pow(10.0f, rng.uniform(-3.0f, 12.0f));
  switch (rng.below(40)) {
    case 0:
      return std::numeric_limits<float>::quiet_NaN();
    case 1:
      return std::numeric_limits<float>::infinity();
    case 2:
      return -std::numeric_limits<float>::infinity();
    default:
      return rng.uniform01() < 0.5f ? -mag : mag;
  }
}

void expect_consistent(const DynamicMap& m) {
  const MapStats s = m.stats();
  ASSERT_LE(s.blocks_used, s.block_capacity);
  std::uint64_t known = 0;
  const FixedLogOdds f = m.fixed_log_odds();
  m.for_each_known_voxel([&](const VoxelKey& k, const Voxel& v) {
    ++known;
    ASSERT_TRUE(DynamicMap::in_extent(k));
    ASSERT_GE(log_odds(v), f.min);
    ASSERT_LE(log_odds(v), f.max);
    ASSERT_EQ(m.find_voxel(k), &v);
  });
  ASSERT_EQ(known, s.known_voxels);
}

TEST(Robustness, WildInputNeverBreaksTheMap) {
  MapConfig c = test::small_config(0.5f);
  c.block_capacity = 40;
  c.scan_block_capacity = 8;
  test::OwnedMap om(c);
  DynamicMap& m = om.map;
  Rng rng(81);
  const float edge = static_cast<float>(kMaxVoxelCoord) * 0.5f;  // metres at res 0.5
  for (int scan = 0; scan < 60; ++scan) {
    Eigen::Vector3f o(rng.uniform(-3, 3), rng.uniform(-3, 3), rng.uniform(-3, 3));
    if (scan % 5 == 1) o.x() = edge - rng.uniform(0.0f, 2.0f);
    if (scan % 5 == 2) o.y() = -edge + rng.uniform(0.0f, 2.0f);
    if (scan % 11 == 4) o.z() = wild(rng);
    std::vector<Eigen::Vector3f> pts;
    for (int i = 0; i < 80; ++i) {
      Eigen::Vector3f p =
          o + Eigen::Vector3f(rng.uniform(-5, 5), rng.uniform(-5, 5), rng.uniform(-5, 5));
      if (i % 3 == 0) p[static_cast<int>(rng.below(3))] = wild(rng);
      if (i % 17 == 0) p = o;
      pts.push_back(p);
    }
    const float ranges[] = {0.1f, 3.0f, 50.0f, std::numeric_limits<float>::infinity()};
    const float max_range = ranges[rng.below(4)];
    if (scan % 4 == 0) {
      ASSERT_EQ(m.begin_session(), Status::kOk);
    }
    const Status s = m.insert_scan(o, pts.data(), pts.size(), max_range);
    EXPECT_TRUE(s == Status::kOk || s == Status::kCapacity || s == Status::kInvalidArgument ||
                s == Status::kOutOfBounds)
        << status_name(s);
    if (m.in_session() && scan % 4 == 3) {
      ASSERT_EQ(m.end_session(), Status::kOk);
    }
    expect_consistent(m);
    SegmentHit hit;
    const Status q = m.first_blocking(o, pts[1], true, hit);
    EXPECT_TRUE(q == Status::kOk || q == Status::kOutOfBounds) << status_name(q);
  }
  const MapStats st = m.stats();
  EXPECT_GT(st.rejected_non_finite, 0u);
  EXPECT_GT(st.rejected_out_of_extent, 0u);
  EXPECT_GT(st.rejected_zero_length, 0u);
  EXPECT_GT(st.points_inserted, 0u);
}

}  // namespace
}  // namespace revisit::map
