// Saving and loading a map: bit-exact round trips, canonical bytes, no allocation.
#include <gtest/gtest.h>

#include "tests/persist/persist_util.hpp"
#include "tests/support/alloc_counter.hpp"
#include "tests/support/map_snapshot.hpp"

namespace revisit::test {
namespace {

using map::DynamicMap;

TEST(MapFileRoundTrip, LoadedMapEqualsSavedMapInEveryVoxelField) {
  TestMap a(persist_config());
  ASSERT_EQ(a.init_status, Status::kOk);
  build_history(a.map, 7);
  ASSERT_GT(a.map.block_count(), 3u);
  const std::vector<std::uint8_t> file = saved_bytes(a.map);

  TestMap b(persist_config());
  ASSERT_EQ(load_bytes(b.map, file), Status::kOk);
  EXPECT_EQ(MapSnapshot::of(b.map), MapSnapshot::of(a.map));
  EXPECT_EQ(b.map.current_session(), 4u);
}

TEST(MapFileRoundTrip, MapsStayEqualWhenBothContinueAfterTheLoad) {
  TestMap a(persist_config());
  build_history(a.map, 11);
  TestMap b(persist_config());
  ASSERT_EQ(load_bytes(b.map, saved_bytes(a.map)), Status::kOk);

  build_history(a.map, 12, 3);
  build_history(b.map, 12, 3);
  EXPECT_EQ(a.map.current_session(), 7u);
  EXPECT_EQ(MapSnapshot::of(b.map), MapSnapshot::of(a.map));
}

TEST(MapFileRoundTrip, ResavingALoadedMapGivesTheSameBytes) {
  TestMap a(persist_config());
  build_history(a.map, 3);
  const std::vector<std::uint8_t> file = saved_bytes(a.map);
  TestMap b(persist_config());
  ASSERT_EQ(load_bytes(b.map, file), Status::kOk);
  EXPECT_EQ(saved_bytes(b.map), file);
}

TEST(MapFileRoundTrip, ALargerMapAcceptsTheFile) {
  TestMap a(persist_config());
  build_history(a.map, 3);
  map::MapConfig bigger = persist_config(500);
  bigger.hash_capacity = 4096;
  TestMap b(bigger);
  ASSERT_EQ(load_bytes(b.map, saved_bytes(a.map)), Status::kOk);
  EXPECT_EQ(MapSnapshot::of(b.map).blocks, MapSnapshot::of(a.map).blocks);
}

TEST(MapFileRoundTrip, AMapWithExactlyTheBlocksNeededAcceptsTheFile) {
  TestMap a(persist_config());
  build_history(a.map, 3);
  TestMap b(persist_config(a.map.block_count()));
  ASSERT_EQ(load_bytes(b.map, saved_bytes(a.map)), Status::kOk);
  EXPECT_EQ(MapSnapshot::of(b.map).blocks, MapSnapshot::of(a.map).blocks);
}

TEST(MapFileRoundTrip, FileSizeIsWhatMapFileBytesPredicts) {
  TestMap a(persist_config());
  build_history(a.map, 5);
  EXPECT_EQ(saved_bytes(a.map).size(), map::map_file_bytes(a.map));
}

TEST(MapFileRoundTrip, HeaderDescribesTheMap) {
  TestMap a(persist_config(64, 0.2f));
  build_history(a.map, 5);
  const std::vector<std::uint8_t> file = saved_bytes(a.map);
  SpanSource src(file);
  map::MapFileHeader h;
  ASSERT_EQ(map::read_map_header(src, h), Status::kOk);
  EXPECT_EQ(h.version, map::kMapFileVersion);
  EXPECT_EQ(h.resolution_m, 0.2f);
  EXPECT_EQ(h.block_count, a.map.block_count());
  EXPECT_EQ(h.saved_capacity, 64u);
  EXPECT_EQ(h.saved_hash, 128u);  // 0 in the config = 2 x capacity
  EXPECT_EQ(h.saved_probe, a.map.config().max_probe);
  EXPECT_EQ(h.session_counter, a.map.current_session());
  EXPECT_EQ(h.known_voxels, a.map.stats().known_voxels);
  EXPECT_EQ(h.payload_bytes, file.size() - map::kMapFileHeaderBytes);
  // A map configured from the header accepts the file.
  TestMap b(map::config_for(h));
  ASSERT_EQ(load_bytes(b.map, file), Status::kOk);
  EXPECT_EQ(MapSnapshot::of(b.map), MapSnapshot::of(a.map));
}

TEST(MapFileRoundTrip, EmptyMapRoundTrips) {
  TestMap a(persist_config());
  const std::vector<std::uint8_t> file = saved_bytes(a.map);
  EXPECT_EQ(file.size(), map::kMapFileHeaderBytes);
  TestMap b(persist_config());
  build_history(b.map, 1);
  ASSERT_EQ(load_bytes(b.map, file), Status::kOk);
  EXPECT_EQ(MapSnapshot::of(b.map), MapSnapshot::of(a.map));
}

TEST(MapFileRoundTrip, LoadReplacesWhatTheTargetHeld) {
  TestMap a(persist_config());
  build_history(a.map, 21);
  TestMap b(persist_config());
  build_history(b.map, 22, 6);
  ASSERT_EQ(load_bytes(b.map, saved_bytes(a.map)), Status::kOk);
  EXPECT_EQ(MapSnapshot::of(b.map), MapSnapshot::of(a.map));
}

TEST(MapFileRoundTrip, ShortReadsOfAnySizeLoadTheSameMap) {
  TestMap a(persist_config());
  build_history(a.map, 9);
  const std::vector<std::uint8_t> file = saved_bytes(a.map);
  for (std::size_t chunk : {1u, 3u, 7u, 95u, 97u, 4096u}) {
    TestMap b(persist_config());
    ASSERT_EQ(load_bytes(b.map, file, chunk), Status::kOk) << chunk;
    EXPECT_EQ(MapSnapshot::of(b.map), MapSnapshot::of(a.map)) << chunk;
  }
}

TEST(MapFileRoundTrip, ManyBlocksRoundTripInTheirAllocationOrder) {
  TestMap a(persist_config(2048));
  Rng rng(99);
  for (int i = 0; i < 6; ++i) {
    ASSERT_NE(random_scan(a.map, rng, Eigen::Vector3f(0.0f, 0.0f, 0.0f), 60, 25.0f),
              Status::kInvalidArgument);
  }
  ASSERT_GT(a.map.block_count(), 300u);
  const std::vector<std::uint8_t> file = saved_bytes(a.map);
  TestMap b(persist_config(2048));
  ASSERT_EQ(load_bytes(b.map, file), Status::kOk);
  EXPECT_EQ(MapSnapshot::of(b.map), MapSnapshot::of(a.map));
  EXPECT_EQ(saved_bytes(b.map), file);
  for (std::uint32_t i = 0; i < a.map.block_count(); ++i) {
    ASSERT_EQ(b.map.block_key(i), a.map.block_key(i)) << i;
  }
}

// A map whose index is as tight as it gets (one probe, as many slots as blocks) was filled in an
// order that fitted; restoring in the saved (allocation) order into the same geometry rebuilds
// the same index, so the load cannot run out of probes.
TEST(MapFileRoundTrip, AMapWithATightIndexLoadsIntoItsOwnGeometry) {
  map::MapConfig tight = persist_config(16);
  tight.hash_capacity = 16;
  tight.max_probe = 1;
  TestMap a(tight);
  Rng rng(17);
  for (int i = 0; i < 6; ++i) {
    (void)random_scan(a.map, rng, Eigen::Vector3f(0.0f, 0.0f, 0.0f), 30, 8.0f);
  }
  ASSERT_GT(a.map.stats().dropped_updates, 0u);  // the index or pool really was full
  const std::vector<std::uint8_t> file = saved_bytes(a.map);
  SpanSource src(file);
  map::MapFileHeader h;
  ASSERT_EQ(map::read_map_header(src, h), Status::kOk);
  EXPECT_EQ(h.saved_hash, 16u);
  EXPECT_EQ(h.saved_probe, 1u);
  TestMap b(map::config_for(h));
  ASSERT_EQ(load_bytes(b.map, file), Status::kOk);
  EXPECT_EQ(MapSnapshot::of(b.map), MapSnapshot::of(a.map));
  EXPECT_EQ(saved_bytes(b.map), file);
}

TEST(MapFileRoundTrip, BlocksAtTheEdgesOfTheExtentRoundTrip) {
  TestMap a(persist_config(64, 1.0f));
  const float far = static_cast<float>(map::kMaxVoxelCoord) + 0.5f;  // centre of key 2^20 - 1
  const Eigen::Vector3f corners[2] = {{far, far, far}, {-far, -far, -far}};
  for (const Eigen::Vector3f& p : corners) {
    const Eigen::Vector3f o = p - p.normalized() * 4.0f;
    ASSERT_EQ(a.map.insert_scan(o, &p, 1, 100.0f), Status::kOk);
  }
  const map::VoxelKey top{map::kMaxVoxelCoord, map::kMaxVoxelCoord, map::kMaxVoxelCoord};
  ASSERT_EQ(a.map.state(top), map::VoxelState::kOccupied);
  TestMap b(persist_config(64, 1.0f));
  ASSERT_EQ(load_bytes(b.map, saved_bytes(a.map)), Status::kOk);
  EXPECT_EQ(MapSnapshot::of(b.map), MapSnapshot::of(a.map));
}

TEST(MapFileRoundTrip, SavingAndLoadingAllocateNothing) {
  TestMap a(persist_config(2048));
  build_history(a.map, 31);
  Rng rng(5);
  (void)random_scan(a.map, rng, Eigen::Vector3f(0.0f, 0.0f, 0.0f), 60, 25.0f);
  std::vector<std::uint8_t> buffer(map::map_file_bytes(a.map));
  TestMap b(persist_config(2048));
  FixedSink sink(buffer.data(), buffer.size());
  SpanSource first(buffer);
  SpanSource second(buffer);
  {
    AllocationScope scope;
    ASSERT_EQ(map::save_map(a.map, sink), Status::kOk);
    ASSERT_EQ(map::load_map(b.map, first, second), Status::kOk);
    EXPECT_EQ(scope.count(), 0u);
  }
  EXPECT_EQ(sink.used(), buffer.size());
  EXPECT_EQ(MapSnapshot::of(b.map), MapSnapshot::of(a.map));
}

TEST(MapFileRoundTrip, SaveInsideASessionIsRefused) {
  TestMap a(persist_config());
  ASSERT_EQ(a.map.begin_session(), Status::kOk);
  VectorSink sink;
  EXPECT_EQ(map::save_map(a.map, sink), Status::kWrongState);
  EXPECT_TRUE(sink.bytes.empty());
}

TEST(MapFileRoundTrip, LoadIntoAMapInsideASessionIsRefusedAndChangesNothing) {
  TestMap a(persist_config());
  build_history(a.map, 2);
  const std::vector<std::uint8_t> file = saved_bytes(a.map);
  TestMap b(persist_config());
  build_history(b.map, 3);
  ASSERT_EQ(b.map.begin_session(), Status::kOk);
  const MapSnapshot before = MapSnapshot::of(b.map);
  EXPECT_EQ(load_bytes(b.map, file), Status::kWrongState);
  EXPECT_EQ(MapSnapshot::of(b.map), before);
}

TEST(MapFileRoundTrip, UninitialisedMapsAreRefused) {
  DynamicMap none;
  VectorSink sink;
  EXPECT_EQ(map::save_map(none, sink), Status::kNotInitialised);
  TestMap a(persist_config());
  EXPECT_EQ(load_bytes(none, saved_bytes(a.map)), Status::kNotInitialised);
}

}  // namespace
}  // namespace revisit::test
