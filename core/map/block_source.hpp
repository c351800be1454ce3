#pragma once
#include "core/map/map_types.hpp"
#include "core/map/voxel.hpp"

namespace revisit::map {

// Block-granular read access to a voxel map: one virtual call per 8x8x8 block, then plain array
// reads inside it. Readers that walk many neighbouring voxels (gain rays, swept bodies) use it
// instead of a hashed look-up per voxel.
class BlockSource {
 public:
  // The 512 raw voxels of block `block` (block coordinates = voxel key >> 3), indexed by
  // local_index(); nullptr when the block holds no observation (every voxel unknown). Valid
  // until the map next changes.
  virtual const Voxel* block(const VoxelKey& block) const = 0;

 protected:
  ~BlockSource() = default;
};

}  // namespace revisit::map
