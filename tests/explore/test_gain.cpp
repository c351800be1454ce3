// GainEvaluator: hand-built maps with known answers, and the best yaw against brute force.
#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>
#include <map>
#include <set>
#include <tuple>
#include <vector>

#include "core/common/rng.hpp"
#include "core/explore/gain.hpp"
#include "tests/explore/owned_gain.hpp"
#include "tests/explore/test_map.hpp"
#include "tests/support/alloc_counter.hpp"

namespace revisit::explore {
namespace {

using map::VoxelKey;
using test::HandMap;

constexpr float kPi = 3.14159265358979f;

using test::Evaluator;

GainConfig only(bool unknown, bool dynamic, bool revisit) {
  GainConfig c;
  c.unknown_on = unknown;
  c.dynamic_on = dynamic;
  c.revisit_on = revisit;
  return c;
}

// Robot at the centre of voxel (0,0,0), which is free and seen in the open session.
constexpr plan::Vec3f kCentre{0.05f, 0.05f, 0.05f};

void fill_seen_box(HandMap& m, int lo, int hi, int zlo, int zhi, bool occupied) {
  for (int x = lo; x <= hi; ++x)
    for (int y = lo; y <= hi; ++y)
      for (int z = zlo; z <= zhi; ++z) m.set({x, y, z}, occupied, m.open_session());
}

// Every neighbour of the origin voxel occupied with p_of = (n_of+1)/(n_occ+2).
HandMap cavity(std::uint32_t last_session, std::uint32_t n_occ, std::uint32_t n_of) {
  HandMap m;
  m.set_session(10, true);
  for (int x = -1; x <= 1; ++x)
    for (int y = -1; y <= 1; ++y)
      for (int z = -1; z <= 1; ++z) m.set({x, y, z}, true, last_session, 0, 0, n_occ, n_of);
  m.set({0, 0, 0}, false, 10);
  return m;
}

TEST(Gain, ConfigRejectsBinsWiderThanTenDegrees) {
  GainConfig c;
  c.yaw_bins = 35;
  EXPECT_EQ(GainEvaluator::required_bytes(c, 0.1f), 0u);
  std::vector<unsigned char> buf(1 << 20);
  MemoryArena arena(buf.data(), buf.size());
  GainEvaluator g;
  EXPECT_EQ(g.init(c, 0.1f, arena), Status::kInvalidArgument);
}

TEST(Gain, WindowCoversTheHorizontalFov) {
  Evaluator e{GainConfig{}};
  ASSERT_EQ(e.status, Status::kOk);
  EXPECT_EQ(e.gain.window_bins(), 23u);  // 23 x 5 deg = 115 deg
  EXPECT_EQ(e.gain.ray_count(), 72u * 7u);
}

// The level and tilted rays (|elevation| <= 30 deg) from a voxel centre all leave it through
// one of its four side faces, so the cavity's side neighbours are the only voxels seen:
// +x first by bin 0, +y by bin 9, -x by bin 27, -y by bin 45. A 115 deg window holds two.
TEST(Gain, OccupiedDynamicVoxelCountsPofWithDepthOneVoxel) {
  Evaluator e{only(true, true, false)};
  HandMap m = cavity(3, 2, 0);  // p_of = 1/4
  GainResult r;
  ASSERT_EQ(e.gain.evaluate(m, kCentre, &r), Status::kOk);
  EXPECT_FLOAT_EQ(r.gain, 2.0f * 0.25f);
  float total = 0.0f;
  for (std::uint32_t b = 0; b < 72; ++b) total += e.gain.bin_gains()[b];
  EXPECT_FLOAT_EQ(total, 4.0f * 0.25f);
  EXPECT_FLOAT_EQ(e.gain.bin_gains()[0], 0.25f);
  EXPECT_FLOAT_EQ(e.gain.bin_gains()[9], 0.25f);
  EXPECT_FLOAT_EQ(e.gain.bin_gains()[27], 0.25f);
  EXPECT_FLOAT_EQ(e.gain.bin_gains()[45], 0.25f);
}

TEST(Gain, RevisitTermIsTheSigmoidOfSessionsSinceSeen) {
  Evaluator e{only(false, false, true)};
  HandMap m = cavity(4, 2, 0);  // last seen 6 sessions before session 10
  GainResult r;
  ASSERT_EQ(e.gain.evaluate(m, kCentre, &r), Status::kOk);
  const float sigma6 = 1.0f / (1.0f + std::exp(-0.5f * (6.0f - 6.0f)));
  EXPECT_FLOAT_EQ(e.gain.sigmoid(6), sigma6);
  EXPECT_FLOAT_EQ(r.gain, 2.0f * sigma6);
}

TEST(Gain, OccludedUnknownSpaceContributesNothing) {
  Evaluator e{GainConfig{}};
  HandMap m = cavity(10, 2, 0);  // walls seen in the open session; unknown beyond them
  GainResult r;
  ASSERT_EQ(e.gain.evaluate(m, kCentre, &r), Status::kOk);
  EXPECT_EQ(r.gain, 0.0f);
}

// Side neighbours unknown, everything else around occupied and seen now: 4 unknown voxels.
TEST(Gain, UnknownVoxelsCountOnceEach) {
  Evaluator e{GainConfig{}};
  HandMap m;
  m.set_session(10, true);
  fill_seen_box(m, -2, 2, -2, 2, true);
  m.set({0, 0, 0}, false, 10);
  const VoxelKey sides[4] = {{1, 0, 0}, {0, 1, 0}, {-1, 0, 0}, {0, -1, 0}};
  for (const VoxelKey& k : sides) {
    m.set_unknown(k);
  }
  GainResult r;
  ASSERT_EQ(e.gain.evaluate(m, kCentre, &r), Status::kOk);
  EXPECT_FLOAT_EQ(r.gain, 2.0f);
}

TEST(Gain, VoxelsSeenInTheOpenSessionContributeNothing) {
  Evaluator e{GainConfig{}};
  HandMap m = cavity(10, 0, 0);  // p_of 1/2, but seen in session 10, which is open
  GainResult r;
  ASSERT_EQ(e.gain.evaluate(m, kCentre, &r), Status::kOk);
  EXPECT_EQ(r.gain, 0.0f);
  m.set_session(10, false);  // session closed: the same voxels count again
  ASSERT_EQ(e.gain.evaluate(m, kCentre, &r), Status::kOk);
  EXPECT_GT(r.gain, 0.0f);
}

// A one-voxel tube along +x: free voxels 1..6 (p_fo 1/2), then an occupied end voxel (p_of 1/2);
// everything else occupied and seen now. Only the level +-2.5 deg rays reach the end; the free
// voxels within 4 steps before it carry no dynamic term.
HandMap tube() {
  HandMap m;
  m.set_session(10, true);
  for (int x = -3; x <= 10; ++x)
    for (int y = -3; y <= 3; ++y)
      for (int z = -3; z <= 3; ++z) m.set({x, y, z}, true, 10);
  m.set({0, 0, 0}, false, 10);
  for (int x = 1; x <= 6; ++x) m.set({x, 0, 0}, false, 5);
  m.set({7, 0, 0}, true, 5);
  return m;
}

TEST(Gain, DynamicFreeVoxelsNextToAWallAreSkipped) {
  const float phi = 0.1f / 7.0f;
  HandMap m = tube();
  GainResult r;
  Evaluator inflated{only(false, true, false)};
  ASSERT_EQ(inflated.gain.evaluate(m, kCentre, &r), Status::kOk);
  EXPECT_NEAR(r.gain, 2.0f * phi * 0.5f + 0.5f, 1e-6f);  // voxels 1, 2 and the end voxel
  GainConfig c = only(false, true, false);
  c.inflation_steps = 0;
  Evaluator plain{c};
  ASSERT_EQ(plain.gain.evaluate(m, kCentre, &r), Status::kOk);
  EXPECT_NEAR(r.gain, 6.0f * phi * 0.5f + 0.5f, 1e-6f);
}

// With the gate, voxels that were never seen to change carry no dynamic term, whatever p says.
TEST(Gain, GatedDynamicTermCountsOnlyVoxelsSeenToChange) {
  const float phi = 0.1f / 7.0f;
  HandMap m = tube();  // all counters zero: p_fo = p_of = 1/2 from the prior alone
  GainConfig c = only(false, true, false);
  c.dynamic_min_changes = 1;
  Evaluator gated{c};
  GainResult r;
  ASSERT_EQ(gated.gain.evaluate(m, kCentre, &r), Status::kOk);
  EXPECT_EQ(r.gain, 0.0f);
  m.set({1, 0, 0}, false, 5, 2, 1, 0, 0);  // one free->occupied in 2: p_fo 2/4
  m.set({7, 0, 0}, true, 5, 0, 0, 2, 1);   // one occupied->free in 2: p_of 2/4
  ASSERT_EQ(gated.gain.evaluate(m, kCentre, &r), Status::kOk);
  EXPECT_NEAR(r.gain, phi * 0.5f + 0.5f, 1e-6f);
}

// A dynamic occupied voxel 0.8 m ahead, in block (1,0,0), reached by the two level rays nearest
// +x (p_of 1/2, counted once). Once any voxel of its block is seen in the open session, it
// counts as checked and gives nothing; with the rule off it still counts.
TEST(Gain, OncePerBlockSkipsBlocksSeenInTheOpenSession) {
  HandMap m;
  m.set_session(10, true);
  m.set({0, 0, 0}, false, 10);
  m.set({8, 0, 0}, true, 5);
  GainConfig c = only(false, true, false);
  c.dynamic_once_per_block = true;
  Evaluator once{c};
  c.dynamic_once_per_block = false;
  Evaluator always{c};
  GainResult r;
  ASSERT_EQ(once.gain.evaluate(m, kCentre, &r), Status::kOk);
  EXPECT_FLOAT_EQ(r.gain, 0.5f);
  m.set({15, 7, 7}, false, 10);  // same block, seen now, on no ray's way to the voxel
  ASSERT_EQ(once.gain.evaluate(m, kCentre, &r), Status::kOk);
  EXPECT_EQ(r.gain, 0.0f);
  ASSERT_EQ(always.gain.evaluate(m, kCentre, &r), Status::kOk);
  EXPECT_FLOAT_EQ(r.gain, 0.5f);
}

TEST(Gain, RejectsPositionsOutsideTheBounds) {
  GainConfig c;
  c.bounds = plan::Aabb{{-1, -1, -1}, {1, 1, 1}};
  Evaluator e{c};
  HandMap m;
  GainResult r;
  EXPECT_EQ(e.gain.evaluate(m, plan::Vec3f{2, 0, 0}, &r), Status::kOutOfBounds);
  EXPECT_EQ(e.gain.evaluate(m, plan::Vec3f{NAN, 0, 0}, &r), Status::kOutOfBounds);
  EXPECT_EQ(r.gain, 0.0f);
}

TEST(Gain, BoundsStopRays) {
  GainConfig c = only(true, false, false);
  c.bounds = plan::Aabb{{-0.5f, -0.5f, -0.5f}, {0.5f, 0.5f, 0.5f}};
  Evaluator e{c};
  HandMap m;
  GainResult r;
  ASSERT_EQ(e.gain.evaluate(m, kCentre, &r), Status::kOk);
  float total = 0.0f;
  for (std::uint32_t b = 0; b < 72; ++b) total += e.gain.bin_gains()[b];
  EXPECT_GT(total, 0.0f);
  EXPECT_LE(total, 1000.0f);  // at most the 10 x 10 x 10 voxels inside the bounds
}

// ---- brute force references ----

// Voxels a ray enters before `range` (fine sampling; obviously correct, slow).
std::vector<VoxelKey> ray_voxels(const plan::Vec3f& o, const float d[3], float range, float res) {
  static std::map<std::vector<float>, std::vector<VoxelKey>> memo;  // rays repeat across views
  const std::vector<float> memo_key{o.x, o.y, o.z, d[0], d[1], d[2], range, res};
  if (auto it = memo.find(memo_key); it != memo.end()) return it->second;
  std::vector<VoxelKey>& out = memo[memo_key];
  const double step = double(res) * 1e-3;
  for (long i = 0;; ++i) {
    const double t = double(i) * step;
    if (t >= double(range)) break;
    const VoxelKey k{static_cast<int>(std::floor((double(o.x) + double(d[0]) * t) / double(res))),
                     static_cast<int>(std::floor((double(o.y) + double(d[1]) * t) / double(res))),
                     static_cast<int>(std::floor((double(o.z) + double(d[2]) * t) / double(res)))};
    if (out.empty() || out.back() != k) out.push_back(k);
  }
  return out;
}

// Whether k's block had any voxel observed in the open session
// (GainConfig::dynamic_once_per_block).
bool block_checked(const HandMap& m, const GainConfig& c, const VoxelKey& k) {
  if (!c.dynamic_once_per_block || m.open_session() == 0) return false;
  const map::Voxel* b = m.block(map::block_of(k));
  if (b == nullptr) return false;
  for (std::uint32_t i = 0; i < map::kBlockVoxels; ++i) {
    if (map::last_session(b[i]) == m.open_session()) return true;
  }
  return false;
}

// The centre of the voxel that holds p: where the evaluator's rays leave from.
plan::Vec3f voxel_centre(const plan::Vec3f& p, float res) {
  return {(std::floor(p.x / res) + 0.5f) * res, (std::floor(p.y / res) + 0.5f) * res,
          (std::floor(p.z / res) + 0.5f) * res};
}

// Gain of one view (yaw window starting at `first`) computed directly from the formula, with the
// rays leaving from the centre of p's voxel.
float reference_view_gain(const HandMap& m, const GainConfig& c, const plan::Vec3f& p,
                          std::uint32_t first, std::uint32_t window) {
  const plan::Vec3f o = voxel_centre(p, m.resolution_m());
  std::set<std::tuple<int, int, int>> seen;
  std::set<std::tuple<int, int, int>> dynamic_counted;
  float total = 0.0f;
  const float phi = m.resolution_m() / c.range_m;
  const std::uint32_t open = m.open_session();
  for (std::uint32_t i = 0; i < window; ++i) {
    const std::uint32_t bin = (first + i) % c.yaw_bins;
    for (std::uint32_t col = 0; col < c.rays_per_bin; ++col) {
      for (std::uint32_t row = 0; row < c.ray_rows; ++row) {
        const float yaw = (bin + (col + 0.5f) / c.rays_per_bin) * 2.0f * kPi / c.yaw_bins;
        const float el =
            c.ray_rows > 1 ? -0.5f * c.vfov_rad + c.vfov_rad * row / (c.ray_rows - 1) : 0.0f;
        const float d[3] = {std::cos(el) * std::cos(yaw), std::cos(el) * std::sin(yaw),
                            std::sin(el)};
        std::vector<std::pair<VoxelKey, float>> dyn;  // free voxels' dynamic terms, in ray order
        bool hit = false;
        for (const VoxelKey& k : ray_voxels(o, d, c.range_m, m.resolution_m())) {
          const bool fresh = seen.insert({k.x, k.y, k.z}).second;
          const map::Voxel& v = m.get(k);
          const bool occupied = map::state_of(v) == map::VoxelState::kOccupied;
          float dy = 0.0f;
          if (!map::is_known(v)) {
            if (fresh && c.unknown_on) total += c.w_unknown;
          } else if (!(open != 0 && map::last_session(v) == open)) {
            const float since = float(m.current_session() - map::last_session(v));
            if (fresh && c.revisit_on) {
              total += c.w_revisit / (1.0f + std::exp(-c.sigmoid_a * (since - c.sigmoid_b)));
            }
            if (c.dynamic_on && !block_checked(m, c, k) &&
                map::n_fo(v) + map::n_of(v) >= c.dynamic_min_changes) {
              if (occupied && fresh) total += c.w_dynamic * map::p_of(v);
              if (!occupied) dy = c.w_dynamic * phi * map::p_fo(v);
            }
          }
          if (occupied) {
            hit = true;
            break;
          }
          dyn.push_back({k, dy});
        }
        const std::size_t skip = hit ? std::min<std::size_t>(dyn.size(), c.inflation_steps) : 0;
        for (std::size_t j = 0; j + skip < dyn.size(); ++j) {
          const VoxelKey& k = dyn[j].first;
          if (dyn[j].second != 0.0f && dynamic_counted.insert({k.x, k.y, k.z}).second) {
            total += dyn[j].second;
          }
        }
      }
    }
  }
  return total;
}

// A room of random known voxels (random counters, stamps) around a near field that was seen in
// the open session, so that no voxel a view could share with another view carries gain.
HandMap random_room(std::uint32_t seed) {
  HandMap m;
  m.set_session(20, true);
  Rng rng(seed);
  for (int x = -40; x <= 40; ++x) {
    for (int y = -40; y <= 40; ++y) {
      for (int z = -10; z <= 10; ++z) {
        const float r = std::sqrt(float(x * x + y * y + z * z)) * 0.1f;
        if (r < 3.0f) {
          m.set({x, y, z}, false, 20);
          continue;
        }
        const float u = rng.uniform01();
        if (u < 0.2f) continue;  // unknown
        const bool occ = u > 0.985f;
        m.set({x, y, z}, occ, 1 + rng.below(19), rng.below(20), rng.below(5), rng.below(20),
              rng.below(5));
      }
    }
  }
  return m;
}

TEST(Gain, BestYawMatchesBruteForceOverAllYaws) {
  GainConfig c;
  c.range_m = 4.5f;
  c.ray_rows = 3;
  Evaluator e{c};
  for (std::uint32_t seed = 1; seed <= 2; ++seed) {
    HandMap m = random_room(seed);
    const plan::Vec3f p{0.05f + 0.013f * seed, 0.07f, 0.02f};
    GainResult r;
    ASSERT_EQ(e.gain.evaluate(m, p, &r), Status::kOk);
    float best = -1.0f;
    std::uint32_t best_first = 0;
    for (std::uint32_t s = 0; s < c.yaw_bins; ++s) {
      const float g = reference_view_gain(m, c, p, s, e.gain.window_bins());
      if (g > best + 1e-4f * best) {
        best = g;
        best_first = s;
      }
    }
    EXPECT_GT(best, 0.0f);
    EXPECT_NEAR(r.gain, best, 1e-3f * best) << "seed " << seed;
    EXPECT_NEAR(reference_view_gain(m, c, p, r.best_bin, e.gain.window_bins()), best, 1e-3f * best);
    (void)best_first;
  }
}

// The best window's gain by brute force over every first bin.
float reference_best_gain(const HandMap& m, const GainConfig& c, const plan::Vec3f& p,
                          std::uint32_t window) {
  float best = 0.0f;
  for (std::uint32_t s = 0; s < c.yaw_bins; ++s) {
    best = std::max(best, reference_view_gain(m, c, p, s, window));
  }
  return best;
}

TEST(Gain, GatedBestYawMatchesBruteForce) {
  GainConfig c = only(false, true, false);
  c.range_m = 4.5f;
  c.ray_rows = 3;
  c.dynamic_min_changes = 2;
  Evaluator e{c};
  HandMap m = random_room(1);
  const plan::Vec3f p{0.063f, 0.07f, 0.02f};  // as in BestYawMatchesBruteForceOverAllYaws
  GainResult r;
  ASSERT_EQ(e.gain.evaluate(m, p, &r), Status::kOk);
  const float best = reference_best_gain(m, c, p, e.gain.window_bins());
  EXPECT_GT(best, 0.0f);
  EXPECT_NEAR(r.gain, best, 1e-3f * best);
}

TEST(Gain, OncePerBlockBestYawMatchesBruteForce) {
  GainConfig c = only(false, true, false);
  c.range_m = 4.5f;
  c.ray_rows = 3;
  c.dynamic_once_per_block = true;
  Evaluator e{c};
  HandMap m = random_room(6);  // the open session's voxels lie within 3 m: their blocks drop out
  const plan::Vec3f p{0.081f, 0.07f, 0.02f};
  GainResult r;
  ASSERT_EQ(e.gain.evaluate(m, p, &r), Status::kOk);
  const float best = reference_best_gain(m, c, p, e.gain.window_bins());
  EXPECT_GT(best, 0.0f);
  EXPECT_NEAR(r.gain, best, 1e-3f * best);
  c.dynamic_once_per_block = false;  // the rule drops the blocks that straddle 3 m
  Evaluator all{c};
  GainResult without;
  ASSERT_EQ(all.gain.evaluate(m, p, &without), Status::kOk);
  EXPECT_LT(r.gain, 0.99f * without.gain);
}

TEST(Gain, PrefixSumWindowEqualsDirectWindowSums) {
  GainConfig c;
  c.ray_rows = 3;
  Evaluator e{c};
  HandMap m = random_room(7);
  GainResult r;
  ASSERT_EQ(e.gain.evaluate(m, plan::Vec3f{0.3f, -0.2f, 0.1f}, &r), Status::kOk);
  const float* bins = e.gain.bin_gains();
  const std::uint32_t w = e.gain.window_bins();
  float best = -1.0f;
  for (std::uint32_t s = 0; s < c.yaw_bins; ++s) {
    float g = 0.0f;
    for (std::uint32_t i = 0; i < w; ++i) g += bins[(s + i) % c.yaw_bins];
    best = std::max(best, g);
  }
  EXPECT_NEAR(r.gain, best, 1e-4f * best);
  const float yaw_centre = (r.best_bin + 0.5f * w) * 2.0f * kPi / c.yaw_bins;
  EXPECT_NEAR(std::remainder(r.yaw_rad - yaw_centre, 2.0f * kPi), 0.0f, 1e-5f);
}

// Translating by whole voxels does not change the answer (unknown-only map).
TEST(Gain, UnknownMapGainIsTranslationInvariantAndBounded) {
  Evaluator e{only(true, false, false)};
  HandMap m;
  GainResult a, b;
  ASSERT_EQ(e.gain.evaluate(m, plan::Vec3f{0.05f, 0.05f, 0.05f}, &a), Status::kOk);
  ASSERT_EQ(e.gain.evaluate(m, plan::Vec3f{1.05f, -2.95f, 0.05f}, &b), Status::kOk);
  EXPECT_FLOAT_EQ(a.gain, b.gain);
  const float per_ray_max = 7.0f / 0.1f * 1.7320508f + 3.0f;
  EXPECT_LE(a.gain, 23.0f * 7.0f * per_ray_max);
  EXPECT_GT(a.gain, 23.0f * 7.0f * 7.0f / 0.1f * 0.5f);  // far voxels are never shared
}

TEST(Gain, EvaluateNeverAllocates) {
  Evaluator e{GainConfig{}};
  HandMap m = random_room(3);
  GainResult r;
  test::AllocationScope scope;
  for (int i = 0; i < 5; ++i) e.gain.evaluate(m, plan::Vec3f{0.1f * i, 0.0f, 0.0f}, &r);
  EXPECT_EQ(scope.count(), 0u);
}

}  // namespace
}  // namespace revisit::explore
