// Resource exhaustion: a full pool, a full index, every scratch buffer at capacity, too little
// memory, the session numbers used up, counters saturating over very long histories. Each gives
// its status, keeps the map's invariants and keeps it serving queries (and saving).
#include <gtest/gtest.h>

#include <vector>

#include "core/map/dynamic_map.hpp"
#include "core/map/map_file.hpp"
#include "tests/persist/persist_util.hpp"
#include "tests/support/map_invariants.hpp"
#include "tests/support/map_snapshot.hpp"

namespace revisit::test {
namespace {

using map::VoxelState;

// A fan of rays from the origin out to 4 m: touches far more blocks than the small pools hold.
Status wide_scan(map::DynamicMap& m, float range_m = 4.0f) {
  std::vector<Eigen::Vector3f> pts;
  for (int i = 0; i < 24; ++i) {
    const float a = 0.26f * static_cast<float>(i);
    pts.emplace_back(range_m * std::cos(a), range_m * std::sin(a),
                     0.3f * static_cast<float>(i % 5));
  }
  return m.insert_scan(Eigen::Vector3f(0.05f, 0.05f, 0.05f), pts.data(), pts.size(), 10.0f);
}

// One ray along +x through voxel k: a hit in k, or (hit = false) a miss in k.
Status observe(map::DynamicMap& m, const map::VoxelKey& k, bool hit) {
  const float r = m.resolution_m();
  const Eigen::Vector3f c((static_cast<float>(k.x) + 0.5f) * r,
                          (static_cast<float>(k.y) + 0.5f) * r,
                          (static_cast<float>(k.z) + 0.5f) * r);
  const Eigen::Vector3f o = c - Eigen::Vector3f(3.0f * r, 0.0f, 0.0f);
  const Eigen::Vector3f p = hit ? c : c + Eigen::Vector3f(2.0f * r, 0.0f, 0.0f);
  return m.insert_scan(o, &p, 1, 100.0f);
}

// Still answers, still saves and loads, still inserts where it has room.
void expect_still_serving(map::DynamicMap& m) {
  EXPECT_EQ(check_map_invariants(m), "");
  const Eigen::Vector3f origin(0.05f, 0.05f, 0.05f);
  EXPECT_NE(m.state_at(origin), VoxelState::kUnknown);  // the first voxel of every ray
  map::SegmentHit hit;
  EXPECT_EQ(m.first_blocking(origin, Eigen::Vector3f(3.0f, 0.05f, 0.05f), true, hit), Status::kOk);
  const std::vector<std::uint8_t> file = saved_bytes(m);
  TestMap copy(m.config());
  ASSERT_EQ(load_bytes(copy.map, file), Status::kOk);
  EXPECT_EQ(MapSnapshot::of(copy.map).blocks, MapSnapshot::of(m).blocks);
  const Eigen::Vector3f p(0.35f, 0.05f, 0.05f);  // in the origin's block, which exists
  const float before = m.info_at(p).probability;
  EXPECT_EQ(m.insert_scan(origin, &p, 1, 10.0f), Status::kOk);
  EXPECT_GT(m.info_at(p).probability, before);
  EXPECT_EQ(check_map_invariants(m), "");
}

TEST(Limits, AFullPoolReportsCapacityCountsTheDropsAndKeepsServing) {
  TestMap t(persist_config(3));
  EXPECT_EQ(wide_scan(t.map), Status::kCapacity);
  const map::MapStats s = t.map.stats();
  EXPECT_EQ(s.blocks_used, 3u);
  EXPECT_GT(s.dropped_updates, 0u);
  EXPECT_EQ(s.scans_inserted, 1u);
  // Another scan over the same space drops again, and counts again.
  EXPECT_EQ(wide_scan(t.map), Status::kCapacity);
  EXPECT_GT(t.map.stats().dropped_updates, s.dropped_updates);
  expect_still_serving(t.map);
}

TEST(Limits, AFullPoolInsideASessionStillEndsTheSession) {
  TestMap t(persist_config(3));
  ASSERT_EQ(t.map.begin_session(), Status::kOk);
  EXPECT_EQ(wide_scan(t.map), Status::kCapacity);
  EXPECT_EQ(t.map.end_session(), Status::kOk);
  EXPECT_EQ(t.map.stats().sessions_completed, 1u);
  expect_still_serving(t.map);
}

TEST(Limits, AnIndexOutOfProbesReportsCapacityAndKeepsServing) {
  map::MapConfig c = persist_config(256);
  c.hash_capacity = 256;
  c.max_probe = 1;
  TestMap t(c);
  Status worst = Status::kOk;
  for (int i = 0; i < 8; ++i) {
    const Status s = wide_scan(t.map, 3.0f + static_cast<float>(i));
    if (s != Status::kOk) worst = s;
  }
  EXPECT_EQ(worst, Status::kCapacity);
  EXPECT_LT(t.map.block_count(), 256u);  // the index, not the pool, was the limit
  EXPECT_GT(t.map.stats().dropped_updates, 0u);
  expect_still_serving(t.map);
}

TEST(Limits, AScanLargerThanItsScratchIsAppliedInFlushesWithoutLoss) {
  map::MapConfig c = persist_config(256);
  c.scan_block_capacity = 1;
  TestMap t(c);
  EXPECT_EQ(wide_scan(t.map), Status::kOk);
  const map::MapStats s = t.map.stats();
  EXPECT_GT(s.scan_flushes, 0u);
  EXPECT_EQ(s.dropped_updates, 0u);
  EXPECT_EQ(s.points_inserted, 24u);
  // Every ray's end voxel was hit.
  for (int i = 0; i < 24; ++i) {
    const float a = 0.26f * static_cast<float>(i);
    const Eigen::Vector3f p(4.0f * std::cos(a), 4.0f * std::sin(a),
                            0.3f * static_cast<float>(i % 5));
    EXPECT_EQ(t.map.state_at(p), VoxelState::kOccupied) << i;
  }
  expect_still_serving(t.map);
}

TEST(Limits, ASessionTouchingEveryBlockOfThePoolUpdatesThemAll) {
  TestMap t(persist_config(6));
  EXPECT_EQ(wide_scan(t.map), Status::kCapacity);  // fills the pool, outside a session
  ASSERT_EQ(t.map.block_count(), 6u);
  ASSERT_EQ(t.map.begin_session(), Status::kOk);
  EXPECT_EQ(wide_scan(t.map), Status::kCapacity);  // the session list now holds every block
  ASSERT_EQ(t.map.end_session(), Status::kOk);
  for (std::uint32_t i = 0; i < t.map.block_count(); ++i) {
    bool updated = false;
    const map::Voxel* v = t.map.block_voxels(i);
    for (std::uint32_t j = 0; j < map::kBlockVoxels; ++j) {
      updated |= map::last_session(v[j]) == 1 && (map::n_free(v[j]) + map::n_occ(v[j])) == 1;
    }
    EXPECT_TRUE(updated) << "block " << i;
  }
  expect_still_serving(t.map);
}

TEST(Limits, TooLittleMemoryIsCapacityAndTheMapRefusesEverything) {
  const map::MapConfig c = persist_config(8);
  std::vector<std::uint8_t> buffer(map::DynamicMap::required_bytes(c) / 2);
  map::DynamicMap m;
  EXPECT_EQ(m.init(c, buffer.data(), buffer.size()), Status::kCapacity);
  EXPECT_FALSE(m.initialised());
  const Eigen::Vector3f p(0.0f, 0.0f, 0.0f);
  EXPECT_EQ(m.insert_scan(p, &p, 1, 1.0f), Status::kNotInitialised);
  EXPECT_EQ(m.begin_session(), Status::kNotInitialised);
  EXPECT_EQ(m.state_at(p), VoxelState::kUnknown);
  EXPECT_EQ(m.block_count(), 0u);
  VectorSink sink;
  EXPECT_EQ(map::save_map(m, sink), Status::kNotInitialised);
  // The same object initialises once given enough memory.
  buffer.resize(map::DynamicMap::required_bytes(c));
  EXPECT_EQ(m.init(c, buffer.data(), buffer.size()), Status::kOk);
}

TEST(Limits, AFullArenaIsCapacity) {
  const map::MapConfig c = persist_config(8);
  std::vector<std::uint8_t> buffer(map::DynamicMap::required_bytes(c));
  MemoryArena arena(buffer.data(), buffer.size());
  ASSERT_NE(arena.take(buffer.size() / 2, 8), nullptr);  // someone else took half
  map::DynamicMap m;
  EXPECT_EQ(m.init(c, arena), Status::kCapacity);
  EXPECT_FALSE(m.initialised());
}

// A voxel that flips between free and occupied in every one of the 4095 sessions: the session
// numbers run out exactly there, the counters never pass their range (halving keeps the ratio),
// and the map keeps serving and saving.
TEST(Limits, SessionNumbersRunOutAt4095AndTheMapKeepsServing) {
  map::MapConfig c = persist_config(8);
  c.params = map::OccupancyParams::fast_preset();  // one observation flips the state
  TestMap t(c);
  const map::VoxelKey k{3, 0, 0};
  std::uint32_t max_counter = 0;
  for (std::uint32_t s = 1; s <= map::kMaxSessionNumber; ++s) {
    ASSERT_EQ(t.map.begin_session(), Status::kOk) << s;
    if (s % 2 == 1) {
      ASSERT_EQ(observe(t.map, k, true), Status::kOk);  // a hit jumps to clamp max
    } else {
      for (int i = 0; i < 3; ++i) ASSERT_EQ(observe(t.map, k, false), Status::kOk);  // 3 misses
    }
    ASSERT_EQ(t.map.end_session(), Status::kOk) << s;
    const map::Voxel* v = t.map.find_voxel(k);
    max_counter = std::max({max_counter, map::n_fo(*v), map::n_of(*v)});
    ASSERT_FALSE(
        map::counters_saturated(map::n_free(*v), map::n_fo(*v), map::n_occ(*v), map::n_of(*v)));
  }
  EXPECT_GT(max_counter, map::kSwitchCounterMax / 2);  // the halving happened
  EXPECT_EQ(t.map.current_session(), map::kMaxSessionNumber);
  EXPECT_EQ(t.map.begin_session(), Status::kCapacity);
  EXPECT_FALSE(t.map.in_session());
  EXPECT_EQ(t.map.end_session(), Status::kWrongState);
  EXPECT_EQ(t.map.stats().sessions_completed, map::kMaxSessionNumber);
  const map::VoxelInfo info = t.map.info(k);
  EXPECT_EQ(info.last_seen_session, map::kMaxSessionNumber);
  EXPECT_GT(info.p_fo, 0.9f);  // it always switched
  EXPECT_GT(info.p_of, 0.9f);
  EXPECT_EQ(check_map_invariants(t.map), "");
  // Outside sessions it still maps; saved and loaded, the numbers are still used up.
  EXPECT_EQ(observe(t.map, map::VoxelKey{5, 0, 0}, true), Status::kOk);
  TestMap copy(c);
  ASSERT_EQ(load_bytes(copy.map, saved_bytes(t.map)), Status::kOk);
  EXPECT_EQ(MapSnapshot::of(copy.map), MapSnapshot::of(t.map));
  EXPECT_EQ(copy.map.begin_session(), Status::kCapacity);
}

}  // namespace
}  // namespace revisit::test
