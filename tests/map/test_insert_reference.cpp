// insert_scan against a slow reference map with OctoMap's insertPointCloud(discretize=false)
// semantics: per scan a free key set (every ray voxel but the last) and an occupied key set (end
// voxels of points within range), occupied removed from free, then one update per key.
#include <gtest/gtest.h>

#include <array>
#include <cmath>
#include <set>
#include <unordered_map>
#include <vector>

#include "core/common/rng.hpp"
#include "core/map/voxel_ray.hpp"
#include "tests/map/map_test_util.hpp"

namespace revisit::map {
namespace {

using Key = std::array<std::int32_t, 3>;
struct KeyHash {
  std::size_t operator()(const Key& k) const {
    return std::hash<std::int64_t>()((std::int64_t{k[0]} * 73856093) ^
                                     (std::int64_t{k[1]} * 19349663) ^
                                     (std::int64_t{k[2]} * 83492791));
  }
};

class ReferenceMap {
 public:
  ReferenceMap(float res, const FixedLogOdds& f)
      : inv_res_(1.0 / static_cast<double>(res)), f_(f) {}

  void insert(const Eigen::Vector3f& o, const std::vector<Eigen::Vector3f>& points,
              float max_range) {
    std::set<Key> free_keys;
    std::set<Key> occupied_keys;
    const double a[3] = {o.x() * inv_res_, o.y() * inv_res_, o.z() * inv_res_};
    for (const Eigen::Vector3f& p : points) {
      if (!p.allFinite()) continue;
      const Eigen::Vector3f d = p - o;
      if (d.x() == 0.0f && d.y() == 0.0f && d.z() == 0.0f) continue;
      const float dist = std::sqrt(d.x() * d.x() + d.y() * d.y() + d.z() * d.z());
      const bool within = dist <= max_range;
      const Eigen::Vector3f end = within ? p
                                         : Eigen::Vector3f(o.x() + d.x() / dist * max_range,
                                                           o.y() + d.y() / dist * max_range,
                                                           o.z() + d.z() / dist * max_range);
      const double b[3] = {end.x() * inv_res_, end.y() * inv_res_, end.z() * inv_res_};
      VoxelRay ray(a, b);
      while (ray.remaining() > 0) {
        free_keys.insert({ray.key()[0], ray.key()[1], ray.key()[2]});
        ray.step();
      }
      if (within) occupied_keys.insert({ray.key()[0], ray.key()[1], ray.key()[2]});
    }
    for (const Key& k : free_keys) {
      if (!occupied_keys.count(k)) update(k, f_.miss);
    }
    for (const Key& k : occupied_keys) update(k, f_.hit);
  }

  const std::unordered_map<Key, std::int32_t, KeyHash>& log_odds() const { return lo_; }

