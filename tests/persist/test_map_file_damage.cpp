// Damaged, foreign and incompatible map files: each gives its status and leaves the target map
// exactly as it was.
#include <gtest/gtest.h>

#include "tests/persist/persist_util.hpp"
#include "tests/support/map_invariants.hpp"
#include "tests/support/map_snapshot.hpp"

namespace revisit::test {
namespace {

// A small saved map, and a target that already holds a different map.
struct Damage : ::testing::Test {
  TestMap source{persist_config()};
  TestMap target{persist_config()};
  std::vector<std::uint8_t> file;
  std::uint32_t target_print = 0;

  void SetUp() override {
    build_small_history(source.map);
    file = saved_bytes(source.map);
    build_history(target.map, 42, 1, 2);
    target_print = fingerprint(target.map);
    target_stats = target.map.stats();
  }
  Status load(const std::vector<std::uint8_t>& bytes) { return load_bytes(target.map, bytes); }
  bool target_unchanged() const { return fingerprint(target.map) == target_print; }
  // What a second pass would have changed first (it starts by clearing the map); cheap enough
  // for the inner loop of the exhaustive corruption test.
  bool target_counts_unchanged() const {
    const map::MapStats s = target.map.stats();
    return s.blocks_used == target_stats.blocks_used &&
           s.known_voxels == target_stats.known_voxels &&
           s.points_inserted == target_stats.points_inserted;
  }
  map::MapStats target_stats{};
};

constexpr std::size_t kH = map::kMapFileHeaderBytes;
constexpr std::size_t kFirstVoxel = kH + map::kMapFileBlockHeaderBytes;

TEST_F(Damage, TheSmallFileHasSeveralBlocks) {
  EXPECT_GE(source.map.block_count(), 3u);
  EXPECT_LT(file.size(), 800u);
}

TEST_F(Damage, EveryTruncationIsReportedAsTruncatedAndChangesNothing) {
  for (std::size_t n = 0; n < file.size(); ++n) {
    const std::vector<std::uint8_t> cut(file.begin(), file.begin() + static_cast<long>(n));
    ASSERT_EQ(load(cut), Status::kTruncated) << "length " << n;
    ASSERT_TRUE(target_counts_unchanged()) << "length " << n;
  }
  EXPECT_TRUE(target_unchanged());
}

TEST_F(Damage, EverySingleByteCorruptionIsDetectedAndChangesNothing) {
  std::vector<std::uint8_t> bad = file;
  for (std::size_t at = 0; at < file.size(); ++at) {
    for (unsigned flip = 1; flip < 256; ++flip) {
      bad[at] = static_cast<std::uint8_t>(file[at] ^ flip);
      const Status s = load(bad);
      ASSERT_NE(s, Status::kOk) << "byte " << at << " xor " << flip;
      ASSERT_TRUE(target_counts_unchanged()) << "byte " << at << " xor " << flip;
    }
    bad[at] = file[at];
    ASSERT_TRUE(target_unchanged()) << "byte " << at;
  }
}

TEST_F(Damage, PayloadCorruptionIsReportedAsCorrupt) {
  std::vector<std::uint8_t> bad = file;
  bad[kFirstVoxel] ^= 0x01;
  EXPECT_EQ(load(bad), Status::kCorrupt);
  EXPECT_TRUE(target_unchanged());
}

TEST_F(Damage, HeaderCorruptionIsReportedAsCorrupt) {
  std::vector<std::uint8_t> bad = file;
  bad[36] ^= 0x01;  // block count
  EXPECT_EQ(load(bad), Status::kCorrupt);
  EXPECT_TRUE(target_unchanged());
}

TEST_F(Damage, AForeignFileIsCorrupt) {
  std::vector<std::uint8_t> png = file;
  const std::uint8_t magic[8] = {0x89, 'P', 'N', 'G', '\r', '\n', 0x1A, '\n'};
  std::copy(magic, magic + 8, png.begin());
  EXPECT_EQ(load(png), Status::kCorrupt);
  EXPECT_TRUE(target_unchanged());
}

TEST_F(Damage, TrailingBytesAreCorrupt) {
  std::vector<std::uint8_t> longer = file;
  longer.push_back(0);
  EXPECT_EQ(load(longer), Status::kCorrupt);
  EXPECT_TRUE(target_unchanged());
}

TEST_F(Damage, AnotherVersionIsReportedAsVersion) {
  for (std::uint16_t v : {0, 3, 0xFFFF}) {  // 1 is the 8-byte-voxel format (test_map_file_v1)
    std::vector<std::uint8_t> other = file;
    other[8] = static_cast<std::uint8_t>(v);
    other[9] = static_cast<std::uint8_t>(v >> 8);
    reseal(other);
    EXPECT_EQ(load(other), Status::kVersion) << v;
    EXPECT_TRUE(target_unchanged());
  }
}

TEST_F(Damage, AnotherResolutionIsAnInvalidArgument) {
  TestMap coarse(persist_config(64, 0.2f));
  build_history(coarse.map, 3);
  EXPECT_EQ(load(saved_bytes(coarse.map)), Status::kInvalidArgument);
  EXPECT_TRUE(target_unchanged());
}

TEST_F(Damage, OtherOccupancyParamsAreAnInvalidArgument) {
  map::MapConfig fast = persist_config();
  fast.params = map::OccupancyParams::fast_preset();
  TestMap other(fast);
  build_history(other.map, 3);
  EXPECT_EQ(load(saved_bytes(other.map)), Status::kInvalidArgument);
  EXPECT_TRUE(target_unchanged());
}

TEST_F(Damage, MoreBlocksThanTheTargetHoldsIsCapacity) {
  TestMap small(persist_config(source.map.block_count() - 1));
  build_history(small.map, 42, 1, 1);
  const std::uint32_t before = fingerprint(small.map);
  EXPECT_EQ(load_bytes(small.map, file), Status::kCapacity);
  EXPECT_EQ(fingerprint(small.map), before);
}

// Files whose checksums are right but whose contents no map can hold (crafted, or written by a
// broken saver): the structural checks behind the CRCs catch them.
struct Crafted : Damage {
  Status load_resealed(std::vector<std::uint8_t> bytes) {
    reseal(bytes);
    return load(bytes);
  }
  void set_u16(std::vector<std::uint8_t>& f, std::size_t at, std::uint16_t v) {
    f[at] = static_cast<std::uint8_t>(v);
    f[at + 1] = static_cast<std::uint8_t>(v >> 8);
  }
  void set_u32(std::vector<std::uint8_t>& f, std::size_t at, std::uint32_t v) {
    for (int i = 0; i < 4; ++i) f[at + i] = static_cast<std::uint8_t>(v >> (8 * i));
  }
};

TEST_F(Crafted, UnalteredResealIsAccepted) {
  EXPECT_EQ(load_resealed(file), Status::kOk);  // the helper itself is right
}

TEST_F(Crafted, FieldsAtTheirLimitsAreAccepted) {
  std::vector<std::uint8_t> f = file;
  // Largest log-odds with an occupied start state, the file's last session, counters one
  // below saturation.
  set_u16(f, kFirstVoxel, static_cast<std::uint16_t>(target.map.fixed_log_odds().max | 2));
  set_u32(f, kFirstVoxel + 2,
          2u | map::pack_counters(map::kVisitCounterMax - 1, map::kSwitchCounterMax - 1, 0, 0));
  EXPECT_EQ(load_resealed(f), Status::kOk);
}

TEST_F(Crafted, LogOddsBeyondTheClampIsCorrupt) {
  std::vector<std::uint8_t> f = file;
  set_u16(f, kFirstVoxel,
          static_cast<std::uint16_t>(target.map.fixed_log_odds().max + map::kLogOddsStep));
  EXPECT_EQ(load_resealed(f), Status::kCorrupt);
  EXPECT_TRUE(target_unchanged());
}

TEST_F(Crafted, StoredUnknownVoxelIsCorrupt) {
  std::vector<std::uint8_t> f = file;
  set_u16(f, kFirstVoxel, 0x8000);
  EXPECT_EQ(load_resealed(f), Status::kCorrupt);
  EXPECT_TRUE(target_unchanged());
}

TEST_F(Crafted, SessionAfterTheFilesSessionCounterIsCorrupt) {
  std::vector<std::uint8_t> f = file;
  set_u32(f, kFirstVoxel + 2, 3);  // the file has 2 sessions
  EXPECT_EQ(load_resealed(f), Status::kCorrupt);
  EXPECT_TRUE(target_unchanged());
}

TEST_F(Crafted, AnInvalidStartStateIsCorrupt) {
  std::vector<std::uint8_t> f = file;
  f[kFirstVoxel] |= 3;  // VoxelState 3 does not exist
  EXPECT_EQ(load_resealed(f), Status::kCorrupt);
  EXPECT_TRUE(target_unchanged());
}

TEST_F(Crafted, MoreTransitionsThanObservationsIsCorrupt) {
  std::vector<std::uint8_t> f = file;
  set_u32(f, kFirstVoxel + 2, 1u << map::kShiftFo);  // n_fo = 1, n_free = 0
  EXPECT_EQ(load_resealed(f), Status::kCorrupt);
  EXPECT_TRUE(target_unchanged());
}

TEST_F(Crafted, ASaturatedCounterIsCorrupt) {
  std::vector<std::uint8_t> f = file;
  set_u32(f, kFirstVoxel + 2, map::kVisitCounterMax << map::kShiftFree);
  EXPECT_EQ(load_resealed(f), Status::kCorrupt);
  EXPECT_TRUE(target_unchanged());
}

// The one structural fault the first pass cannot see without memory: only the second pass
// finds a repeated block key. It reports kCorrupt and leaves the target empty, never half-loaded.
TEST_F(Crafted, ARepeatedBlockIsCorruptAndLeavesTheTargetEmpty) {
  std::vector<std::uint8_t> f = file;
  // Second block's key := first block's key.
  std::size_t second = kH + map::kMapFileBlockHeaderBytes;
  std::uint32_t stored = 0;
  for (std::size_t i = 0; i < map::kMapFileMaskBytes; ++i) {
    stored += static_cast<std::uint32_t>(__builtin_popcount(f[kH + 12 + i]));
  }
  second += std::size_t{stored} * map::kMapFileVoxelBytes;
  std::copy(f.begin() + kH, f.begin() + kH + 12, f.begin() + static_cast<long>(second));
  reseal(f);
  SpanSource probe(f);
  EXPECT_EQ(map::verify_map_file(probe, target.map), Status::kOk);
  EXPECT_EQ(load(f), Status::kCorrupt);
  EXPECT_EQ(target.map.block_count(), 0u);
  EXPECT_EQ(target.map.stats().known_voxels, 0u);
  EXPECT_EQ(check_map_invariants(target.map), "");
}

TEST_F(Crafted, BlockKeyBeyondTheExtentIsCorrupt) {
  std::vector<std::uint8_t> f = file;
  set_u32(f, kH, static_cast<std::uint32_t>(-(1 << 17) - 1));
  EXPECT_EQ(load_resealed(f), Status::kCorrupt);
  EXPECT_TRUE(target_unchanged());
}

TEST_F(Crafted, AppendedBlockBeyondTheCountIsCorrupt) {
  std::vector<std::uint8_t> f = file;
  f.insert(f.end(), map::kMapFileBlockHeaderBytes, 0);
  set_u32(f, f.size() - map::kMapFileBlockHeaderBytes, 0x7FFF);
  EXPECT_EQ(load_resealed(f), Status::kCorrupt);
  EXPECT_TRUE(target_unchanged());
}

TEST_F(Crafted, WrongKnownVoxelCountIsCorrupt) {
  std::vector<std::uint8_t> f = file;
  f[48] ^= 1;
  EXPECT_EQ(load_resealed(f), Status::kCorrupt);
  EXPECT_TRUE(target_unchanged());
}

TEST_F(Crafted, NonZeroReservedHeaderBytesAreCorrupt) {
  std::vector<std::uint8_t> f = file;
  f[80] = 1;
  EXPECT_EQ(load_resealed(f), Status::kCorrupt);
  EXPECT_TRUE(target_unchanged());
}

TEST_F(Crafted, SessionCounterBeyondTheMapsRangeIsCorrupt) {
  std::vector<std::uint8_t> f = file;
  set_u32(f, 32, 0x10000);
  EXPECT_EQ(load_resealed(f), Status::kCorrupt);
  EXPECT_TRUE(target_unchanged());
}

}  // namespace
}  // namespace revisit::test
