#include "ports/linux/io/map_export.hpp"

#include <octomap/OcTree.h>

#include <cerrno>
#include <cstdio>
#include <cstring>
#include <vector>

#include "ports/linux/io/quiet_stderr.hpp"
#include "ports/linux/io/voxel_sets.hpp"

namespace revisit::io {

std::unique_ptr<octomap::OcTree> octree_from_map(const map::DynamicMap& map, ExportCounts* counts) {
  auto tree = std::make_unique<octomap::OcTree>(static_cast<double>(map.resolution_m()));
  const map::OccupancyParams& p = map.config().params;
  // The tree clamps what it is given to its own thresholds, so give it the map's.
  tree->setClampingThresMin(p.clamp_min);
  tree->setClampingThresMax(p.clamp_max);
  tree->setProbHit(p.prob_hit >= 1.0f ? p.clamp_max : p.prob_hit);
  tree->setProbMiss(p.prob_miss);
  tree->setOccupancyThres(0.5);
  ExportCounts local;
  map.for_each_known_voxel([&](const map::VoxelKey& key, const map::Voxel& v) {
    const std::int32_t kx = key.x + kOctomapKeyOffset;
    const std::int32_t ky = key.y + kOctomapKeyOffset;
    const std::int32_t kz = key.z + kOctomapKeyOffset;
    if (kx < 0 || ky < 0 || kz < 0 || kx > 65535 || ky > 65535 || kz > 65535) {
      ++local.voxels_outside_octomap;
      return;
    }
    const octomap::OcTreeKey okey(static_cast<octomap::key_type>(kx),
                                  static_cast<octomap::key_type>(ky),
                                  static_cast<octomap::key_type>(kz));
    tree->setNodeValue(okey, static_cast<float>(map::log_odds(v)) / map::kLogOddsScale,
                       /*lazy_eval=*/true);
    ++local.voxels_written;
  });
  tree->updateInnerOccupancy();
  if (counts != nullptr) *counts = local;
  return tree;
}

bool write_bt(const map::DynamicMap& map, const std::string& path, ExportCounts* counts,
              std::string* error) {
  std::unique_ptr<octomap::OcTree> tree = octree_from_map(map, counts);
  bool written = false;
  {
    QuietStderr quiet;
    written = tree->writeBinary(path);
  }
  if (!written) {
    *error = "cannot write " + path;
    return false;
  }
  return true;
}

bool write_occupied_ply(const map::DynamicMap& map, const std::string& path, bool ascii,
                        std::uint64_t* count, std::string* error) {
  std::vector<float> xyz;
  map.for_each_known_voxel([&](const map::VoxelKey& key, const map::Voxel& v) {
    if (map::state_of(v) != map::VoxelState::kOccupied) return;
    const Eigen::Vector3f c = map.center_of(key);
    xyz.insert(xyz.end(), {c.x(), c.y(), c.z()});
  });
  const std::size_t n = xyz.size() / 3;
  std::FILE* f = std::fopen(path.c_str(), ascii ? "w" : "wb");
  if (f == nullptr) {
    *error = "cannot write " + path + ": " + std::strerror(errno);
    return false;
  }
  std::fprintf(f,
               "ply\nformat %s 1.0\ncomment occupied voxel centres, revisit, resolution %g m\n"
               "element vertex %zu\nproperty float x\nproperty float y\nproperty float z\n"
               "end_header\n",
               ascii ? "ascii" : "binary_little_endian", static_cast<double>(map.resolution_m()),
               n);
  if (ascii) {
    for (std::size_t i = 0; i < n; ++i) {
      std::fprintf(f, "%.9g %.9g %.9g\n", static_cast<double>(xyz[3 * i]),
                   static_cast<double>(xyz[3 * i + 1]), static_cast<double>(xyz[3 * i + 2]));
    }
  } else {
    static_assert(sizeof(float) == 4, "PLY floats are 4 bytes");
    // Host is little endian (x86-64, aarch64); the header says so.
    std::fwrite(xyz.data(), sizeof(float), xyz.size(), f);
  }
  const bool ok = std::ferror(f) == 0;
  if (std::fclose(f) != 0 || !ok) {
    *error = "error writing " + path;
    return false;
  }
  *count = n;
  return true;
}

}  // namespace revisit::io
