// After init nothing allocates: insertion, sessions, queries and iteration.
#include <gtest/gtest.h>

#include <vector>

#include "core/common/rng.hpp"
#include "tests/map/map_test_util.hpp"
#include "tests/support/alloc_counter.hpp"

namespace revisit::map {
namespace {

TEST(NoAllocation, InsertSessionsAndQueriesAllocateNothing) {
  test::OwnedMap om(test::small_config());
  DynamicMap& m = om.map;
  Rng rng(51);
  std::vector<Eigen::Vector3f> pts;
  for (int i = 0; i < 500; ++i) {
    pts.emplace_back(rng.uniform(-3, 3), rng.uniform(-3, 3), rng.uniform(-1, 1));
  }
  const Eigen::Vector3f o(0.1f, 0.2f, 0.3f);
  revisit::test::AllocationScope scope;
  ASSERT_EQ(m.begin_session(), Status::kOk);
  ASSERT_EQ(m.insert_scan(o, pts.data(), pts.size(), 2.5f), Status::kOk);
  ASSERT_EQ(m.insert_scan(o, pts.data(), pts.size(), 4.0f), Status::kOk);
  ASSERT_EQ(m.end_session(), Status::kOk);
  std::uint64_t n = 0;
  m.for_each_known_voxel([&](const VoxelKey& k, const Voxel&) {
    n += static_cast<std::uint64_t>(m.info(k).state == VoxelState::kFree);
  });
  SegmentHit hit;
  ASSERT_EQ(m.first_blocking(o, pts[0], true, hit), Status::kOk);
  VoxelKey k;
  ASSERT_EQ(m.key_of(pts[1], k), Status::kOk);
  (void)m.state(k);
  (void)m.info_at(pts[2]);
  (void)m.stats();
  EXPECT_GT(n, 0u);
  EXPECT_EQ(scope.count(), 0u);
}

}  // namespace
}  // namespace revisit::map
