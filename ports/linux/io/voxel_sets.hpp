#pragma once
#include <cstdint>
#include <vector>

#include "core/map/dynamic_map.hpp"

namespace octomap {
class OcTree;
}

namespace revisit::io {

// Voxel keys packed into one integer (21 bits per axis, offset by 2^20), so that voxel sets are
// sorted vectors that compare and intersect quickly.
constexpr std::uint64_t pack_key(const map::VoxelKey& k) {
  return (static_cast<std::uint64_t>(k.x + (1 << 20)) << 42) |
         (static_cast<std::uint64_t>(k.y + (1 << 20)) << 21) |
         static_cast<std::uint64_t>(k.z + (1 << 20));
}

// OctoMap's keys are ours plus this offset (key = floor(x / res) + 32768).
constexpr std::int32_t kOctomapKeyOffset = 32768;

// The occupied and free voxels of a map, each a sorted vector of pack_key() values.
struct VoxelSets {
  std::vector<std::uint64_t> occupied;
  std::vector<std::uint64_t> free;
};

VoxelSets map_voxel_sets(const map::DynamicMap& map);
// Every voxel of the tree at full depth: pruned leaves are expanded to the voxels they cover.
// Occupied by the tree's own threshold (isNodeOccupied).
VoxelSets octree_voxel_sets(const octomap::OcTree& tree);

// |a ∩ b| / |a ∪ b| of two sorted vectors without duplicates; 1 when both are empty.
double jaccard(const std::vector<std::uint64_t>& a, const std::vector<std::uint64_t>& b);

}  // namespace revisit::io
