#include <gtest/gtest.h>
#include <octomap/OcTree.h>
#include <unistd.h>

#include <algorithm>
#include <cstdio>
#include <cstring>
#include <filesystem>
#include <fstream>
#include <iterator>
#include <memory>
#include <string>
#include <vector>

#include "core/map/dynamic_map.hpp"
#include "ports/linux/io/map_export.hpp"
#include "ports/linux/io/map_file_io.hpp"
#include "ports/linux/io/voxel_sets.hpp"

namespace revisit::io {
namespace {

std::string temp_path(const std::string& name) {
  return (std::filesystem::temp_directory_path() /
          ("revisit_" + std::to_string(::getpid()) + "_" + name))
      .string();
}

// A map at 0.1 m with two scans of a wall 2 m in front of the sensor (some voxels seen twice,
// free space in front, a few points beyond max range).
class MapExport : public ::testing::Test {
 protected:
  void SetUp() override {
    map::MapConfig config;
    config.resolution_m = 0.1f;
    config.block_capacity = 256;
    memory_.resize(map::DynamicMap::required_bytes(config));
    ASSERT_EQ(map_.init(config, memory_.data(), memory_.size()), Status::kOk);
    for (int scan = 0; scan < 2; ++scan) {
      const float origin[3] = {0.05f + 0.3f * static_cast<float>(scan), -0.45f, 0.13f};
      std::vector<float> points;
      for (int i = -5; i <= 5; ++i) {
        for (int j = -5; j <= 5; ++j) {
          points.insert(points.end(),
                        {2.03f, 0.1f * static_cast<float>(i), 0.1f * static_cast<float>(j)});
        }
      }
      points.insert(points.end(), {-6.0f, 0.0f, 0.0f});  // beyond max range: free only
      ASSERT_EQ(map_.insert_scan(origin, points.data(), points.size() / 3, 4.0f), Status::kOk);
    }
  }

