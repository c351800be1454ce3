// DynamicMap's hashed insertion path: rays traced through the scan scratch's blocks (the rays
// that do not fit the dense grid, or every ray without it).
#include <cstring>

#include "core/map/dynamic_map.hpp"
#include "core/map/dynamic_map_detail.hpp"
#include "core/map/voxel_ray.hpp"

namespace revisit::map {

using namespace detail;  // NOLINT(google-build-using-namespace): the implementation's own helpers

// The traversal of VoxelRay (same selection and parameter updates, so the same voxels), unrolled
// per axis. The current voxel is a bit m in word w of the block's miss mask (word = local z, bit =
// local x + 8 y), so a step is a rotate or a word move; marks gather in a register until w
// changes. Per-axis countdowns to the next block crossing keep the block lookups off the loop.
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
  const std::int32_t* k = ray.key();
  std::int32_t bx = k[0] >> 3;
  std::int32_t by = k[1] >> 3;
  std::int32_t bz = k[2] >> 3;
  constexpr std::int32_t sx = PX ? 1 : -1;
  constexpr std::int32_t sy = PY ? 1 : -1;
  constexpr std::int32_t sz = PZ ? 1 : -1;
  const std::uint32_t lx = static_cast<std::uint32_t>(k[0] & 7);
  const std::uint32_t ly = static_cast<std::uint32_t>(k[1] & 7);
  const std::uint32_t lz = static_cast<std::uint32_t>(k[2] & 7);
  std::uint32_t cx, rx, cy, ry, cz, rz;
  bool xx, xy, xz;
  start_run(ray.left(0), sx > 0 ? 8 - lx : lx + 1, cx, rx, xx);
  start_run(ray.left(1), sy > 0 ? 8 - ly : ly + 1, cy, ry, xy);
  start_run(ray.left(2), sz > 0 ? 8 - lz : lz + 1, cz, rz, xz);
  double tx = ray.t_max(0);
  double ty = ray.t_max(1);
  double tz = ray.t_max(2);
  const double dtx = ray.t_delta(0);
  const double dty = ray.t_delta(1);
  const double dtz = ray.t_delta(2);
  constexpr unsigned rot_x = PX ? 1u : 63u;
  constexpr unsigned rot_y = PY ? 8u : 56u;
  int active = (ray.left(0) != 0) + (ray.left(1) != 0) + (ray.left(2) != 0);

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
  std::uint64_t* base = first != nullptr ? first->miss : spare;
  std::uint32_t entered_left = ray.remaining();  // steps left when the block was entered
  std::uint64_t dropped = 0;
  std::uint64_t* w = base + lz;
  std::uint64_t m = std::uint64_t{1} << (lx + 8 * ly);
  std::uint64_t acc = 0;

  // Leaves the current block for (bx, by, bz); w keeps its word index unless reset.
  // dir = 2 * axis + (step > 0).
  auto switch_block = [&](int dir) {
    *w |= acc;
    acc = 0;
    if (base == spare) dropped += entered_left - (cx + rx + cy + ry + cz + rz);
    const std::ptrdiff_t wi = w - base;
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
        entered_left = cx + rx + cy + ry + cz + rz;
      }
    }
    cur = e;
    base = e != kNone ? scan_blocks_[e].miss : spare;
    w = base + wi;
  };

  if (active > 0) {
    for (;;) {
      acc |= m;
      if (tx < ty && tx < tz) {
        tx += dtx;
        m = rotl(m, rot_x);
        opaque(m);
        if (--cx == 0) {
          if (xx) {
            // The rotate wrapped into the neighbouring row: x 7 -> 0 (or 0 -> 7) keeps the row.
            m = rotl(m, PX ? 56u : 8u);
            bx += sx;
            start_run(rx, 8, cx, rx, xx);
            switch_block(sx > 0 ? 1 : 0);
          }
          if (cx == 0) {
            tx = VoxelRay::kNever;
            if (--active == 0) break;
          }
        }
      } else if (ty < tz) {
        ty += dty;
        m = rotl(m, rot_y);
        opaque(m);
        if (--cy == 0) {
          if (xy) {
            // The rotate already wrapped y 7 -> 0 (or 0 -> 7) within the word.
            by += sy;
            start_run(ry, 8, cy, ry, xy);
            switch_block(sy > 0 ? 3 : 2);
          }
          if (cy == 0) {
            ty = VoxelRay::kNever;
            if (--active == 0) break;
          }
        }
      } else {
        tz += dtz;
        *w |= acc;
        acc = 0;
        w += sz;
        if (--cz == 0) {
          if (xz) {
            bz += sz;
            start_run(rz, 8, cz, rz, xz);
            w = base + (sz > 0 ? 0 : 7);
            switch_block(sz > 0 ? 5 : 4);
          }
          if (cz == 0) {
            tz = VoxelRay::kNever;
            if (--active == 0) break;
          }
        }
      }
    }
  }
  *w |= acc;
  if (hit_end) w[8] |= m;  // the hit mask follows the miss mask
  if (base == spare) dropped += entered_left + (hit_end ? 1u : 0u);
  counters_.dropped_updates += dropped;
}

}  // namespace revisit::map
