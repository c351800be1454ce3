#include "ports/linux/io/voxel_sets.hpp"

#include <octomap/OcTree.h>

#include <algorithm>

namespace revisit::io {

VoxelSets map_voxel_sets(const map::DynamicMap& map) {
  VoxelSets sets;
  map.for_each_known_voxel([&](const map::VoxelKey& key, const map::Voxel& v) {
    (map::state_of(v) == map::VoxelState::kOccupied ? sets.occupied : sets.free)
        .push_back(pack_key(key));
  });
  std::sort(sets.occupied.begin(), sets.occupied.end());
  std::sort(sets.free.begin(), sets.free.end());
  return sets;
}

VoxelSets octree_voxel_sets(const octomap::OcTree& tree) {
  VoxelSets sets;
  const unsigned max_depth = tree.getTreeDepth();
  for (auto it = tree.begin_leafs(), end = tree.end_leafs(); it != end; ++it) {
    std::vector<std::uint64_t>& out = tree.isNodeOccupied(*it) ? sets.occupied : sets.free;
    const unsigned level = max_depth - it.getDepth();
    const std::int32_t n = std::int32_t{1} << level;
    const octomap::OcTreeKey corner = it.getIndexKey();
    const std::int32_t x0 = std::int32_t{corner[0]} - kOctomapKeyOffset;
    const std::int32_t y0 = std::int32_t{corner[1]} - kOctomapKeyOffset;
    const std::int32_t z0 = std::int32_t{corner[2]} - kOctomapKeyOffset;
    for (std::int32_t dz = 0; dz < n; ++dz) {
      for (std::int32_t dy = 0; dy < n; ++dy) {
        for (std::int32_t dx = 0; dx < n; ++dx) {
          out.push_back(pack_key({x0 + dx, y0 + dy, z0 + dz}));
        }
      }
    }
  }
  std::sort(sets.occupied.begin(), sets.occupied.end());
  std::sort(sets.free.begin(), sets.free.end());
  return sets;
}

double jaccard(const std::vector<std::uint64_t>& a, const std::vector<std::uint64_t>& b) {
  if (a.empty() && b.empty()) return 1.0;
  std::size_t common = 0;
  auto ia = a.begin();
  auto ib = b.begin();
  while (ia != a.end() && ib != b.end()) {
    if (*ia < *ib) {
      ++ia;
    } else if (*ib < *ia) {
      ++ib;
    } else {
      ++common;
      ++ia;
      ++ib;
    }
  }
  const std::size_t united = a.size() + b.size() - common;
  return static_cast<double>(common) / static_cast<double>(united);
}

}  // namespace revisit::io
