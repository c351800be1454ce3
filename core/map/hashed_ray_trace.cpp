// DynamicMap's hashed insertion path: rays traced through the scan scratch's blocks (the rays
// that do not fit the dense grid, or every ray without it).
#include <cstring>

#include "core/map/dynamic_map.hpp"
#include "core/map/dynamic_map_detail.hpp"
#include "core/map/voxel_ray.hpp"

namespace revisit::map {

using namespace detail;  // NOLINT(google-build-using-namespace): the implementation's own helpers

// The traversal of VoxelRay (same selection and parameter updates, so the same voxels) as a
// BlockWalk (dynamic_map_detail.hpp) through the scan scratch's blocks. Per-axis countdowns to
// the next block crossing keep the block lookups off the loop.
void DynamicMap::trace_ray(const double a[3], const double b[3], const std::int32_t ka[3],
                           const std::int32_t kb[3], bool hit_end) {
  const VoxelRay ray(a, b, ka, kb);
  const unsigned signs = (ray.step_of(0) > 0 ? 1u : 0u) | (ray.step_of(1) > 0 ? 2u : 0u) |
                         (ray.step_of(2) > 0 ? 4u : 0u);
  switch (signs) {
    case 0:
      trace_ray_signed<false, false, false>(ray, hit_end);
      break;
    case 1:
      trace_ray_signed<true, false, false>(ray, hit_end);
      break;
    case 2:
      trace_ray_signed<false, true, false>(ray, hit_end);
      break;
    case 3:
      trace_ray_signed<true, true, false>(ray, hit_end);
      break;
    case 4:
      trace_ray_signed<false, false, true>(ray, hit_end);
      break;
    case 5:
      trace_ray_signed<true, false, true>(ray, hit_end);
      break;
    case 6:
      trace_ray_signed<false, true, true>(ray, hit_end);
      break;
    default:
      trace_ray_signed<true, true, true>(ray, hit_end);
      break;
  }
}

// Directions are template parameters so every rotate and shift is by a constant.
template <bool PX, bool PY, bool PZ>
void DynamicMap::trace_ray_signed(const VoxelRay& ray, bool hit_end) {
  const std::int32_t* key = ray.key();
  std::int32_t bx = key[0] >> 3;
  std::int32_t by = key[1] >> 3;
  std::int32_t bz = key[2] >> 3;
  constexpr std::int32_t sx = PX ? 1 : -1;
  constexpr std::int32_t sy = PY ? 1 : -1;
  constexpr std::int32_t sz = PZ ? 1 : -1;
  const std::uint32_t lx = static_cast<std::uint32_t>(key[0] & 7);
  const std::uint32_t ly = static_cast<std::uint32_t>(key[1] & 7);
  const std::uint32_t lz = static_cast<std::uint32_t>(key[2] & 7);
  BlockWalk k;
  start_run(ray.left(0), sx > 0 ? 8 - lx : lx + 1, k.cx, k.rx, k.xx);
  start_run(ray.left(1), sy > 0 ? 8 - ly : ly + 1, k.cy, k.ry, k.xy);
  start_run(ray.left(2), sz > 0 ? 8 - lz : lz + 1, k.cz, k.rz, k.xz);
  k.tx = ray.t_max(0);
  k.ty = ray.t_max(1);
  k.tz = ray.t_max(2);
  k.dtx = ray.t_delta(0);
  k.dty = ray.t_delta(1);
  k.dtz = ray.t_delta(2);
  k.active = (ray.left(0) != 0) + (ray.left(1) != 0) + (ray.left(2) != 0);

  std::uint64_t* const spare = spare_masks_;
  // Every ray of a scan starts in the origin's block: look it up once per scan (and again only
  // after a flush retired its entry).
  ScanBlock* first;
  if (origin_entry_ != kNone && origin_flushes_ == counters_.scan_flushes) {
    first = &scan_blocks_[origin_entry_];
  } else {
    first = scan_block_at(bx, by, bz);
    if (first != nullptr) {
      origin_entry_ = static_cast<std::uint32_t>(first - scan_blocks_);
      origin_flushes_ = counters_.scan_flushes;
    }
  }
  std::uint32_t cur = first != nullptr ? static_cast<std::uint32_t>(first - scan_blocks_) : kNone;
  k.base = first != nullptr ? first->miss : spare;
  std::uint32_t entered_left = ray.remaining();  // steps left when the block was entered
  std::uint64_t dropped = 0;
  k.w = k.base + lz;
  k.m = std::uint64_t{1} << (lx + 8 * ly);
  k.acc = 0;

  // Leaves the current block through face dir for its neighbour: one lookup, unless an earlier
  // ray of the scan crossed the same face. Updates for a block that could not be allocated go
  // to the spare mask and are counted as dropped.
  walk_blocks<PX, PY, PZ>(k, [&](int dir, std::uint32_t left) {
    const int axis = dir >> 1;
    (axis == 0 ? bx : axis == 1 ? by : bz) += (dir & 1) != 0 ? 1 : -1;
    if (cur == kNone) dropped += entered_left - left;
    std::uint32_t e = cur != kNone ? scan_blocks_[cur].neighbour[dir] : kNone;
    if (e == kNone) {
      const std::uint64_t flushes = counters_.scan_flushes;
      ScanBlock* sb = scan_block_at(bx, by, bz);
      if (sb != nullptr) {
        e = static_cast<std::uint32_t>(sb - scan_blocks_);
        // A flush inside scan_block_at retired cur's entry: link only live entries.
        if (cur != kNone && flushes == counters_.scan_flushes) {
          scan_blocks_[cur].neighbour[dir] = e;
          sb->neighbour[dir ^ 1] = cur;
        }
      } else {
        entered_left = left;
      }
    }
    cur = e;
    return e != kNone ? scan_blocks_[e].miss : spare;
  });
  *k.w |= k.acc;
  if (hit_end) k.w[8] |= k.m;  // the hit mask follows the miss mask
  if (cur == kNone) dropped += entered_left + (hit_end ? 1u : 0u);
  counters_.dropped_updates += dropped;
}

}  // namespace revisit::map
