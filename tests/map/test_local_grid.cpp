// The dense per-scan grid (MapConfig::local_range_m) is only a faster way to collect a scan's
// miss/hit sets: with it, without it, and with rays split between it and the hashed scratch, the
// map must be the same voxel for voxel (log-odds, session stamps, counters), and equal to the
// slow reference model.
#include <gtest/gtest.h>

#include <cmath>
#include <map>
#include <tuple>
#include <vector>

#include "core/common/rng.hpp"
#include "core/map/dynamic_map_detail.hpp"
#include "tests/map/map_test_util.hpp"
#include "tests/support/alloc_counter.hpp"
#include "tests/support/reference_map.hpp"

namespace revisit::map {
namespace {

MapConfig grid_config(float range_m, float res = 0.1f, bool simd = true) {
  MapConfig c = test::small_config(res);
  c.local_range_m = range_m;
  c.local_simd = simd;
  return c;
}

std::vector<Eigen::Vector3f> random_points(Rng& rng, const Eigen::Vector3f& o, int n, float reach) {
  std::vector<Eigen::Vector3f> pts;
  for (int i = 0; i < n; ++i) {
    const Eigen::Vector3f d(rng.uniform(-1.0f, 1.0f), rng.uniform(-1.0f, 1.0f),
                            rng.uniform(-1.0f, 1.0f));
    pts.push_back(o + d * reach);
  }
  // Axis-aligned rays, a ray inside the origin voxel, a repeated point.
  pts.push_back(o + Eigen::Vector3f(0.73f, 0.0f, 0.0f));
  pts.push_back(o + Eigen::Vector3f(0.0f, -0.41f, 0.0f));
  pts.push_back(o + Eigen::Vector3f(0.0f, 0.0f, 0.37f));
  pts.push_back(o + Eigen::Vector3f(0.001f, 0.0f, 0.0f));
  pts.push_back(pts.front());
  return pts;
}

using Snapshot = std::map<std::tuple<std::int32_t, std::int32_t, std::int32_t>,
                          std::tuple<std::int16_t, std::uint32_t>>;

Snapshot snapshot(const DynamicMap& m) {
  Snapshot s;
  m.for_each_known_voxel([&](const VoxelKey& k, const Voxel& v) {
    s[{k.x, k.y, k.z}] = {v.occupancy, history(v)};
  });
  return s;
}

// Scans in and out of sessions into every map and the reference; all must agree exactly.
void run_scans(std::vector<test::OwnedMap*> maps, float res, float max_range, float reach,
               std::uint64_t seed, const Eigen::Vector3f& centre = Eigen::Vector3f::Zero(),
               float spread = 1.0f) {
  revisit::test::ReferenceMap ref(res, maps[0]->map.fixed_log_odds());
  Rng rng(seed);
  for (int scan = 0; scan < 16; ++scan) {
    if (scan % 4 == 1) {
      for (test::OwnedMap* om : maps) ASSERT_EQ(om->map.begin_session(), Status::kOk);
      ASSERT_TRUE(ref.begin_session());
    }
    const Eigen::Vector3f o =
        centre + spread * Eigen::Vector3f(rng.uniform(-1.0f, 1.0f), rng.uniform(-1.0f, 1.0f),
                                          rng.uniform(-0.5f, 0.5f));
    const std::vector<Eigen::Vector3f> pts = random_points(rng, o, 250, reach);
    for (test::OwnedMap* om : maps) {
      ASSERT_EQ(om->map.insert_scan(o, pts.data(), pts.size(), max_range), Status::kOk);
    }
    ref.insert(o, pts.data(), pts.size(), max_range);
    if (scan % 4 == 3) {
      for (test::OwnedMap* om : maps) ASSERT_EQ(om->map.end_session(), Status::kOk);
      ASSERT_TRUE(ref.end_session());
    }
  }
  const Snapshot first = snapshot(maps[0]->map);
  EXPECT_EQ(ref.compare(maps[0]->map), "");
  for (test::OwnedMap* om : maps) {
    EXPECT_EQ(snapshot(om->map), first);
    EXPECT_EQ(om->map.stats().known_voxels, first.size());
    EXPECT_EQ(om->map.stats().dropped_updates, 0u);
    EXPECT_EQ(om->map.stats().scan_flushes, 0u);
  }
}

TEST(LocalGrid, DenseAndHashedPathsGiveIdenticalMaps) {
  test::OwnedMap hashed(grid_config(0.0f));
  test::OwnedMap dense(grid_config(2.0f));                // SIMD kernel where the CPU has it
  test::OwnedMap scalar(grid_config(2.0f, 0.1f, false));  // always the scalar loop
  ASSERT_EQ(dense.init_status, Status::kOk);
  run_scans({&hashed, &dense, &scalar}, 0.1f, 2.0f, 2.5f, 71);
  EXPECT_EQ(hashed.map.stats().local_rays, 0u);
  // Every ray is cut at 2 m, so every ray fits the grid.
  EXPECT_EQ(dense.map.stats().local_rays, dense.map.stats().points_inserted);
  EXPECT_EQ(scalar.map.stats().local_rays, scalar.map.stats().points_inserted);
  EXPECT_GT(dense.map.stats().local_rays, 0u);
}

TEST(LocalGrid, SimdAndScalarKernelsGiveIdenticalMapsOnLongRays) {
  // Rays of up to 60 voxels in every direction, many per scan (the kernel's lanes refill and its
  // last rays finish one by one), at 5 cm.
  MapConfig c = grid_config(3.0f, 0.05f, false);
  c.block_capacity = 1 << 14;
  test::OwnedMap scalar(c);
  c.local_simd = true;
  test::OwnedMap simd(c);
  run_scans({&scalar, &simd}, 0.05f, 3.0f, 3.5f, 78);
}

// Two maps with a 3 m grid: one tracing with the scalar loop, one with the `lanes`-lane kernel.
MapConfig kernel_config(float res, std::uint32_t block_capacity, bool simd, std::uint32_t lanes) {
  MapConfig c = grid_config(3.0f, res, simd);
  c.block_capacity = block_capacity;
  c.local_simd_max_lanes = lanes;
  return c;
}
struct ScalarAndKernel {
  ScalarAndKernel(float res, std::uint32_t block_capacity, std::uint32_t lanes)
      : scalar(kernel_config(res, block_capacity, false, lanes)),
        simd(kernel_config(res, block_capacity, true, lanes)),
        lanes_(lanes) {}
  bool has_kernel() const { return simd.map.simd_lanes() == static_cast<int>(lanes_); }
  test::OwnedMap scalar;
  test::OwnedMap simd;