  std::vector<std::uint8_t> memory_;
  map::DynamicMap map_;
};

TEST_F(MapExport, OctreeHoldsEveryKnownVoxelWithItsLogOdds) {
  ExportCounts counts;
  std::unique_ptr<octomap::OcTree> tree = octree_from_map(map_, &counts);
  EXPECT_EQ(counts.voxels_written, map_.stats().known_voxels);
  EXPECT_EQ(counts.voxels_outside_octomap, 0u);
  std::uint64_t checked = 0;
  map_.for_each_known_voxel([&](const map::VoxelKey& k, const map::Voxel& v) {
    const octomap::OcTreeKey okey(static_cast<octomap::key_type>(k.x + kOctomapKeyOffset),
                                  static_cast<octomap::key_type>(k.y + kOctomapKeyOffset),
                                  static_cast<octomap::key_type>(k.z + kOctomapKeyOffset));
    const octomap::OcTreeNode* node = tree->search(okey);
    ASSERT_NE(node, nullptr);
    EXPECT_FLOAT_EQ(node->getLogOdds(), static_cast<float>(map::log_odds(v)) / map::kLogOddsScale);
    ++checked;
  });
  EXPECT_GT(checked, 100u);
}

TEST_F(MapExport, BtReadsBackWithTheSameOccupiedAndFreeVoxels) {
  const std::string path = temp_path("map.bt");
  ExportCounts counts;
  std::string error;
  ASSERT_TRUE(write_bt(map_, path, &counts, &error)) << error;
  octomap::OcTree back(0.1);
  ASSERT_TRUE(back.readBinary(path));
  EXPECT_FLOAT_EQ(static_cast<float>(back.getResolution()), 0.1f);
  const VoxelSets ours = map_voxel_sets(map_);
  const VoxelSets theirs = octree_voxel_sets(back);
  EXPECT_FALSE(ours.occupied.empty());
  EXPECT_FALSE(ours.free.empty());
  EXPECT_EQ(ours.occupied, theirs.occupied);
  EXPECT_EQ(ours.free, theirs.free);
  std::remove(path.c_str());
}

TEST_F(MapExport, BinaryPlyHasOneCentrePerOccupiedVoxel) {
  const std::string path = temp_path("occupied.ply");
  std::uint64_t n = 0;
  std::string error;
  ASSERT_TRUE(write_occupied_ply(map_, path, /*ascii=*/false, &n, &error)) << error;
  EXPECT_EQ(n, map_voxel_sets(map_).occupied.size());
  std::ifstream in(path, std::ios::binary);
  const std::string bytes((std::istreambuf_iterator<char>(in)), std::istreambuf_iterator<char>());
  const std::size_t header_end = bytes.find("end_header\n");
  ASSERT_NE(header_end, std::string::npos);
  EXPECT_NE(bytes.find("format binary_little_endian 1.0"), std::string::npos);
  EXPECT_NE(bytes.find("element vertex " + std::to_string(n) + "\n"), std::string::npos);
  EXPECT_EQ(bytes.size() - (header_end + 11), n * 12);
  // Every stored point is the centre of an occupied voxel.
  for (std::uint64_t i = 0; i < n; ++i) {
    float p[3];
    std::memcpy(p, bytes.data() + header_end + 11 + 12 * i, 12);
    EXPECT_EQ(map_.state_at(Eigen::Vector3f(p[0], p[1], p[2])), map::VoxelState::kOccupied);
  }
  std::remove(path.c_str());
}

TEST_F(MapExport, AsciiPlyHasOneLinePerOccupiedVoxel) {
  const std::string path = temp_path("occupied_ascii.ply");
  std::uint64_t n = 0;
  std::string error;
  ASSERT_TRUE(write_occupied_ply(map_, path, /*ascii=*/true, &n, &error)) << error;
  std::ifstream in(path);
  std::string line;
  std::uint64_t lines_after_header = 0;
  bool in_body = false;
  while (std::getline(in, line)) {
    if (in_body) ++lines_after_header;
    if (line == "end_header") in_body = true;
  }
  EXPECT_EQ(lines_after_header, n);
  std::remove(path.c_str());
}

TEST_F(MapExport, RvmFileRoundTripsEveryVoxelBitExactly) {
  const std::string path = temp_path("map.rvm");
  std::string error;
  ASSERT_TRUE(save_map_file(map_, path, &error)) << error;
  EXPECT_FALSE(std::filesystem::exists(path + ".tmp-" + std::to_string(::getpid())));
  LoadedMap loaded;
  ASSERT_TRUE(load_map_file(path, 0, &loaded, &error)) << error;
  EXPECT_EQ(loaded.map.stats().known_voxels, map_.stats().known_voxels);
  std::uint64_t compared = 0;
  map_.for_each_known_voxel([&](const map::VoxelKey& k, const map::Voxel& v) {
    const map::Voxel* w = loaded.map.find_voxel(k);
    ASSERT_NE(w, nullptr);
    EXPECT_EQ(std::memcmp(w, &v, sizeof(v)), 0);
    ++compared;
  });
  EXPECT_EQ(compared, map_.stats().known_voxels);
  std::remove(path.c_str());
}

TEST_F(MapExport, FailedRvmSaveLeavesThePreviousFile) {
  const std::string path = temp_path("keep.rvm");
  std::string error;
  ASSERT_TRUE(save_map_file(map_, path, &error)) << error;
  map::DynamicMap other;  // not initialised: saving it fails
  EXPECT_FALSE(save_map_file(other, path, &error));
  EXPECT_FALSE(std::filesystem::exists(path + ".tmp-" + std::to_string(::getpid())));
  LoadedMap loaded;
  ASSERT_TRUE(load_map_file(path, 0, &loaded, &error)) << error;
  EXPECT_EQ(loaded.map.stats().known_voxels, map_.stats().known_voxels);
  std::remove(path.c_str());
}

TEST(MapFileIo, LoadingAMissingOrCorruptFileIsAnError) {
  LoadedMap loaded;
  std::string error;
  EXPECT_FALSE(load_map_file("/nonexistent/map.rvm", 0, &loaded, &error));
  EXPECT_NE(error.find("cannot open"), std::string::npos);
  const std::string path = temp_path("garbage.rvm");
  std::ofstream(path, std::ios::binary) << "not a map at all, just some text";
  EXPECT_FALSE(load_map_file(path, 0, &loaded, &error));
  EXPECT_FALSE(error.empty());
  std::remove(path.c_str());
}

TEST(VoxelSets, PrunedOctreeLeavesExpandToEveryVoxelTheyCover) {
  octomap::OcTree tree(0.1);
  // The 8 voxels of one depth-15 node, all free: pruning merges them into one leaf.
  for (int dz = 0; dz < 2; ++dz)
    for (int dy = 0; dy < 2; ++dy)
      for (int dx = 0; dx < 2; ++dx)
        tree.updateNode(octomap::OcTreeKey(static_cast<octomap::key_type>(32768 + dx),
                                           static_cast<octomap::key_type>(32768 + dy),
                                           static_cast<octomap::key_type>(32768 + dz)),
                        false);
  tree.updateNode(octomap::OcTreeKey(32760, 32770, 32768), true);
  tree.prune();
  std::size_t leaves = 0;
  for (auto it = tree.begin_leafs(); it != tree.end_leafs(); ++it) ++leaves;
  ASSERT_EQ(leaves, 2u);  // the merged free node and the occupied voxel
  const VoxelSets sets = octree_voxel_sets(tree);
  std::vector<std::uint64_t> expected_free;
  for (int dz = 0; dz < 2; ++dz)
    for (int dy = 0; dy < 2; ++dy)
      for (int dx = 0; dx < 2; ++dx) expected_free.push_back(pack_key({dx, dy, dz}));
  std::sort(expected_free.begin(), expected_free.end());
  EXPECT_EQ(sets.free, expected_free);
  EXPECT_EQ(sets.occupied, std::vector<std::uint64_t>{pack_key({-8, 2, 0})});
}

TEST(VoxelSets, JaccardCountsTheSharedFraction) {
  EXPECT_DOUBLE_EQ(jaccard({1, 2, 3, 4}, {3, 4, 5}), 2.0 / 5.0);
  EXPECT_DOUBLE_EQ(jaccard({1, 2}, {1, 2}), 1.0);
  EXPECT_DOUBLE_EQ(jaccard({1}, {2}), 0.0);
  EXPECT_DOUBLE_EQ(jaccard({}, {}), 1.0);
  EXPECT_DOUBLE_EQ(jaccard({}, {7}), 0.0);
}

TEST(VoxelSets, PackKeyOrdersAndSeparatesNegativeCoordinates) {
  EXPECT_NE(pack_key({-1, 0, 0}), pack_key({0, 0, 0}));
  EXPECT_NE(pack_key({0, -1, 0}), pack_key({0, 0, -1}));
  EXPECT_LT(pack_key({-1, 5, 5}), pack_key({0, -5, -5}));
  EXPECT_EQ(pack_key({map::kMaxVoxelCoord, map::kMaxVoxelCoord, map::kMaxVoxelCoord}) >> 63, 0u);
}

}  // namespace
}  // namespace revisit::io
