#pragma once
#include <ccd/ccd.h>

#include <cstdint>

#include "core/common/status.hpp"
#include "core/map/block_source.hpp"
#include "core/map/map_types.hpp"
#include "core/plan/body_config.hpp"
#include "core/plan/edge_checker.hpp"

namespace revisit::plan {

struct MapCheckerConfig {
  BodyConfig body;
  // Edges whose end points leave these bounds are blocked.
  Aabb bounds{{-1.0e4f, -1.0e4f, -1.0e4f}, {1.0e4f, 1.0e4f, 1.0e4f}};
  bool unknown_traversable = false;
  // The narrow phase tests the body grown by this much, so that no verdict hinges on the last
  // bit of a touching contact (and float and double libccd builds agree). Negative: 1% of the
  // voxel size.
  float margin_m = -1.0f;
  // Bounded work: an edge whose swept body spans more voxels than this is reported blocked.
  std::uint32_t max_voxels_per_edge = 1u << 18;
};

struct MapCheckerStats {
  std::uint64_t edges_checked = 0;
  std::uint64_t edges_blocked = 0;
  std::uint64_t edges_out_of_bounds = 0;  // an end point outside the bounds or not finite
  std::uint64_t edges_too_big = 0;        // more voxels than max_voxels_per_edge
  std::uint64_t voxels_visited = 0;       // state() look-ups
  std::uint64_t voxels_sure_hit = 0;      // blocked voxel centre inside the swept body
  std::uint64_t voxels_exact = 0;         // settled by the exact cylinder / box test, no GJK
  std::uint64_t gjk_calls = 0;
  std::uint64_t block_lookups = 0;  // BlockSource::block() calls (with a block source)
};

// Checks the swept robot body along an edge against the occupied (and, unless traversable,
// unknown) voxels of an OccupancyQuery. Broadphase: only voxels within the body's bounding
// radius of the segment are enumerated (nested slab clipping), a blocked voxel whose centre is
// farther than bounding radius + half-diagonal is skipped, one whose centre lies within the
// inscribed radius collides at once, and the rest go to libccd's GJK (ccdGJKIntersect: no
// allocation) of the swept body (Minkowski sum of body and segment) against the voxel cube.
class MapEdgeChecker final : public EdgeChecker {
 public:
  // kInvalidArgument for a bad body, bounds or margin, or a null map / non-positive resolution.
  Status init(const MapCheckerConfig& config, const map::OccupancyQuery* map);
  // Swaps the map (same resolution rules); kInvalidArgument keeps the old one. Forgets any
  // block source.
  Status set_map(const map::OccupancyQuery* map);
  // Optional faster reads of the same map: voxel states come from its blocks (one look-up per
  // block an edge's swept body touches instead of one per voxel). Verdicts are unchanged; the
  // source must describe the map given to init()/set_map(). nullptr goes back to state().
  void set_block_source(const map::BlockSource* blocks) { blocks_ = blocks; }

  bool edge_free(const Vec3f& from, const Vec3f& to) override;

  // Memory for a column grid: one 64-bit word of blocked bits per (x, y) voxel column of the
  // bounds grown by the body's reach. While a map is held, edges then test whole columns of
  // voxels at once (the words are filled by hold_map() when the bounds fit: at most `count`
  // columns and 64 voxels high). nullptr / 0: none.
  void set_column_memory(std::uint64_t* words, std::size_t count);
  // Words a column grid over `bounds` needs at `resolution_m` for `body` (0: more than 64
  // voxels high or not finite).
  static std::size_t column_words(const Aabb& bounds, const BodyConfig& body, float margin_m,
                                  float resolution_m);
  void hold_map() override;
  void release_map() override { columns_ready_ = false; }
  bool columns_ready() const { return columns_ready_; }

  const MapCheckerStats& stats() const { return stats_; }
  void reset_stats() { stats_ = MapCheckerStats{}; }
  const MapCheckerConfig& config() const { return config_; }
  float margin_m() const { return margin_m_; }

 private:
  bool blocked(map::VoxelState s) const {
    return s == map::VoxelState::kOccupied ||
           (s == map::VoxelState::kUnknown && !config_.unknown_traversable);
  }
  bool voxel_hits(const Vec3f& a, const Vec3f& b, const map::VoxelKey& key);
  // state() of `key`, through the block source's cache when there is one.
  map::VoxelState state_at(const map::VoxelKey& key);
  // The block source's block (bx, by, bz) through the per-call cache.
  const map::Voxel* block_at(std::int32_t bx, std::int32_t by, std::int32_t bz);
  // blocked(state_at(key)), from the column grid when it holds the voxel.
  bool blocked_at(const map::VoxelKey& key);
  // The column grid's word of (ix, iy), or nullptr outside it.
  const std::uint64_t* column_at(std::int32_t ix, std::int32_t iy) const;

  // Block pointers looked up during the current edge_free() call (the map may change between
  // calls, so entries are stamped with the call's generation).
  struct BlockCacheEntry {
    std::int32_t x = 0, y = 0, z = 0;
    std::uint32_t generation = 0;
    const map::Voxel* voxels = nullptr;
  };
  static constexpr std::uint32_t kBlockCacheSize = 64;
  const map::BlockSource* blocks_ = nullptr;
  BlockCacheEntry block_cache_[kBlockCacheSize];
  std::uint32_t generation_ = 0;

  // Column grid: bit z - column_lo_[2] of word (x - lo_x) + (y - lo_y) * column_dim_[0] is set
  // when voxel (x, y, z) is blocked.
  std::uint64_t* columns_ = nullptr;
  std::size_t column_capacity_ = 0;
  bool columns_ready_ = false;
  std::int32_t column_lo_[3] = {};
  std::int32_t column_dim_[3] = {};

  MapCheckerConfig config_;
  const map::OccupancyQuery* map_ = nullptr;
  float res_m_ = 0.0f;
  float margin_m_ = 0.0f;
  float enum_radius_m_ = 0.0f;  // bounding radius + margin
  float skip_dist_m_ = 0.0f;    // bounding radius + half diagonal + margin
  float sure_dist_m_ = 0.0f;    // inscribed radius
  ccd_t ccd_{};
  MapCheckerStats stats_;
};

}  // namespace revisit::plan
