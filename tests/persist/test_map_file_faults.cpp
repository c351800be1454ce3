// Saving and loading through a Storage that fails: whatever the fault and wherever it strikes,
// the previously saved map stays loadable and the next save succeeds.
#include <gtest/gtest.h>

#include "tests/persist/persist_util.hpp"
#include "tests/support/fault_storage.hpp"
#include "tests/support/map_snapshot.hpp"

namespace revisit::test {
namespace {

constexpr const char* kName = "map";

struct Faults : ::testing::Test {
  TestMap old_map{persist_config()};
  TestMap new_map{persist_config()};
  FaultStorage storage;
  std::size_t new_size = 0;

  void SetUp() override {
    build_small_history(old_map.map, 0);
    build_small_history(new_map.map, 1);
    build_small_history(new_map.map, 2);
    new_size = saved_bytes(new_map.map).size();
    ASSERT_EQ(map::save_map(old_map.map, storage, kName), Status::kOk);
  }
  // The blob loads and equals `expected`.
  ::testing::AssertionResult loads_as(const TestMap& expected) {
    TestMap fresh(persist_config());
    const Status s = map::load_map(fresh.map, storage, kName);
    if (s != Status::kOk) return ::testing::AssertionFailure() << status_name(s);
    if (MapSnapshot::of(fresh.map) != MapSnapshot::of(expected.map)) {
      return ::testing::AssertionFailure() << "loaded map differs";
    }
    return ::testing::AssertionSuccess();
  }
};

TEST_F(Faults, SaveThroughStorageCommitsOnce) {
  EXPECT_EQ(storage.begins, 1);
  EXPECT_EQ(storage.commits, 1);
  EXPECT_EQ(storage.aborts, 0);
  EXPECT_FALSE(storage.writer_open());
  EXPECT_TRUE(loads_as(old_map));
}

TEST_F(Faults, LoadThroughStorageReadsTheBlobTwiceAndClosesIt) {
  TestMap fresh(persist_config());
  ASSERT_EQ(map::load_map(fresh.map, storage, kName), Status::kOk);
  EXPECT_EQ(storage.opens, 2);
  EXPECT_EQ(storage.closes, 2);
  EXPECT_FALSE(storage.reader_open());
}

TEST_F(Faults, AMissingBlobIsNotFoundAndChangesNothing) {
  const std::uint32_t before = fingerprint(new_map.map);
  EXPECT_EQ(map::load_map(new_map.map, storage, "other"), Status::kNotFound);
  EXPECT_EQ(fingerprint(new_map.map), before);
}

TEST_F(Faults, AnInvalidBlobNameIsRefusedBeforeAnythingIsWritten) {
  EXPECT_EQ(map::save_map(new_map.map, storage, "bad name"), Status::kInvalidArgument);
  EXPECT_EQ(storage.begins, 1);
  EXPECT_TRUE(loads_as(old_map));
}

TEST_F(Faults, AWriteTornAtEveryByteKeepsThePreviousMapAndTheNextSaveSucceeds) {
  for (std::size_t k = 0; k < new_size; ++k) {
    storage.faults = StorageFaults{};
    storage.faults.tear_write_at_byte = k;
    const int aborts = storage.aborts;
    ASSERT_EQ(map::save_map(new_map.map, storage, kName), Status::kIoError) << k;
    ASSERT_EQ(storage.aborts, aborts + 1) << k;
    ASSERT_FALSE(storage.writer_open()) << k;
    ASSERT_EQ(storage.pending().size(), k);  // the torn write really wrote up to byte k
    ASSERT_TRUE(loads_as(old_map)) << k;

    storage.faults = StorageFaults{};
    ASSERT_EQ(map::save_map(new_map.map, storage, kName), Status::kOk) << k;
    ASSERT_TRUE(loads_as(new_map)) << k;
    ASSERT_EQ(map::save_map(old_map.map, storage, kName), Status::kOk) << k;
  }
}

TEST_F(Faults, EveryFailingSinkCallKeepsThePreviousMap) {
  // Count the calls of a clean save first (writes of the buffered payload, then sync).
  std::size_t calls = 0;
  for (;; ++calls) {
    storage.faults = StorageFaults{};
    storage.faults.fail_sink_call = calls;
    if (map::save_map(new_map.map, storage, kName) == Status::kOk) break;
    ASSERT_TRUE(loads_as(old_map)) << calls;
    ASSERT_LT(calls, 1000u);
  }
  EXPECT_GE(calls, 3u);  // header, payload, sync at least
  EXPECT_TRUE(loads_as(new_map));
}

TEST_F(Faults, AFailingCommitKeepsThePreviousMap) {
  storage.faults.fail_commit = true;
  EXPECT_EQ(map::save_map(new_map.map, storage, kName), Status::kIoError);
  EXPECT_TRUE(loads_as(old_map));
  storage.faults = StorageFaults{};
  EXPECT_EQ(map::save_map(new_map.map, storage, kName), Status::kOk);
  EXPECT_TRUE(loads_as(new_map));
}

TEST_F(Faults, AFailingBeginIsReportedAndKeepsThePreviousMap) {
  storage.faults.fail_begin = true;
  EXPECT_EQ(map::save_map(new_map.map, storage, kName), Status::kIoError);
  EXPECT_TRUE(loads_as(old_map));
}

TEST_F(Faults, AReadFailingAtEveryByteLeavesTheTargetAsItWas) {
  const std::size_t old_size = storage.blobs[kName].size();
  const std::uint32_t before = fingerprint(new_map.map);
  for (std::size_t k = 0; k < old_size; ++k) {
    storage.faults = StorageFaults{};
    storage.faults.fail_read_at_byte = k;
    ASSERT_EQ(map::load_map(new_map.map, storage, kName), Status::kIoError) << k;
    ASSERT_FALSE(storage.reader_open());
    ASSERT_EQ(fingerprint(new_map.map), before) << k;
  }
}

// The documented limit: a medium that fails between the verifying and the restoring pass leaves
// the target empty (never half-loaded), says so, and the map keeps working.
TEST_F(Faults, AReadFailingOnlyInTheSecondPassLeavesTheTargetEmptyAndUsable) {
  storage.faults.fail_read_at_byte = map::kMapFileHeaderBytes + 10;
  storage.faults.fail_reads_from_open = storage.opens + 1;
  EXPECT_EQ(map::load_map(new_map.map, storage, kName), Status::kIoError);
  EXPECT_EQ(new_map.map.block_count(), 0u);
  EXPECT_EQ(new_map.map.stats().known_voxels, 0u);
  EXPECT_FALSE(storage.reader_open());
  build_small_history(new_map.map, 1);
  EXPECT_GT(new_map.map.stats().known_voxels, 0u);
  storage.faults = StorageFaults{};
  EXPECT_TRUE(loads_as(old_map));
}

TEST_F(Faults, ShortReadsFromTheStorageLoadTheSameMap) {
  storage.faults.read_chunk = 5;
  EXPECT_TRUE(loads_as(old_map));
}

}  // namespace
}  // namespace revisit::test
