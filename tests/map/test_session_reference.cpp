// Sessions against a slow reference: random scans in random sessions (and some outside any
// session); every voxel's log-odds, last session and four counters must match exactly.
#include <gtest/gtest.h>

#include <algorithm>
#include <array>
#include <cmath>
#include <map>
#include <set>
#include <vector>

#include "core/common/rng.hpp"
#include "core/map/voxel_ray.hpp"
#include "tests/map/map_test_util.hpp"

namespace revisit::map {
namespace {

using Key = std::array<std::int32_t, 3>;

struct RefVoxel {
  bool known = false;
  std::int32_t lo = 0;
  std::uint32_t last_session = 0;
  VoxelState start = VoxelState::kUnknown;
  std::uint32_t n[4] = {0, 0, 0, 0};  // n_free, n_fo, n_occ, n_of
};

VoxelState state_of(const RefVoxel& v) {
  return !v.known ? VoxelState::kUnknown : (v.lo >= 0 ? VoxelState::kOccupied : VoxelState::kFree);
}

class ReferenceSessions {
 public:
  ReferenceSessions(float res, const FixedLogOdds& f)
      : inv_res_(1.0 / static_cast<double>(res)), f_(f) {}

  void begin() {
    ++session_;
    open_ = true;
  }
  void end() {
    for (auto& [k, v] : voxels_) {
      if (v.last_session != session_) continue;
      const VoxelState now = state_of(v);
      if (v.start == VoxelState::kFree) {
        ++v.n[0];
        if (now == VoxelState::kOccupied) ++v.n[1];
      } else if (v.start == VoxelState::kOccupied) {
        ++v.n[2];
        if (now == VoxelState::kFree) ++v.n[3];
      } else {
        continue;
      }
      if (v.n[0] >= kVisitCounterMax || v.n[1] >= kSwitchCounterMax || v.n[2] >= kVisitCounterMax ||
          v.n[3] >= kSwitchCounterMax) {
        for (std::uint32_t& c : v.n) c /= 2;
      }
    }
    open_ = false;
  }
  void insert(const Eigen::Vector3f& o, const std::vector<Eigen::Vector3f>& pts, float max_range) {
    std::set<Key> free_keys;
    std::set<Key> occupied;
    const double a[3] = {o.x() * inv_res_, o.y() * inv_res_, o.z() * inv_res_};
    for (const Eigen::Vector3f& p : pts) {
      const Eigen::Vector3f d = p - o;
      const float dist = std::sqrt(d.x() * d.x() + d.y() * d.y() + d.z() * d.z());
      const bool within = dist <= max_range;
      const Eigen::Vector3f e = within ? p
                                       : Eigen::Vector3f(o.x() + d.x() / dist * max_range,
                                                         o.y() + d.y() / dist * max_range,
                                                         o.z() + d.z() / dist * max_range);
      const double b[3] = {e.x() * inv_res_, e.y() * inv_res_, e.z() * inv_res_};
      VoxelRay ray(a, b);
      while (ray.remaining() > 0) {
        free_keys.insert({ray.key()[0], ray.key()[1], ray.key()[2]});
        ray.step();
      }
      if (within) occupied.insert({ray.key()[0], ray.key()[1], ray.key()[2]});
    }
    for (const Key& k : free_keys) {
      if (!occupied.count(k)) update(k, f_.miss);
    }
    for (const Key& k : occupied) update(k, f_.hit);
  }
  const std::map<Key, RefVoxel>& voxels() const { return voxels_; }

 private:
  void update(const Key& k, std::int32_t delta) {
    RefVoxel& v = voxels_[k];
    if (open_ && v.last_session != session_) {
      v.start = state_of(v);
      v.last_session = session_;
    }
    v.lo = std::clamp((v.known ? v.lo : 0) + delta, f_.min, f_.max);
    v.known = true;
  }
  double inv_res_;
  FixedLogOdds f_;
  std::uint32_t session_ = 0;
  bool open_ = false;
  std::map<Key, RefVoxel> voxels_;
};

TEST(SessionReference, RandomSessionsMatchTheReferenceExactly) {
  test::OwnedMap om(test::small_config(0.1f, OccupancyParams::fast_preset()));
  DynamicMap& m = om.map;
  ReferenceSessions ref(0.1f, m.fixed_log_odds());
  Rng rng(71);
  // A small room so that voxels flip often; boxes that move between sessions.
  for (int s = 0; s < 40; ++s) {
    const bool in_session = s % 7 != 3;
    if (in_session) {
      ASSERT_EQ(m.begin_session(), Status::kOk);
      ref.begin();
    }
    const int scans = 1 + static_cast<int>(rng.below(3));
    for (int i = 0; i < scans; ++i) {
      const Eigen::Vector3f o(rng.uniform(-0.3f, 0.3f), rng.uniform(-0.3f, 0.3f),
                              rng.uniform(-0.2f, 0.2f));
      std::vector<Eigen::Vector3f> pts;
      for (int j = 0; j < 150; ++j) {
        const float r = rng.uniform(0.3f, 1.2f);
        const Eigen::Vector3f dir(rng.uniform(-1, 1), rng.uniform(-1, 1), rng.uniform(-1, 1));
        pts.push_back(o + dir.normalized() * r);
      }
      ASSERT_EQ(m.insert_scan(o, pts.data(), pts.size(), 1.0f), Status::kOk);
      ref.insert(o, pts, 1.0f);
    }
    if (in_session) {
      ASSERT_EQ(m.end_session(), Status::kOk);
      ref.end();
    }
  }
  std::size_t with_counts = 0;
  for (const auto& [k, rv] : ref.voxels()) {
    const Voxel* v = m.find_voxel(VoxelKey{k[0], k[1], k[2]});
    ASSERT_NE(v, nullptr);
    ASSERT_EQ(log_odds(*v), rv.lo);
    ASSERT_EQ(last_session(*v), rv.last_session);
    ASSERT_EQ(n_free(*v), rv.n[0]);
    ASSERT_EQ(n_fo(*v), rv.n[1]);
    ASSERT_EQ(n_occ(*v), rv.n[2]);
    ASSERT_EQ(n_of(*v), rv.n[3]);
    with_counts += (rv.n[1] + rv.n[3]) > 0;
  }
  EXPECT_EQ(m.stats().known_voxels, ref.voxels().size());
  EXPECT_GT(with_counts, 10u);  // the script really produced transitions
}

}  // namespace
}  // namespace revisit::map
