// Sessions and the Markov transition counters (DESIGN.md core/map): each voxel observed in a
// session compares its state at session start with its state at the end, once.
#include <gtest/gtest.h>

#include <algorithm>

#include "core/common/rng.hpp"
#include "tests/map/map_test_util.hpp"
#include "tests/support/map_invariants.hpp"

namespace revisit::map {
namespace {

constexpr VoxelKey kA{2, 2, 2};
constexpr VoxelKey kB{-40, 17, 5};  // another block
constexpr VoxelKey kC{3, 2, 2};     // same block as kA

// The fast preset makes the state follow a single observation (a hit always gives occupied;
// three misses always give free).
MapConfig fast_config() { return test::small_config(0.1f, OccupancyParams::fast_preset()); }

void make_free(DynamicMap& m, const VoxelKey& k) {
  for (int i = 0; i < 3; ++i) ASSERT_EQ(test::observe_miss(m, k), Status::kOk);
  ASSERT_EQ(m.state(k), VoxelState::kFree);
}
void make_occupied(DynamicMap& m, const VoxelKey& k) {
  ASSERT_EQ(test::observe_hit(m, k), Status::kOk);
  ASSERT_EQ(m.state(k), VoxelState::kOccupied);
}
void session(DynamicMap& m, const VoxelKey& k, VoxelState end_state) {
  ASSERT_EQ(m.begin_session(), Status::kOk);
  if (end_state == VoxelState::kFree) make_free(m, k);
  if (end_state == VoxelState::kOccupied) make_occupied(m, k);
  ASSERT_EQ(m.end_session(), Status::kOk);
}

TEST(Sessions, FirstObservationFromUnknownCountsNothing) {
  test::OwnedMap om(fast_config());
  session(om.map, kA, VoxelState::kOccupied);
  const Voxel v = om.map.info(kA).raw;
  EXPECT_EQ(n_free(v) + n_fo(v) + n_occ(v) + n_of(v), 0u);
  EXPECT_EQ(om.map.p_fo(kA), 0.5f);
  EXPECT_EQ(om.map.p_of(kA), 0.5f);
  EXPECT_EQ(om.map.last_seen_session(kA), 1u);
}

TEST(Sessions, AppearingOnceFromFreeRaisesPfoAndLeavesPofAtHalf) {
  test::OwnedMap om(fast_config());
  session(om.map, kA, VoxelState::kFree);
  session(om.map, kA, VoxelState::kOccupied);
  const Voxel v = om.map.info(kA).raw;
  EXPECT_EQ(n_free(v), 1u);
  EXPECT_EQ(n_fo(v), 1u);
  EXPECT_EQ(n_occ(v), 0u);
  EXPECT_EQ(n_of(v), 0u);
  EXPECT_GT(om.map.p_fo(kA), 0.5f);
  EXPECT_FLOAT_EQ(om.map.p_fo(kA), 2.0f / 3.0f);
  EXPECT_EQ(om.map.p_of(kA), 0.5f);
}

TEST(Sessions, VanishingOnceFromOccupiedRaisesPofAndLeavesPfoAtHalf) {
  test::OwnedMap om(fast_config());
  session(om.map, kA, VoxelState::kOccupied);
  session(om.map, kA, VoxelState::kFree);
  const Voxel v = om.map.info(kA).raw;
  EXPECT_EQ(n_occ(v), 1u);
  EXPECT_EQ(n_of(v), 1u);
  EXPECT_EQ(n_free(v), 0u);
  EXPECT_FLOAT_EQ(om.map.p_of(kA), 2.0f / 3.0f);
  EXPECT_EQ(om.map.p_fo(kA), 0.5f);
}

TEST(Sessions, StayingFreeLowersPfo) {
  test::OwnedMap om(fast_config());
  session(om.map, kA, VoxelState::kFree);
  for (int i = 0; i < 4; ++i) session(om.map, kA, VoxelState::kFree);
  EXPECT_EQ(n_free(om.map.info(kA).raw), 4u);
  EXPECT_FLOAT_EQ(om.map.p_fo(kA), 1.0f / 6.0f);
  EXPECT_EQ(om.map.p_of(kA), 0.5f);
}

TEST(Sessions, OnlyStartAndEndStateOfASessionCount) {
  test::OwnedMap om(fast_config());
  DynamicMap& m = om.map;
  session(m, kA, VoxelState::kFree);
  // Free -> occupied -> free within one session: no transition.
  ASSERT_EQ(m.begin_session(), Status::kOk);
  make_occupied(m, kA);
  make_free(m, kA);
  make_occupied(m, kA);
  make_free(m, kA);
  ASSERT_EQ(m.end_session(), Status::kOk);
  const Voxel v = m.info(kA).raw;
  EXPECT_EQ(n_free(v), 1u);
  EXPECT_EQ(n_fo(v), 0u);
}

TEST(Sessions, VoxelNotObservedInASessionKeepsItsCounters) {
  test::OwnedMap om(fast_config());
  DynamicMap& m = om.map;
  session(m, kA, VoxelState::kFree);
  session(m, kA, VoxelState::kOccupied);
  const Voxel before = m.info(kA).raw;
  session(m, kB, VoxelState::kOccupied);
  const Voxel after = m.info(kA).raw;
  EXPECT_EQ(history(after) & ~kSessionLowMask, history(before) & ~kSessionLowMask);
  EXPECT_EQ(last_session(after), 2u);
}

TEST(Sessions, TwoVoxelsInOneSessionAreBothCounted) {
  test::OwnedMap om(fast_config());
  DynamicMap& m = om.map;
  ASSERT_EQ(m.begin_session(), Status::kOk);
  make_free(m, kA);
  make_occupied(m, kB);
  make_free(m, kC);
  ASSERT_EQ(m.end_session(), Status::kOk);
  ASSERT_EQ(m.begin_session(), Status::kOk);
  make_occupied(m, kA);
  make_free(m, kB);
  make_occupied(m, kC);
  ASSERT_EQ(m.end_session(), Status::kOk);
  EXPECT_EQ(n_fo(m.info(kA).raw), 1u);
  EXPECT_EQ(n_of(m.info(kB).raw), 1u);
  EXPECT_EQ(n_fo(m.info(kC).raw), 1u);
  EXPECT_EQ(n_free(m.info(kA).raw), 1u);
  EXPECT_EQ(n_occ(m.info(kB).raw), 1u);
  EXPECT_EQ(n_free(m.info(kC).raw), 1u);
}

TEST(Sessions, SaturatingCounterHalvesAllFour) {
  test::OwnedMap om(fast_config());
  DynamicMap& m = om.map;
  session(m, kA, VoxelState::kOccupied);
  // 10 occupied -> free transitions, then free sessions until n_free saturates.
  for (int i = 0; i < 10; ++i) {
    session(m, kA, VoxelState::kFree);      // from occupied: n_occ+1, n_of+1
    session(m, kA, VoxelState::kOccupied);  // from free: n_free+1, n_fo+1
  }
  Voxel v = m.info(kA).raw;
  ASSERT_EQ(n_occ(v), 10u);
  ASSERT_EQ(n_of(v), 10u);
  ASSERT_EQ(n_free(v), 10u);
  ASSERT_EQ(n_fo(v), 10u);
  session(m, kA, VoxelState::kFree);  // from occupied, n_occ 11
  for (std::uint32_t n = 11; n < kVisitCounterMax; ++n) {
    session(m, kA, VoxelState::kFree);  // from free, stays free
    v = m.info(kA).raw;
    ASSERT_EQ(n_free(v), n) << "before saturation";
  }
  session(m, kA, VoxelState::kFree);  // n_free reaches its maximum: all halved
  v = m.info(kA).raw;
  EXPECT_EQ(n_free(v), kVisitCounterMax / 2);
  EXPECT_EQ(n_fo(v), 5u);
  EXPECT_EQ(n_occ(v), 5u);
  EXPECT_EQ(n_of(v), 5u);
}

TEST(Sessions, SaturatingSwitchCounterHalvesAllFour) {
  test::OwnedMap om(fast_config());
  DynamicMap& m = om.map;
  session(m, kA, VoxelState::kFree);
  // A voxel that switches every session: n_fo reaches its maximum long before n_free does.
  VoxelState s = VoxelState::kFree;
  std::uint32_t switches_from_free = 0;
  while (switches_from_free + 1 < kSwitchCounterMax) {
    s = s == VoxelState::kFree ? VoxelState::kOccupied : VoxelState::kFree;
    if (s == VoxelState::kOccupied) ++switches_from_free;
    session(m, kA, s);
    ASSERT_EQ(n_fo(m.info(kA).raw), switches_from_free);
  }
  session(m, kA, VoxelState::kFree);      // from occupied: n_of 30
  session(m, kA, VoxelState::kOccupied);  // from free: n_free = n_fo = 31, all halved
  const Voxel v = m.info(kA).raw;
  EXPECT_EQ(n_fo(v), kSwitchCounterMax / 2);
  EXPECT_EQ(n_free(v), kSwitchCounterMax / 2);
  EXPECT_EQ(n_occ(v), 15u);
  EXPECT_EQ(n_of(v), 15u);
}

TEST(Sessions, EstimatesConvergeToTheToggleFrequencies) {
  constexpr float kFo = 0.3f;
  constexpr float kOf = 0.6f;
  test::OwnedMap om(fast_config());
  DynamicMap& m = om.map;
  Rng rng(31);
  VoxelState s = VoxelState::kFree;
  session(m, kA, s);
  // A model of the counters: plain counts, all four halved when one reaches its maximum.
  std::uint32_t n[4] = {0, 0, 0, 0};  // from free, free->occupied, from occupied, occupied->free
  double sum_fo = 0.0, sum_of = 0.0;
  constexpr int kSessions = 2000, kBurnIn = 100;
  for (int i = 0; i < kSessions; ++i) {
    const bool from_free = s == VoxelState::kFree;
    const bool toggle = rng.uniform01() < (from_free ? kFo : kOf);
    const VoxelState next = toggle ? (from_free ? VoxelState::kOccupied : VoxelState::kFree) : s;
    n[from_free ? 0 : 2] += 1;
    if (toggle) n[from_free ? 1 : 3] += 1;
    if (counters_saturated(n[0], n[1], n[2], n[3])) {
      for (std::uint32_t& c : n) c /= 2;
    }
    session(m, kA, next);
    s = next;
    ASSERT_FLOAT_EQ(m.p_fo(kA), static_cast<float>(n[1] + 1) / static_cast<float>(n[0] + 2));
    ASSERT_FLOAT_EQ(m.p_of(kA), static_cast<float>(n[3] + 1) / static_cast<float>(n[2] + 2));
    if (i >= kBurnIn) {
      sum_fo += m.p_fo(kA);
      sum_of += m.p_of(kA);
    }
  }
  // The recency window (the halving keeps 16-31 switches, or 32-63 visits) keeps each estimate
  // noisy; over time it averages to the true frequency up to the small-count bias (the prior's
  // pull towards 1/2 and the rounding down of halving).
  EXPECT_NEAR(sum_fo / (kSessions - kBurnIn), kFo, 0.06);
  EXPECT_NEAR(sum_of / (kSessions - kBurnIn), kOf, 0.06);
}

TEST(Sessions, InsertOutsideASessionChangesOccupancyOnly) {
  test::OwnedMap om(fast_config());
  DynamicMap& m = om.map;
  session(m, kA, VoxelState::kFree);
  make_occupied(m, kA);  // no session open
  const Voxel v = m.info(kA).raw;
  EXPECT_EQ(n_free(v) + n_fo(v) + n_occ(v) + n_of(v), 0u);
  EXPECT_EQ(last_session(v), 1u);
  EXPECT_EQ(m.state(kA), VoxelState::kOccupied);
  // The next session starts from occupied.
  session(m, kA, VoxelState::kFree);
  EXPECT_EQ(n_occ(m.info(kA).raw), 1u);
  EXPECT_EQ(n_of(m.info(kA).raw), 1u);
}

// Session numbers from 1024 on use the two bits below the log-odds: a voxel first observed in
// such a session is still counted as new and starts from zero log-odds.
TEST(Sessions, LateSessionNumbersKeepNewVoxelsExact) {
  test::OwnedMap om(fast_config());
  DynamicMap& m = om.map;
  for (std::uint32_t last : {1023u, 1024u, 2047u, 3072u, kMaxSessionNumber - 1}) {
    m.clear();
    ASSERT_EQ(m.restore_session_counter(last), Status::kOk);
    ASSERT_EQ(m.begin_session(), Status::kOk);
    make_occupied(m, kA);
    const Voxel v = m.info(kA).raw;
    EXPECT_EQ(log_odds(v), m.fixed_log_odds().max) << last;
    EXPECT_EQ(last_session(v), last + 1) << last;
    EXPECT_EQ(session_start_state(v), VoxelState::kUnknown) << last;
    std::uint64_t known = 0;
    m.for_each_known_voxel([&](const VoxelKey&, const Voxel& x) {
      ++known;
      EXPECT_EQ(last_session(x), last + 1) << last;
      EXPECT_GE(log_odds(x), m.fixed_log_odds().min) << last;
    });
    EXPECT_EQ(m.stats().known_voxels, known) << last;
    EXPECT_EQ(revisit::test::check_map_invariants(m), "") << last;
    ASSERT_EQ(m.end_session(), Status::kOk);
    EXPECT_EQ(n_free(m.info(kA).raw) + n_occ(m.info(kA).raw), 0u) << last;
  }
}

TEST(Sessions, EndWithoutBeginIsWrongState) {
  test::OwnedMap om(fast_config());
  EXPECT_EQ(om.map.end_session(), Status::kWrongState);
  EXPECT_EQ(om.map.current_session(), 0u);
  ASSERT_EQ(om.map.begin_session(), Status::kOk);
  EXPECT_EQ(om.map.current_session(), 1u);
  EXPECT_TRUE(om.map.in_session());
  ASSERT_EQ(om.map.end_session(), Status::kOk);
  EXPECT_FALSE(om.map.in_session());
  EXPECT_EQ(om.map.stats().sessions_completed, 1u);
}

TEST(Sessions, SessionNumbersRunOutWithCapacity) {
  test::OwnedMap om(fast_config());
  ASSERT_EQ(om.map.restore_session_counter(kMaxSessionNumber), Status::kOk);
  EXPECT_EQ(om.map.begin_session(), Status::kCapacity);
  EXPECT_FALSE(om.map.in_session());
}

}  // namespace
}  // namespace revisit::map
