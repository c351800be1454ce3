// Map files of version 1 (8-byte voxels, 7-bit counters, 1/4096 log-odds) load into today's
// map, converted; everything else about them is checked as strictly as version 2.
#include <gtest/gtest.h>

#include <cstring>

#include "tests/persist/persist_util.hpp"
#include "tests/support/map_invariants.hpp"

namespace revisit::test {
namespace {

// One voxel record as version 1 wrote it.
struct V1Voxel {
  std::uint32_t local = 0;  // map::local_index()
  std::int16_t log_odds = 0;
  std::uint16_t last_session = 0;
  std::uint32_t n_free = 0, n_fo = 0, n_occ = 0, n_of = 0;
  map::VoxelState start = map::VoxelState::kUnknown;
};

void put(std::vector<std::uint8_t>& f, std::uint64_t v, int bytes) {
  for (int i = 0; i < bytes; ++i) f.push_back(static_cast<std::uint8_t>(v >> (8 * i)));
}
std::uint32_t bits(float x) {
  std::uint32_t u;
  std::memcpy(&u, &x, sizeof u);
  return u;
}

// A version-1 file of one block (voxels in increasing local index) for a map of config `c`.
std::vector<std::uint8_t> v1_file(const map::MapConfig& c, std::uint32_t session_counter,
                                  const map::VoxelKey& block, const std::vector<V1Voxel>& voxels) {
  std::vector<std::uint8_t> f(map::kMapFileMagic, map::kMapFileMagic + 8);
  put(f, 1, 2);   // version
  put(f, 96, 2);  // header bytes
  put(f, bits(c.resolution_m), 4);
  put(f, bits(c.params.prob_hit), 4);
  put(f, bits(c.params.prob_miss), 4);
  put(f, bits(c.params.clamp_min), 4);
  put(f, bits(c.params.clamp_max), 4);
  put(f, session_counter, 4);
  put(f, 1, 4);  // blocks
  put(f, c.block_capacity, 4);
  put(f, 8, 4);  // bytes per voxel
  put(f, voxels.size(), 8);
  put(f, 0, 8);  // payload bytes, payload CRC: reseal()
  put(f, 0, 4);
  put(f, c.hash_capacity != 0 ? c.hash_capacity : 2 * c.block_capacity, 4);
  put(f, c.max_probe, 4);
  f.resize(map::kMapFileHeaderBytes, 0);  // reserved, header CRC
  put(f, static_cast<std::uint32_t>(block.x), 4);
  put(f, static_cast<std::uint32_t>(block.y), 4);
  put(f, static_cast<std::uint32_t>(block.z), 4);
  std::uint8_t mask[64] = {};
  for (const V1Voxel& v : voxels)
    mask[v.local >> 3] |= static_cast<std::uint8_t>(1u << (v.local & 7));
  f.insert(f.end(), mask, mask + 64);
  for (const V1Voxel& v : voxels) {
    put(f, static_cast<std::uint16_t>(v.log_odds), 2);
    put(f, v.last_session, 2);
    put(f,
        v.n_free | v.n_fo << 7 | v.n_occ << 14 | v.n_of << 21 |
            static_cast<std::uint32_t>(v.start) << 28,
        4);
  }
  reseal(f);
  return f;
}

struct Version1 : ::testing::Test {
  map::MapConfig config = persist_config();
  TestMap target{config};
  map::FixedLogOdds fixed = target.map.fixed_log_odds();
  const map::VoxelKey block{2, -1, 0};
  const map::Voxel& voxel(std::uint32_t local) const {
    const map::VoxelKey k{block.x * 8 + static_cast<std::int32_t>(local & 7),
                          block.y * 8 + static_cast<std::int32_t>((local >> 3) & 7),
                          block.z * 8 + static_cast<std::int32_t>(local >> 6)};
    return *target.map.find_voxel(k);
  }
};

TEST_F(Version1, VoxelsLoadWithTheirCountersAndSessionsAndLogOddsOnTheGrid) {
  std::vector<V1Voxel> v(3);
  v[0] = {5, 1000, 7, 10, 3, 2, 1, map::VoxelState::kFree};  // 62.5 steps of 16: up to 63
  v[1] = {77, -1000, 9, 0, 0, 20, 20, map::VoxelState::kUnknown};
  v[2] = {300, static_cast<std::int16_t>(fixed.max + 5), 9, 1, 0, 1, 0, map::VoxelState::kOccupied};
  ASSERT_EQ(load_bytes(target.map, v1_file(config, 9, block, v)), Status::kOk);
  EXPECT_EQ(target.map.current_session(), 9u);
  EXPECT_EQ(target.map.stats().known_voxels, 3u);
  const map::Voxel& a = voxel(5);
  EXPECT_EQ(map::log_odds(a), 1008);
  EXPECT_EQ(map::last_session(a), 7u);
  EXPECT_EQ(map::session_start_state(a), map::VoxelState::kFree);
  EXPECT_EQ(map::n_free(a), 10u);
  EXPECT_EQ(map::n_fo(a), 3u);
  EXPECT_EQ(map::n_occ(a), 2u);
  EXPECT_EQ(map::n_of(a), 1u);
  EXPECT_EQ(map::log_odds(voxel(77)), -992);        // -62.5 steps, halves up: -62
  EXPECT_EQ(map::log_odds(voxel(300)), fixed.max);  // beyond the new grid's clamp: clamped
  EXPECT_EQ(check_map_invariants(target.map), "");
}

TEST_F(Version1, CountersTooWideForTodaysFieldsAreHalvedTogether) {
  // n_free 100 and n_fo 40 exceed 62 and 30: halved once, 50 and 20; n_occ 126 needs two.
  std::vector<V1Voxel> v(2);
  v[0] = {1, -2000, 3, 100, 40, 6, 2, map::VoxelState::kUnknown};
  v[1] = {2, -2000, 3, 2, 1, 126, 100, map::VoxelState::kUnknown};
  ASSERT_EQ(load_bytes(target.map, v1_file(config, 3, block, v)), Status::kOk);
  EXPECT_EQ(map::n_free(voxel(1)), 50u);
  EXPECT_EQ(map::n_fo(voxel(1)), 20u);
  EXPECT_EQ(map::n_occ(voxel(1)), 3u);
  EXPECT_EQ(map::n_of(voxel(1)), 1u);
  EXPECT_EQ(map::n_occ(voxel(2)), 31u);  // 126 -> 63 -> 31
  EXPECT_EQ(map::n_of(voxel(2)), 25u);   // 100 -> 50 -> 25
  EXPECT_EQ(map::n_free(voxel(2)), 0u);
}

TEST_F(Version1, AConvertedMapSavesAsVersionTwoAndReloadsBitExactly) {
  std::vector<V1Voxel> v(1);
  v[0] = {9, 500, 2, 4, 1, 0, 0, map::VoxelState::kUnknown};
  ASSERT_EQ(load_bytes(target.map, v1_file(config, 2, block, v)), Status::kOk);
  const std::vector<std::uint8_t> saved = saved_bytes(target.map);
  EXPECT_EQ(saved[8], map::kMapFileVersion);
  TestMap again(config);
  ASSERT_EQ(load_bytes(again.map, saved), Status::kOk);
  EXPECT_EQ(fingerprint(again.map), fingerprint(target.map));
}

TEST_F(Version1, MoreSessionsThanAVoxelCanNumberIsCapacityAndChangesNothing) {
  build_small_history(target.map);
  const std::uint32_t before = fingerprint(target.map);
  std::vector<V1Voxel> v(1);
  v[0] = {9, 500, 2, 4, 1, 0, 0, map::VoxelState::kUnknown};
  EXPECT_EQ(load_bytes(target.map, v1_file(config, map::kMaxSessionNumber + 1, block, v)),
            Status::kCapacity);
  EXPECT_EQ(fingerprint(target.map), before);
}

TEST_F(Version1, RecordsVersionOneWouldRefuseAreCorrupt) {
  build_small_history(target.map);
  const std::uint32_t before = fingerprint(target.map);
  const V1Voxel good{9, 500, 2, 4, 1, 0, 0, map::VoxelState::kUnknown};
  std::vector<V1Voxel> bad;
  bad.push_back(good);
  bad.back().n_fo = 5;  // more switches than visits
  bad.push_back(good);
  bad.back().n_free = 127;  // saturated (version 1 halved before that)
  bad.push_back(good);
  bad.back().last_session = 3;  // after the file's last session
  bad.push_back(good);
  bad.back().log_odds = INT16_MIN;  // unknown voxels are never stored
  bad.push_back(good);
  bad.back().log_odds = static_cast<std::int16_t>(fixed.max + 64);  // beyond the clamp
  bad.push_back(good);
  bad.back().start = static_cast<map::VoxelState>(3);
  for (std::size_t i = 0; i < bad.size(); ++i) {
    EXPECT_EQ(load_bytes(target.map, v1_file(config, 2, block, {bad[i]})), Status::kCorrupt) << i;
    EXPECT_EQ(fingerprint(target.map), before) << i;
  }
  // A version-2 file relabelled version 1 has the wrong record size.
  std::vector<std::uint8_t> relabelled = saved_bytes(target.map);
  relabelled[8] = 1;
  reseal(relabelled);
  EXPECT_EQ(load_bytes(target.map, relabelled), Status::kCorrupt);
}

}  // namespace
}  // namespace revisit::test