 private:
  std::uint32_t lanes_;
};

// The four-lane (AVX2), eight- and sixteen-lane (AVX-512) kernels against the scalar loop, each
// where the CPU has it: long rays, and scans of a few rays (fewer rays than lanes, lanes idle
// between batches and at the end of the scan).
void expect_kernel_matches_scalar(std::uint32_t lanes) {
  ScalarAndKernel maps(0.05f, 1 << 14, lanes);
  test::OwnedMap& scalar = maps.scalar;
  test::OwnedMap& simd = maps.simd;
  if (!maps.has_kernel()) {
    GTEST_SKIP() << "this CPU has no " << lanes << "-lane kernel (got " << simd.map.simd_lanes()
                 << ")";
  }
  run_scans({&scalar, &simd}, 0.05f, 3.0f, 3.5f, 80 + static_cast<int>(lanes));
  Rng rng(90);
  for (int scan = 0; scan < 40; ++scan) {
    const Eigen::Vector3f o(rng.uniform(-0.5f, 0.5f), rng.uniform(-0.5f, 0.5f),
                            rng.uniform(-0.5f, 0.5f));
    const int count = 1 + scan % 11;
    std::vector<Eigen::Vector3f> pts;
    for (int i = 0; i < count; ++i) {
      pts.push_back(o + Eigen::Vector3f(rng.uniform(-2.5f, 2.5f), rng.uniform(-2.5f, 2.5f),
                                        rng.uniform(-2.5f, 2.5f)));
    }
    // Exact ties: with x = y at the origin and dx = dy, every x crossing is also a y crossing
    // (the same doubles), and the kernels must break the tie as VoxelRay does (y first). Enough
    // rays that the SIMD lanes are full (a scan's last rays finish in the scalar loop).
    const Eigen::Vector3f od(o.x(), o.x(), o.z());
    std::vector<Eigen::Vector3f> diagonal;
    for (int i = 0; i < 48; ++i) {
      const float d = rng.uniform(-2.5f, 2.5f);
      diagonal.push_back(od + Eigen::Vector3f(d, i % 2 == 0 ? d : -d, rng.uniform(-1.0f, 1.0f)));
    }
    ASSERT_EQ(scalar.map.insert_scan(od, diagonal.data(), diagonal.size(), 3.0f), Status::kOk);
    ASSERT_EQ(simd.map.insert_scan(od, diagonal.data(), diagonal.size(), 3.0f), Status::kOk);
    ASSERT_EQ(scalar.map.insert_scan(o, pts.data(), pts.size(), 3.0f), Status::kOk);
    ASSERT_EQ(simd.map.insert_scan(o, pts.data(), pts.size(), 3.0f), Status::kOk);
  }
  EXPECT_EQ(snapshot(simd.map), snapshot(scalar.map));
}

TEST(LocalGrid, FourLaneKernelGivesTheScalarLoopsMap) { expect_kernel_matches_scalar(4); }

TEST(LocalGrid, EightLaneKernelGivesTheScalarLoopsMap) { expect_kernel_matches_scalar(8); }

TEST(LocalGrid, SixteenLaneKernelGivesTheScalarLoopsMap) { expect_kernel_matches_scalar(16); }

// Scans at 0.25 m voxels (2.9 m max range) from make_scan(rng, scan, origin, points), rng seeded
// with seed + lanes, into the scalar loop and each kernel this CPU has: the maps must be equal.
template <class MakeScan>
void expect_kernels_match_scalar_on(int scans, std::uint64_t seed, MakeScan make_scan) {
  for (std::uint32_t lanes : {4u, 8u, 16u}) {
    ScalarAndKernel maps(0.25f, 1 << 12, lanes);
    if (!maps.has_kernel()) continue;  // not on this CPU
    Rng rng(seed + lanes);
    for (int scan = 0; scan < scans; ++scan) {
      Eigen::Vector3f o;
      std::vector<Eigen::Vector3f> pts;
      make_scan(rng, scan, o, pts);
      ASSERT_EQ(maps.scalar.map.insert_scan(o, pts.data(), pts.size(), 2.9f), Status::kOk);
      ASSERT_EQ(maps.simd.map.insert_scan(o, pts.data(), pts.size(), 2.9f), Status::kOk);
    }
    EXPECT_EQ(snapshot(maps.simd.map), snapshot(maps.scalar.map)) << lanes << " lanes";
  }
}

// The kernels stop no axis at kNever, which is exact only while a ray's end keeps clear of the
// crossing after it. Points on a 0.25 m lattice at 0.25 m voxels end exactly on crossings: going
// down on x to a crossing and up on y to one puts x's next crossing and y's last at t = 1. Such
// rays must take the exact scalar walk and give the scalar loop's map.
TEST(LocalGrid, RaysEndingOnACrossingGiveTheScalarLoopsMap) {
  expect_kernels_match_scalar_on(
      20, 70, [](Rng& rng, int, Eigen::Vector3f& o, std::vector<Eigen::Vector3f>& pts) {
        o = Eigen::Vector3f(0.125f + 0.25f * static_cast<float>(rng.below(4)),
                            0.125f + 0.25f * static_cast<float>(rng.below(4)), 0.1f);
        for (int i = 0; i < 200; ++i) {
          pts.emplace_back(0.25f * (static_cast<float>(rng.below(21)) - 10.0f),
                           0.25f * (static_cast<float>(rng.below(21)) - 10.0f),
                           0.25f * (static_cast<float>(rng.below(9)) - 4.0f));
        }
      });
}

// The AVX-512 kernels compare t as 64-bit integers, which orders doubles only while none is
// negative, -0.0 included. An origin on voxel faces, edges and corners starts rays going down
// those axes at t = +0.0 (ties of zeros on two or three axes at a corner); they must give the
// scalar loop's map.
TEST(LocalGrid, RaysFromAnOriginOnVoxelFacesGiveTheScalarLoopsMap) {
  static const Eigen::Vector3f kOrigins[] = {{0.0f, 0.1f, 0.1f},  {0.1f, -0.25f, 0.1f},
                                             {0.5f, 0.25f, 0.1f}, {0.1f, 0.5f, -0.75f},
                                             {0.0f, 0.0f, 0.0f},  {-0.25f, 0.5f, 0.75f}};
  expect_kernels_match_scalar_on(
      6, 60, [](Rng& rng, int scan, Eigen::Vector3f& o, std::vector<Eigen::Vector3f>& pts) {
        o = kOrigins[scan];
        for (int i = 0; i < 200; ++i) {
          pts.push_back(o + Eigen::Vector3f(rng.uniform(-2.0f, 2.0f), rng.uniform(-2.0f, 2.0f),
                                            rng.uniform(-2.0f, 2.0f)));
        }
      });
}

TEST(LocalGrid, SixteenLanesOnlyWhereBitIndicesFitThirtyTwoBits) {
  // The sixteen-lane kernel keeps bit indices in 32-bit lanes; the spare bit is the grid's last.
  const std::int64_t fits = 0x7FFFFFFF - 64;
  EXPECT_EQ(detail::kernel_lanes(true, 16, fits), 16);
  EXPECT_EQ(detail::kernel_lanes(true, 16, fits + 1), 8);
  EXPECT_EQ(detail::kernel_lanes(true, 16, std::int64_t{1} << 33), 8);  // 256 blocks per edge
  EXPECT_EQ(detail::kernel_lanes(true, 8, 1000), 8);
  EXPECT_EQ(detail::kernel_lanes(true, 4, 1000), 4);
  EXPECT_EQ(detail::kernel_lanes(false, 16, 1000), 4);
  // 127 blocks per edge (an odd count) is the largest grid with sixteen lanes.
  EXPECT_EQ(detail::kernel_lanes(true, 16, std::int64_t{127} * 127 * 127 * 1024), 16);
  EXPECT_EQ(detail::kernel_lanes(true, 16, std::int64_t{129} * 129 * 129 * 1024), 8);
}

TEST(LocalGrid, LaneCountsOtherThanFourEightOrSixteenAreRejected) {
  MapConfig c = grid_config(3.0f);
  c.local_simd_max_lanes = 6;
  EXPECT_EQ(DynamicMap::required_bytes(c), 0u);
}

TEST(LocalGrid, RaysBeyondTheGridTakeTheHashedPathWithTheSameResult) {
  test::OwnedMap hashed(grid_config(0.0f, 0.05f));
  test::OwnedMap split(grid_config(0.6f, 0.05f));  // most rays reach past 0.6 m
  run_scans({&hashed, &split}, 0.05f, 1.5f, 1.4f, 72);
  const MapStats s = split.map.stats();
  EXPECT_GT(s.local_rays, 0u);
  EXPECT_LT(s.local_rays, s.points_inserted);
}

TEST(LocalGrid, DenseGridMatchesReferenceWithTheFastPreset) {
  MapConfig c = grid_config(1.5f);
  c.params = OccupancyParams::fast_preset();
  test::OwnedMap dense(c);
  MapConfig h = c;
  h.local_range_m = 0.0f;
  test::OwnedMap hashed(h);
  run_scans({&dense, &hashed}, 0.1f, 1.5f, 2.0f, 73);
}

TEST(LocalGrid, NearTheEdgeOfTheExtentTheHashedPathIsUsed) {
  // At 1 cm the extent ends at key 2^20 - 1 (10.486 km). Origins 10.485 km out (keys 1,048,500
  // +- 10): a grid reaching 51 voxels stays inside the extent and is used, one reaching 101
  // voxels would not, so that map must trace every ray in the hashed scratch.
  for (float sign : {1.0f, -1.0f}) {
    test::OwnedMap fits(grid_config(0.5f, 0.01f));
    test::OwnedMap too_big(grid_config(1.0f, 0.01f));
    test::OwnedMap hashed(grid_config(0.0f, 0.01f));
    run_scans({&hashed, &fits, &too_big}, 0.01f, 0.25f, 0.3f, 74,
              Eigen::Vector3f(sign * 10485.0f, -sign * 10485.0f, sign * 10485.0f), 0.1f);
    EXPECT_EQ(fits.map.stats().local_rays, fits.map.stats().points_inserted);
    EXPECT_EQ(too_big.map.stats().local_rays, 0u);
  }
}

// Scans at max range = local_range_m (a little over one block) from fractional origins, near and
// far from the origin of coordinates, into a map with the grid and one without: every ray must
// take the grid (it skips the per-axis test there) and give the hashed path's map. length(i, rng)
// is point i's distance from the origin in ranges; points 0, 4, ... lie along an axis, 1, 5, ...
// along a diagonal. Returns the grid map's voxels.
template <class Length>
Snapshot expect_grid_range_rays_match_hashed(float res, float far, std::uint64_t seed,
                                             Length length) {
  const float range = 8 * res + 0.37f * res;
  test::OwnedMap dense(grid_config(range, res));
  test::OwnedMap hashed(grid_config(0.0f, res));
  Rng rng(seed);
  for (int scan = 0; scan < 8; ++scan) {
    const Eigen::Vector3f o(far + rng.uniform(-1.0f, 1.0f), far + rng.uniform(-1.0f, 1.0f),
                            rng.uniform(-1.0f, 1.0f));
    std::vector<Eigen::Vector3f> pts;
    for (int i = 0; i < 400; ++i) {
      Eigen::Vector3f d(rng.uniform(-1.0f, 1.0f), rng.uniform(-1.0f, 1.0f),
                        rng.uniform(-1.0f, 1.0f));
      if (i % 4 == 0) d = Eigen::Vector3f(1.0f, 0.0f, 0.0f);
      if (i % 4 == 1) d = Eigen::Vector3f(-1.0f, -1.0f, 1.0f);
      pts.push_back(o + d.normalized() * (range * length(i, rng)));
    }
    EXPECT_EQ(dense.map.insert_scan(o, pts.data(), pts.size(), range), Status::kOk);
    EXPECT_EQ(hashed.map.insert_scan(o, pts.data(), pts.size(), range), Status::kOk);
  }
  EXPECT_EQ(dense.map.stats().local_rays, dense.map.stats().points_inserted);
  const Snapshot got = snapshot(dense.map);
  EXPECT_EQ(got, snapshot(hashed.map)) << res << " " << far;
  return got;
}

TEST(LocalGrid, RaysOfExactlyTheGridRangeStayInsideIt) {
  // Points at exactly max range (float rounding either side): uncut rays, and cut ones.
  for (const float res : {0.1f, 0.05f, 0.01f}) {
    for (const float far : {0.0f, 1000.0f, -4000.0f}) {
      expect_grid_range_rays_match_hashed(res, far, 77, [](int, Rng&) { return 1.0f; });
    }
  }
}

TEST(LocalGrid, RaysCutAtTheGridRangeStayInsideIt) {
  // Points from just beyond max range to far beyond it: every ray cut (the SIMD set-ups cut them
  // in float as the general path does), so no voxel gets a hit.
  for (const float res : {0.1f, 0.05f, 0.01f}) {
    for (const float far : {0.0f, 1000.0f, -4000.0f}) {
      const Snapshot got = expect_grid_range_rays_match_hashed(res, far, 78, [](int i, Rng& rng) {
        return i % 3 == 0 ? 1.01f : rng.uniform(1.01f, 100.0f);
      });
      for (const auto& voxel : got) EXPECT_LT(std::get<0>(voxel.second), 0);
    }
  }
}

TEST(LocalGrid, TheScalarLoopAllocatesBlocksInTheOrderRaysFirstEnterThem) {
  test::OwnedMap hashed(grid_config(0.0f));
  test::OwnedMap dense(grid_config(3.0f, 0.1f, false));
  Rng rng(75);
  const Eigen::Vector3f o(0.3f, -0.2f, 0.1f);
  const std::vector<Eigen::Vector3f> pts = random_points(rng, o, 400, 2.5f);
  ASSERT_EQ(hashed.map.insert_scan(o, pts.data(), pts.size(), 3.0f), Status::kOk);
  ASSERT_EQ(dense.map.insert_scan(o, pts.data(), pts.size(), 3.0f), Status::kOk);
  ASSERT_EQ(hashed.map.block_count(), dense.map.block_count());
  for (std::uint32_t i = 0; i < dense.map.block_count(); ++i) {
    EXPECT_EQ(dense.map.block_key(i), hashed.map.block_key(i)) << i;
  }
}

TEST(LocalGrid, TheSimdKernelAllocatesTheBlocksThatGetUpdates) {
  // The hashed path and the scalar loop also allocate a block that a cut ray only enters with its
  // last step (no update); the SIMD kernel allocates exactly the blocks with updates, in grid
  // order.
  test::OwnedMap hashed(grid_config(0.0f));
  test::OwnedMap simd(grid_config(3.0f));
  Rng rng(79);
  const Eigen::Vector3f o(0.3f, -0.2f, 0.1f);
  const std::vector<Eigen::Vector3f> pts = random_points(rng, o, 400, 4.0f);
  ASSERT_EQ(hashed.map.insert_scan(o, pts.data(), pts.size(), 3.0f), Status::kOk);
  ASSERT_EQ(simd.map.insert_scan(o, pts.data(), pts.size(), 3.0f), Status::kOk);
  EXPECT_EQ(snapshot(simd.map), snapshot(hashed.map));
  auto blocks_with_updates = [](const DynamicMap& m) {
    std::map<std::tuple<std::int32_t, std::int32_t, std::int32_t>, int> out;
    m.for_each_known_voxel([&](const VoxelKey& k, const Voxel&) {
      ++out[{k.x >> 3, k.y >> 3, k.z >> 3}];
    });
    return out;
  };
  EXPECT_EQ(blocks_with_updates(simd.map), blocks_with_updates(hashed.map));
  EXPECT_LE(simd.map.block_count(), hashed.map.block_count());
}

TEST(LocalGrid, FullPoolGivesCapacityAndCountsEachLostVoxelOnce) {
  MapConfig c = grid_config(3.0f);
  c.block_capacity = 1;
  test::OwnedMap om(c);
  // Voxels 1..29 on x get a miss, 30 a hit; only the origin's block (x = 0..7) fits: 7 misses
  // land, 22 misses and the hit are lost. Twice the same ray loses each voxel once per scan.
  const Eigen::Vector3f o = test::centre({1, 1, 1}, 0.1f);
  const Eigen::Vector3f p[2] = {test::centre({30, 1, 1}, 0.1f), test::centre({30, 1, 1}, 0.1f)};
  EXPECT_EQ(om.map.insert_scan(o, p, 2, 10.0f), Status::kCapacity);
  const MapStats s = om.map.stats();
  EXPECT_EQ(s.dropped_updates, 23u);
  EXPECT_EQ(s.known_voxels, 7u);
  EXPECT_EQ(s.blocks_used, 1u);
  EXPECT_EQ(om.map.state({7, 1, 1}), VoxelState::kFree);
  EXPECT_EQ(om.map.state({8, 1, 1}), VoxelState::kUnknown);
  // The next scan inside the pool works as usual.
  const Eigen::Vector3f q = test::centre({6, 1, 1}, 0.1f);
  EXPECT_EQ(om.map.insert_scan(o, &q, 1, 10.0f), Status::kOk);
  EXPECT_EQ(om.map.state({6, 1, 1}), VoxelState::kOccupied);
}

TEST(LocalGrid, InsertAllocatesNothing) {
  test::OwnedMap om(grid_config(2.0f));
  Rng rng(76);
  const Eigen::Vector3f o(0.1f, 0.2f, 0.3f);
  const std::vector<Eigen::Vector3f> pts = random_points(rng, o, 500, 3.0f);
  revisit::test::AllocationScope scope;
  ASSERT_EQ(om.map.begin_session(), Status::kOk);
  ASSERT_EQ(om.map.insert_scan(o, pts.data(), pts.size(), 2.0f), Status::kOk);
  ASSERT_EQ(om.map.insert_scan(o, pts.data(), pts.size(), 4.0f), Status::kOk);  // split
  ASSERT_EQ(om.map.end_session(), Status::kOk);
  EXPECT_EQ(scope.count(), 0u);
  EXPECT_GT(om.map.stats().known_voxels, 0u);
}

TEST(LocalGrid, BadRangesAreRejected) {
  for (float r : {-1.0f, std::nanf(""), INFINITY, 1e30f}) {
    EXPECT_EQ(DynamicMap::required_bytes(grid_config(r)), 0u) << r;
    std::vector<std::uint8_t> buffer(1 << 20);
    DynamicMap m;
    EXPECT_EQ(m.init(grid_config(r), buffer.data(), buffer.size()), Status::kInvalidArgument) << r;
  }
}

TEST(LocalGrid, GridMemoryIsCountedInBytesInUse) {
  test::OwnedMap plain(grid_config(0.0f));
  test::OwnedMap dense(grid_config(2.0f));
  // 2 m at 0.1 m: h = 21 voxels, 2 * 3 + 1 = 7 blocks per edge, 343 blocks of 133 bytes, the
  // flush's row of 7 blocks' miss words (448 bytes), the spare line that waiting lanes mark (64
  // bytes), and the SIMD kernels' queue (room for 256 + 8 rays of 10 values of 8 bytes) and
  // their 16 lanes (11 values of 8 bytes each: two AVX-512 registers' worth, the first 4 for
  // AVX2).
  const std::size_t grid = 343u * 133u + 7u * 64u + 64u + 264u * 80u + 16u * 11u * 8u;
  EXPECT_EQ(dense.map.stats().bytes_in_use - plain.map.stats().bytes_in_use, grid);
  EXPECT_EQ(
      DynamicMap::required_bytes(grid_config(2.0f)) - DynamicMap::required_bytes(grid_config(0.0f)),
      grid);
}

}  // namespace
}  // namespace revisit::map
