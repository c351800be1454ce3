#pragma once
#include <cstdint>

#include "core/map/block_source.hpp"
#include "core/map/dynamic_map.hpp"
#include "core/map/map_types.hpp"
#include "core/map/voxel.hpp"

namespace revisit::explore {

// Read-only, block-granular view of a voxel map for the gain evaluator: one virtual call per
// 8x8x8 block a ray enters, then plain array reads inside the block. The dynamic map adapts
// through DynamicMapSource; tests hand-build blocks behind the same interface.
class VoxelSource : public map::BlockSource {
 public:
  virtual float resolution_m() const = 0;
  // The open session (voxels stamped with it were observed in it), or 0 outside a session.
  virtual std::uint32_t open_session() const = 0;
  // The session the map counts "sessions since last seen" from (the open or last one).
  virtual std::uint32_t current_session() const = 0;

 protected:
  ~VoxelSource() = default;
};

// DynamicMap behind VoxelSource. find_voxel() of a block's first voxel is the block's array.
class DynamicMapSource final : public VoxelSource {
 public:
  explicit DynamicMapSource(const map::DynamicMap* map = nullptr) : map_(map) {}
  void set_map(const map::DynamicMap* map) { map_ = map; }

  float resolution_m() const override { return map_->resolution_m(); }
  const map::Voxel* block(const map::VoxelKey& b) const override {
    const map::VoxelKey origin = map::block_origin(b);
    if (!map::DynamicMap::in_extent(origin)) return nullptr;
    return map_->find_voxel(origin);
  }
  std::uint32_t open_session() const override {
    return map_->in_session() ? map_->current_session() : 0u;
  }
  std::uint32_t current_session() const override { return map_->current_session(); }

 private:
  const map::DynamicMap* map_;
};

}  // namespace revisit::explore
