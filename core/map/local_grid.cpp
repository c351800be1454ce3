// DynamicMap's dense per-scan grid: the scalar traversal, the queue for the SIMD kernels, the
// rays they leave, and the flush of the grid's blocks into the pool.
#include <cmath>
#include <cstring>

#include "core/map/dynamic_map.hpp"
#include "core/map/dynamic_map_detail.hpp"
#include "core/map/voxel_ray.hpp"

namespace revisit::map {

using namespace detail;  // NOLINT(google-build-using-namespace): the implementation's own helpers

bool DynamicMap::begin_local_scan(const double a[3], const std::int32_t ka[3]) {
  local_active_ = false;
  if (local_dim_ == 0) return false;
  const std::int32_t h = static_cast<std::int32_t>(local_reach_);
  for (int i = 0; i < 3; ++i) {
    // Every end voxel the grid accepts must be inside the extent.
    if (ka[i] - h < -kMaxVoxelCoord || ka[i] + h > kMaxVoxelCoord) return false;
    local_lo_[i] = (ka[i] >> 3) - local_half_blocks_;
    local_origin_voxel_[i] = ka[i] - 8 * local_lo_[i];
    local_up_[i] = static_cast<double>(ka[i]) + 1.0 - a[i];
    local_down_[i] = a[i] - static_cast<double>(ka[i]);
    const std::uint32_t l = static_cast<std::uint32_t>(ka[i] & 7);
    local_to_pos_[i] = 8 - l;
    local_to_neg_[i] = l + 1;
  }
  local_lz_ = static_cast<std::uint32_t>(ka[2] & 7);
  for (int i = 0; i < 3; ++i) local_box_lo_[i] = local_box_hi_[i] = ka[i];
  for (int l = 0; l < 8; ++l) {
    local_box_lanes_[0][l] = local_box_lanes_[1][l] = ka[1];
    local_box_lanes_[2][l] = local_box_lanes_[3][l] = ka[2];
  }
  local_m0_ = std::uint64_t{1} << ((ka[0] & 7) + 8 * (ka[1] & 7));
  const std::uint32_t c = static_cast<std::uint32_t>(local_half_blocks_);
  local_origin_ = c + local_dim_ * (c + local_dim_ * c);
  local_active_ = true;
  return true;
}

// The grid accepted the ray (both end voxels inside it), so every voxel of it is inside too: the
// traversal's keys move monotonically from floor(a) to floor(b) on each axis.
void DynamicMap::trace_local(const double a[3], const double b[3], const std::int32_t ka[3],
                             const std::int32_t kb[3], bool hit_end) {
  const unsigned signs =
      (kb[0] > ka[0] ? 1u : 0u) | (kb[1] > ka[1] ? 2u : 0u) | (kb[2] > ka[2] ? 4u : 0u);
  switch (signs) {
    case 0:
      trace_local_signed<false, false, false>(a, b, ka, kb, hit_end);
      break;
    case 1:
      trace_local_signed<true, false, false>(a, b, ka, kb, hit_end);
      break;
    case 2:
      trace_local_signed<false, true, false>(a, b, ka, kb, hit_end);
      break;
    case 3:
      trace_local_signed<true, true, false>(a, b, ka, kb, hit_end);
      break;
    case 4:
      trace_local_signed<false, false, true>(a, b, ka, kb, hit_end);
      break;
    case 5:
      trace_local_signed<true, false, true>(a, b, ka, kb, hit_end);
      break;
    case 6:
      trace_local_signed<false, true, true>(a, b, ka, kb, hit_end);
      break;
    default:
      trace_local_signed<true, true, true>(a, b, ka, kb, hit_end);
      break;
  }
}

namespace {

// One axis of VoxelRay::init with the direction known: the same expressions, so the same doubles.
template <bool P>
inline void local_axis(double a, double b, std::int32_t ka, std::int32_t kb, double up, double down,
                       std::uint32_t& left, double& t, double& dt) {
  left = static_cast<std::uint32_t>(P ? kb - ka : ka - kb);
  if (left == 0) {
    t = VoxelRay::kNever;
    dt = 0.0;
    return;
  }
  const double d = b - a;
  if (P) {
    dt = 1.0 / d;
    t = up / d;  // (ka + 1 - a) / d
  } else {
    dt = -1.0 / d;
    t = down / -d;  // (a - ka) / -d
  }
}

}  // namespace

// trace_ray_signed's loop (the same stepping, so the same voxels) on the dense grid: a block
// change is an index step, and the block is listed the first time a ray enters it.
template <bool PX, bool PY, bool PZ>
void DynamicMap::trace_local_signed(const double a[3], const double b[3], const std::int32_t ka[3],
                                    const std::int32_t kb[3], bool hit_end) {
  std::uint32_t left_x, left_y, left_z;
  BlockWalk k;
  local_axis<PX>(a[0], b[0], ka[0], kb[0], local_up_[0], local_down_[0], left_x, k.tx, k.dtx);
  local_axis<PY>(a[1], b[1], ka[1], kb[1], local_up_[1], local_down_[1], left_y, k.ty, k.dty);
  local_axis<PZ>(a[2], b[2], ka[2], kb[2], local_up_[2], local_down_[2], left_z, k.tz, k.dtz);
  start_run(left_x, PX ? local_to_pos_[0] : local_to_neg_[0], k.cx, k.rx, k.xx);
  start_run(left_y, PY ? local_to_pos_[1] : local_to_neg_[1], k.cy, k.ry, k.xy);
  start_run(left_z, PZ ? local_to_pos_[2] : local_to_neg_[2], k.cz, k.rz, k.xz);
  k.active = (left_x != 0) + (left_y != 0) + (left_z != 0);

  const std::int32_t dim = static_cast<std::int32_t>(local_dim_);
  // Grid index change of a block crossing, by face (2 * axis + (step > 0)).
  const std::int32_t face_step[6] = {-1, 1, -dim, dim, -(dim * dim), dim * dim};
  std::uint64_t* const masks = local_masks_;
  std::uint8_t* const dirty = local_dirty_;
  std::uint32_t* const list = local_list_;
  std::uint32_t used = local_used_;
  std::uint32_t gi = local_origin_;
  if (dirty[gi] == 0) {
    dirty[gi] = 1;
    list[used++] = gi;
  }
  k.base = masks + std::size_t{gi} * 8;
  k.w = k.base + local_lz_;
  k.m = local_m0_;
  k.acc = 0;

  walk_blocks<PX, PY, PZ>(k, [&](int dir, std::uint32_t /*left*/) {
    gi = static_cast<std::uint32_t>(static_cast<std::int32_t>(gi) + face_step[dir]);
    if (dirty[gi] == 0) {
      dirty[gi] = 1;
      list[used++] = gi;
    }
    return masks + std::size_t{gi} * 8;
  });
  *k.w |= k.acc;
  if (hit_end) k.w[local_hit_words_] |= k.m;
  local_used_ = used;
}

void DynamicMap::queue_local(const double a[3], const double b[3], const std::int32_t ka[3],
                             const std::int32_t kb[3], bool hit_end) {
  static_assert(sizeof(LocalQueue) == kLocalQueueBytes, "the queue is part of the layout");
  LocalRay r;
  make_local_ray(a, b, ka, kb, r);
  if (!end_clear_of_crossings(b, ka, kb)) trace_local_resume(r, local_origin_bit());  // total -> 0
  note_local_end(kb, hit_end);
  if (r.total == 0) return;  // its hit only, or walked already
  LocalQueue& q = *local_queue_;
  const std::uint32_t n = local_queued_;
  for (int i = 0; i < 3; ++i) {
    q.t[i][n] = r.t[i];
    q.dt[i][n] = r.dt[i];
    q.stride[i][n] = r.stride[i];
  }
  q.total[n] = r.total;
  if (++local_queued_ >= kLocalBatch) trace_local_batch(false);
}

// VoxelRay::init's state of the ray from a to b (voxel units, voxels ka and kb) at the origin.
void DynamicMap::make_local_ray(const double a[3], const double b[3], const std::int32_t ka[3],
                                const std::int32_t kb[3], LocalRay& r) const {
  r.total = 0;
  const std::int64_t g = local_edge_;
  const std::int64_t unit[3] = {1, g, g * g};
  for (int i = 0; i < 3; ++i) {
    // VoxelRay::init's expressions (local_up_/local_down_ are its numerators at the origin).
    const double d = b[i] - a[i];
    if (kb[i] > ka[i]) {
      r.left[i] = kb[i] - ka[i];
      r.stride[i] = unit[i];
      r.dt[i] = 1.0 / d;
      r.t[i] = local_up_[i] / d;
    } else if (kb[i] < ka[i]) {
      r.left[i] = ka[i] - kb[i];
      r.stride[i] = -unit[i];
      r.dt[i] = -1.0 / d;
      r.t[i] = local_down_[i] / -d;
    } else {
      r.left[i] = 0;
      r.stride[i] = 0;
      r.dt[i] = 0.0;
      r.t[i] = VoxelRay::kNever;
    }
    r.total += r.left[i];
  }
}

// VoxelRay's stepping from a queued ray's state at the voxel of miss-bitmap bit `bit` to its
// end, one voxel at a time (the rays the SIMD kernel has no lane for, or every ray without it).
void DynamicMap::trace_local_resume(LocalRay& r, std::int64_t bit) {
  std::uint64_t* const lin = local_masks_;
  for (std::int64_t n = r.total; n > 0; --n) {
    lin[static_cast<std::uint64_t>(bit) >> 6] |= std::uint64_t{1} << (bit & 63);
    const int axis = r.t[0] < r.t[1] ? (r.t[0] < r.t[2] ? 0 : 2) : (r.t[1] < r.t[2] ? 1 : 2);
    bit += r.stride[axis];
    if (--r.left[axis] == 0) {
      r.t[axis] = VoxelRay::kNever;
    } else {
      r.t[axis] += r.dt[axis];
    }
  }
  r.total = 0;
}

void DynamicMap::merge_local_box_lanes() {
  for (int l = 0; l < 8; ++l) {
    local_box_lo_[1] =
        local_box_lanes_[0][l] < local_box_lo_[1] ? local_box_lanes_[0][l] : local_box_lo_[1];
    local_box_hi_[1] =
        local_box_lanes_[1][l] > local_box_hi_[1] ? local_box_lanes_[1][l] : local_box_hi_[1];
    local_box_lo_[2] =
        local_box_lanes_[2][l] < local_box_lo_[2] ? local_box_lanes_[2][l] : local_box_lo_[2];
    local_box_hi_[2] =
        local_box_lanes_[3][l] > local_box_hi_[2] ? local_box_lanes_[3][l] : local_box_hi_[2];
  }
}

std::int64_t DynamicMap::local_origin_bit() const {
  const std::int64_t g = local_edge_;
  return static_cast<std::int64_t>(local_origin_voxel_[0]) +
         g * (static_cast<std::int64_t>(local_origin_voxel_[1]) +
              g * static_cast<std::int64_t>(local_origin_voxel_[2]));
}

// Applies the grid's touched blocks (each once: one index probe per block per scan) and empties
// the grid. A block that the hashed path also touched in this scan is merged into its scratch
// entry, so that flush_scan() still applies each voxel once.
void DynamicMap::flush_local() {
  const std::uint32_t dim = local_dim_;
  std::uint64_t* const hits = local_masks_ + local_hit_words_;
  auto flush_block = [&](std::uint32_t gi, const std::uint64_t* miss) {
    const std::uint64_t* hit = hits + std::size_t{gi} * 8;
    const std::int32_t gx = static_cast<std::int32_t>(gi % dim);
    const std::int32_t gy = static_cast<std::int32_t>((gi / dim) % dim);
    const std::int32_t gz = static_cast<std::int32_t>(gi / (dim * dim));
    const std::uint32_t slot =
        find_or_allocate_slot(pack_block(local_lo_[0] + gx, local_lo_[1] + gy, local_lo_[2] + gz));
    if (slot == kNone) {
      std::uint64_t lost = 0;
      for (int w = 0; w < 8; ++w) {
        lost += static_cast<std::uint64_t>(__builtin_popcountll(miss[w] | hit[w]));
      }
      counters_.dropped_updates += lost;
      scan_dropped_ = true;
    } else if (slot_scan_entry_[slot] != kNone) {
      ScanBlock& sb = scan_blocks_[slot_scan_entry_[slot]];
      for (int w = 0; w < 8; ++w) {
        sb.miss[w] |= miss[w];
        sb.hit[w] |= hit[w];
      }
    } else {
      apply_masks(slot, miss, hit);
    }
    local_dirty_[gi] = 0;
  };
  if (local_scan_all_) {
    // The SIMD kernel marked misses in the linear bitmap: gather each block's 8 x 8 rows of 8
    // bits (bytes, as the grid's edge is a multiple of 8 voxels) a row of blocks at a time. The
    // 8 bitmap rows y = 8 by .. 8 by + 7 of one z are contiguous, so the bitmap is read once,
    // word by word, and only non-zero words are taken apart. Every block with a miss or a hit
    // (flagged dirty when marked) is applied, in grid order.
    std::uint64_t* const lin = local_masks_;
    std::uint64_t* const row = local_row_;  // dim blocks x 8 words
    const std::uint64_t g = static_cast<std::uint64_t>(local_edge_);
    // k / dim for k < 8 dim as (k * div) >> 32: exact, as k * (rounding of div) < 2^32 / dim.
    const std::uint64_t div = ((std::uint64_t{1} << 32) + dim - 1) / dim;
    // Blocks of the row with a gathered miss (dim <= 256: kMaxLocalBlocks).
    std::uint64_t touched[4] = {0, 0, 0, 0};
    auto row_touched = [&](std::uint64_t bx) {
      return ((touched[bx >> 6] >> (bx & 63)) & 1u) != 0;
    };
    // Only the rows of blocks the scan's rays can have reached.
    merge_local_box_lanes();
    const std::uint32_t by_lo = static_cast<std::uint32_t>((local_box_lo_[1] >> 3) - local_lo_[1]);
    const std::uint32_t by_hi = static_cast<std::uint32_t>((local_box_hi_[1] >> 3) - local_lo_[1]);
    const std::uint32_t bz_lo = static_cast<std::uint32_t>((local_box_lo_[2] >> 3) - local_lo_[2]);
    const std::uint32_t bz_hi = static_cast<std::uint32_t>((local_box_hi_[2] >> 3) - local_lo_[2]);
    for (std::uint32_t bz = bz_lo; bz <= bz_hi; ++bz) {
      for (std::uint32_t by = by_lo; by <= by_hi; ++by) {
        for (std::uint64_t z = 0; z < 8; ++z) {
          const std::uint64_t first = g * (8 * by + g * (8 * bz + z));
          const std::uint64_t end = first + 8 * g;
          for (std::uint64_t wi = first >> 6; wi <= (end - 1) >> 6; ++wi) {
            const std::uint64_t w = lin[wi];
            if (w == 0) continue;
            // These rows' bits of the word (the rows need not start or end on a word).
            const std::uint64_t lo = first > 64 * wi ? first - 64 * wi : 0;
            const std::uint64_t hi = end < 64 * wi + 64 ? end - 64 * wi : 64;
            const std::uint64_t keep =
                (hi == 64 ? ~std::uint64_t{0} : (std::uint64_t{1} << hi) - 1) &
                ~((std::uint64_t{1} << lo) - 1);
            std::uint64_t v = w & keep;
            if (v == 0) continue;
            lin[wi] = w & ~keep;
            while (v != 0) {
              const std::uint64_t b = static_cast<std::uint64_t>(__builtin_ctzll(v)) & ~7u;
              const std::uint64_t byte = (v >> b) & 0xFFu;
              v &= ~(std::uint64_t{0xFFu} << b);
              const std::uint64_t k = (64 * wi + b - first) >> 3;  // byte of the 8 rows
              const std::uint64_t y = (k * div) >> 32;
              const std::uint64_t bx = k - y * dim;
              if (!row_touched(bx)) {
                for (std::uint64_t n = 0; n < 8; ++n) row[8 * bx + n] = 0;
                touched[bx >> 6] |= std::uint64_t{1} << (bx & 63);
              }
              row[8 * bx + z] |= byte << (8 * y);
            }
          }
        }
        for (std::uint32_t bx = 0; bx < dim; ++bx) {
          const std::uint32_t gi = bx + dim * (by + dim * bz);
          const bool missed = row_touched(bx);
          if (!missed && local_dirty_[gi] == 0) continue;
          std::uint64_t* miss = row + 8 * bx;
          if (!missed) {
            for (int w = 0; w < 8; ++w) miss[w] = 0;
          }
          flush_block(gi, miss);
          std::uint64_t* hit = hits + std::size_t{gi} * 8;
          for (int w = 0; w < 8; ++w) hit[w] = 0;
        }
        for (std::uint64_t& t : touched) t = 0;
      }
    }
    local_scan_all_ = false;
  } else {
    for (std::uint32_t i = 0; i < local_used_; ++i) {
      const std::uint32_t gi = local_list_[i];
      std::uint64_t* miss = local_masks_ + std::size_t{gi} * 8;
      flush_block(gi, miss);
      for (int w = 0; w < 8; ++w) miss[w] = 0;
      for (std::size_t w = 0; w < 8; ++w) hits[std::size_t{gi} * 8 + w] = 0;
    }
  }
  local_used_ = 0;
}

}  // namespace revisit::map
