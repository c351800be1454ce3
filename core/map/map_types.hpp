#pragma once
#include <cstdint>

namespace revisit::map {

// Integer voxel coordinates: voxel k spans [k*res, (k+1)*res) on each axis (OctoMap's convention,
// without its +32768 offset). The map accepts |k| < 2^20 per axis.
struct VoxelKey {
  std::int32_t x = 0;
  std::int32_t y = 0;
  std::int32_t z = 0;
  friend constexpr bool operator==(const VoxelKey& a, const VoxelKey& b) {
    return a.x == b.x && a.y == b.y && a.z == b.z;
  }
  friend constexpr bool operator!=(const VoxelKey& a, const VoxelKey& b) { return !(a == b); }
};

constexpr std::int32_t kMaxVoxelCoord = (1 << 20) - 1;

enum class VoxelState : std::uint8_t { kUnknown = 0, kFree = 1, kOccupied = 2 };

// The read-only occupancy view that planners collision-check against. The dynamic map
// implements it; tests implement it with small hand-built maps.
class OccupancyQuery {
 public:
  virtual float resolution_m() const = 0;
  virtual VoxelState state(const VoxelKey& key) const = 0;

 protected:
  ~OccupancyQuery() = default;
};

}  // namespace revisit::map
