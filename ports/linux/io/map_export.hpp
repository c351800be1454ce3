#pragma once
#include <cstdint>
#include <memory>
#include <string>

#include "core/map/dynamic_map.hpp"

namespace octomap {
class OcTree;
}

namespace revisit::io {

struct ExportCounts {
  std::uint64_t voxels_written = 0;
  // Known voxels beyond OctoMap's extent (|key| >= 32768 per axis), left out of a .bt.
  std::uint64_t voxels_outside_octomap = 0;
};

// An OcTree with the map's resolution and occupancy parameters in which every known voxel has
// the map's clamped log-odds (leaves at full depth; inner nodes updated). Unknown stays unknown.
std::unique_ptr<octomap::OcTree> octree_from_map(const map::DynamicMap& map, ExportCounts* counts);

// The same tree written as an OctoMap .bt (maximum likelihood, pruned: what octovis opens).
bool write_bt(const map::DynamicMap& map, const std::string& path, ExportCounts* counts,
              std::string* error);

// The centres of the occupied voxels as a PLY point cloud (binary little endian float x y z, or
// ASCII). *count receives the number of points.
bool write_occupied_ply(const map::DynamicMap& map, const std::string& path, bool ascii,
                        std::uint64_t* count, std::string* error);

}  // namespace revisit::io