 private:
  void update(const Key& k, std::int32_t delta) {
    auto it = lo_.emplace(k, 0).first;
    it->second = std::min(f_.max, std::max(f_.min, it->second + delta));
  }
  double inv_res_;
  FixedLogOdds f_;
  std::unordered_map<Key, std::int32_t, KeyHash> lo_;
};

std::vector<Eigen::Vector3f> random_scan(Rng& rng, const Eigen::Vector3f& o, int n, float reach) {
  std::vector<Eigen::Vector3f> pts;
  for (int i = 0; i < n; ++i) {
    Eigen::Vector3f d(rng.uniform(-1.0f, 1.0f), rng.uniform(-1.0f, 1.0f), rng.uniform(-1.0f, 1.0f));
    pts.push_back(o + d * reach);
  }
  // Rays that stay in the origin voxel, and a repeated point.
  pts.push_back(o + Eigen::Vector3f(0.001f, 0.0f, 0.0f));
  pts.push_back(pts.front());
  return pts;
}

void expect_same(const DynamicMap& m, const ReferenceMap& ref) {
  for (const auto& [k, lo] : ref.log_odds()) {
    const Voxel* v = m.find_voxel(VoxelKey{k[0], k[1], k[2]});
    ASSERT_NE(v, nullptr) << k[0] << "," << k[1] << "," << k[2];
    ASSERT_EQ(log_odds(*v), lo) << k[0] << "," << k[1] << "," << k[2];
  }
  std::size_t known = 0;
  m.for_each_known_voxel([&](const VoxelKey& k, const Voxel&) {
    ++known;
    EXPECT_TRUE(ref.log_odds().count({k.x, k.y, k.z})) << k.x << "," << k.y << "," << k.z;
  });
  EXPECT_EQ(known, ref.log_odds().size());
  EXPECT_EQ(m.stats().known_voxels, ref.log_odds().size());
}

void run_random_scans(const OccupancyParams& params, std::uint64_t seed,
                      float local_range_m = 0.0f) {
  MapConfig config = test::small_config(0.1f, params);
  config.local_range_m = local_range_m;
  test::OwnedMap om(config);
  ASSERT_EQ(om.init_status, Status::kOk);
  ReferenceMap ref(0.1f, om.map.fixed_log_odds());
  Rng rng(seed);
  for (int scan = 0; scan < 25; ++scan) {
    const Eigen::Vector3f o(rng.uniform(-1.0f, 1.0f), rng.uniform(-1.0f, 1.0f),
                            rng.uniform(-0.5f, 0.5f));
    const std::vector<Eigen::Vector3f> pts = random_scan(rng, o, 300, 2.5f);
    ASSERT_EQ(om.map.insert_scan(o, pts.data(), pts.size(), 2.0f), Status::kOk);
    ref.insert(o, pts, 2.0f);
  }
  expect_same(om.map, ref);
}

TEST(InsertScan, MatchesReferenceMapOnRandomScansDefaultPreset) {
  run_random_scans(OccupancyParams::default_preset(), 21);
}

TEST(InsertScan, MatchesReferenceMapOnRandomScansFastPreset) {
  run_random_scans(OccupancyParams::fast_preset(), 22);
}

TEST(InsertScan, MatchesReferenceMapThroughTheDenseGrid) {
  run_random_scans(OccupancyParams::default_preset(), 21, 2.0f);
  run_random_scans(OccupancyParams::fast_preset(), 22, 2.0f);
}

TEST(InsertScan, MatchesReferenceMapWithFlatPackedPoints) {
  // Hashed path, and the dense grid (whose SIMD set-ups read the floats eight points at a time;
  // 205 points leave five for the padded last read).
  for (const float local_range_m : {0.0f, 1.0f}) {
    MapConfig config = test::small_config(0.05f);
    config.local_range_m = local_range_m;
    test::OwnedMap om(config);
    ReferenceMap ref(0.05f, om.map.fixed_log_odds());
    Rng rng(23);
    for (int scan = 0; scan < 10; ++scan) {
      const Eigen::Vector3f o(rng.uniform(-3.0f, -2.0f), rng.uniform(-1.0f, 1.0f), 0.3f);
      const std::vector<Eigen::Vector3f> pts = random_scan(rng, o, 203, 1.2f);
      std::vector<float> flat;
      for (const auto& p : pts) flat.insert(flat.end(), {p.x(), p.y(), p.z()});
      const float origin[3] = {o.x(), o.y(), o.z()};
      ASSERT_EQ(om.map.insert_scan(origin, flat.data(), pts.size(), 1.0f), Status::kOk);
      ref.insert(o, pts, 1.0f);
    }
    expect_same(om.map, ref);
    EXPECT_EQ(om.map.stats().local_rays,
              local_range_m > 0.0f ? om.map.stats().points_inserted : 0u);
  }
}

TEST(InsertScan, FarFromTheOriginOfCoordinates) {
  // Keys near +-2^20 at 1 cm: about +-10.4 km.
  test::OwnedMap om(test::small_config(0.01f));
  ReferenceMap ref(0.01f, om.map.fixed_log_odds());
  Rng rng(24);
  for (float sign : {1.0f, -1.0f}) {
    const Eigen::Vector3f o(sign * 10480.0f, -sign * 10480.0f, sign * 10480.0f);
    const std::vector<Eigen::Vector3f> pts = random_scan(rng, o, 200, 0.3f);
    ASSERT_EQ(om.map.insert_scan(o, pts.data(), pts.size(), 0.25f), Status::kOk);
    ref.insert(o, pts, 0.25f);
  }
  expect_same(om.map, ref);
}

TEST(InsertScan, HitWinsOverMissWithinOneScan) {
  test::OwnedMap om(test::small_config());
  DynamicMap& m = om.map;
  // Ray 1 ends in voxel (5,0,0); ray 2 passes through it to (9,0,0).
  const Eigen::Vector3f o = test::centre({0, 0, 0}, 0.1f);
  const Eigen::Vector3f pts[2] = {test::centre({5, 0, 0}, 0.1f), test::centre({9, 0, 0}, 0.1f)};
  ASSERT_EQ(m.insert_scan(o, pts, 2, 10.0f), Status::kOk);
  EXPECT_EQ(log_odds(*m.find_voxel({5, 0, 0})), m.fixed_log_odds().hit);
  EXPECT_EQ(log_odds(*m.find_voxel({4, 0, 0})), m.fixed_log_odds().miss);  // once, not twice
  EXPECT_EQ(log_odds(*m.find_voxel({9, 0, 0})), m.fixed_log_odds().hit);
}

TEST(InsertScan, PointBeyondMaxRangeGivesMissesUpToTheCutAndNoHit) {
  test::OwnedMap om(test::small_config());
  DynamicMap& m = om.map;
  const Eigen::Vector3f o(0.05f, 0.05f, 0.05f);
  const Eigen::Vector3f p(2.05f, 0.05f, 0.05f);  // 2 m away, max range 0.5 m -> cut at x = 0.55
  ASSERT_EQ(m.insert_scan(o, &p, 1, 0.5f), Status::kOk);
  for (std::int32_t x = 0; x < 5; ++x) EXPECT_EQ(m.state({x, 0, 0}), VoxelState::kFree) << x;
  EXPECT_EQ(m.state({5, 0, 0}), VoxelState::kUnknown);  // the cut voxel, as in OctoMap
  EXPECT_EQ(m.state({20, 0, 0}), VoxelState::kUnknown);
  EXPECT_EQ(m.stats().known_voxels, 5u);
}

TEST(InsertScan, StampsObservedVoxelsWithTheSession) {
  test::OwnedMap om(test::small_config());
  DynamicMap& m = om.map;
  ASSERT_EQ(m.begin_session(), Status::kOk);
  ASSERT_EQ(m.begin_session(), Status::kWrongState);
  ASSERT_EQ(test::observe_hit(m, {3, 1, 1}), Status::kOk);
  m.for_each_known_voxel(
      [&](const VoxelKey&, const Voxel& v) { EXPECT_EQ(last_session(v), m.current_session()); });
  EXPECT_TRUE(m.info({3, 1, 1}).observed_in_current_session);
  EXPECT_FALSE(m.info({30, 1, 1}).observed_in_current_session);
}

}  // namespace
}  // namespace revisit::map
