#pragma once
// Internal to core/map: what the files of DynamicMap's implementation share (the scan scratch's
// and the dense grid's structures, constants, bit helpers). Not part of the map's API.
#include <cstddef>
#include <cstdint>

#include "core/map/dynamic_map.hpp"
#include "core/map/voxel_ray.hpp"

#if defined(__x86_64__) && defined(__GNUC__)
#include <immintrin.h>
#define REVISIT_MAP_AVX2 1
#endif

namespace revisit::map {

// Pending updates of one block during one scan: a voxel is in the scan's free set if its miss
// bit is set, in the occupied set if its hit bit is set (hit wins when both are).
struct DynamicMap::ScanBlock {
  std::uint32_t slot;
  std::uint32_t unused;
  std::uint64_t miss[8];
  std::uint64_t hit[8];
  // Scan entries of the 6 face neighbours (index 2 * axis + (step > 0)), kNone until a ray
  // crossed that face in this scan: most block changes of a ray skip the lookup.
  std::uint32_t neighbour[6];
};

// One ray of the dense grid in the scalar walk: VoxelRay's state (t of the next crossing, kNever
// for an axis without steps; t step; steps left) per axis.
struct DynamicMap::LocalRay {
  double t[3];
  double dt[3];
  std::int64_t left[3];
  std::int64_t stride[3];  // change of the miss bitmap's bit index per step: +-1, +-G, +-G^2, 0
  std::int64_t total;      // steps left in all
};

namespace detail {
constexpr int kLaneCount = 16;  // the lanes' arrays: the AVX-512 kernel's 16 (8, 4 use the first)

// The SIMD kernel's width for a CPU with or without AVX-512, the configured maximum (4, 8 or 16)
// and the grid's spare bit (its highest bit index): sixteen lanes keep bit indices in 32 bits, so
// a grid too big for that (over 127 blocks per edge) runs eight.
constexpr int kernel_lanes(bool avx512, std::uint32_t max_lanes, std::int64_t spare_bit) {
  return !avx512 || max_lanes < 8 ? 4 : max_lanes < 16 || spare_bit > 0x7FFFFFFF - 64 ? 8 : 16;
}
constexpr std::uint32_t kLocalBatch = 256;                  // queued rays that start a kernel batch
constexpr std::uint32_t kLocalQueueRoom = kLocalBatch + 8;  // a set-up stores whole vectors
}  // namespace detail

// The kernels' queue of rays, by field (the set-ups store whole vectors of lanes): per axis the t
// of the next crossing and its step, the stride; the steps in all. Only rays with steps are
// queued; their ends keep kEndClearance from every crossing (queue_local walks the others).
struct DynamicMap::LocalQueue {
  double t[3][detail::kLocalQueueRoom];
  double dt[3][detail::kLocalQueueRoom];
  std::int64_t stride[3][detail::kLocalQueueRoom];
  std::int64_t total[detail::kLocalQueueRoom];
};

// The SIMD kernel's lanes between batches of one scan (a ray keeps its lane until it is done).
struct DynamicMap::LocalLanes {
  double t[3][detail::kLaneCount];
  double dt[3][detail::kLaneCount];
  std::int64_t stride[3][detail::kLaneCount];
  std::int64_t bit[detail::kLaneCount];  // the current voxel's bit index in the miss bitmap
  std::int64_t rem[detail::kLaneCount];  // steps left (0: no ray in the lane)
};

namespace detail {

constexpr std::size_t kLocalQueueBytes = 10 * kLocalQueueRoom * 8;  // sizeof(LocalQueue)
constexpr int kLanes = kLaneCount;
constexpr std::size_t kLocalLanesBytes = 11 * kLanes * 8;  // sizeof(DynamicMap::LocalLanes)
// A ray whose end lies closer than this (in voxels) to the next crossing of one of its axes is
// traced by the exact scalar walk, not the SIMD kernels (which stop no axis at kNever). Float
// input puts ends exactly on crossings (a floor at z = 0) or at least ~1e-7 voxels from them.
constexpr double kEndClearance = 1e-6;

// Whether the end b (in voxels, in voxel kb, from voxel ka) keeps kEndClearance from the crossing
// after it on every axis the ray moves along.
inline bool end_clear_of_crossings(const double b[3], const std::int32_t ka[3],
                                   const std::int32_t kb[3]) {
  for (int i = 0; i < 3; ++i) {
    const double k = static_cast<double>(kb[i]);
    if (kb[i] > ka[i] && k + 1.0 - b[i] < kEndClearance) return false;
    if (kb[i] < ka[i] && b[i] - k < kEndClearance) return false;
  }
  return true;
}
constexpr std::uint32_t kNone = BlockIndex::kNone;

inline std::uint64_t rotl(std::uint64_t v, unsigned r) {
  return (v << r) | (v >> ((64u - r) & 63u));
}

// Keeps the compiler from folding a loop rotate into the rare path's fix-up, which would make it
// keep both the old and the next mask live (an extra move on every step). Emits no code.
inline void opaque(std::uint64_t& v) { asm("" : "+r"(v)); }

// Steps of one axis until its next event: a block crossing (crosses) or its last step.
inline void start_run(std::uint32_t left, std::uint32_t to_boundary, std::uint32_t& count,
                      std::uint32_t& rest, bool& crosses) {
  if (left >= to_boundary) {
    count = to_boundary;
    rest = left - to_boundary;
    crosses = true;
  } else {
    count = left;
    rest = 0;
    crosses = false;
  }
}

// A ray's walk in the miss masks of 8x8x8 blocks, shared by the hashed path and the dense grid's
// scalar loop (the same stepping, so the same voxels). The voxel is bit m of word w (word = local
// z, bit = local x + 8 y): a step is a rotate or a word move, and marks gather in acc until w
// moves. Per axis, c counts the steps to its next event, r the steps after it, and x says whether
// that event is a block crossing (else the axis's last step).
struct BlockWalk {
  double tx, ty, tz;
  double dtx, dty, dtz;
  std::uint32_t cx, rx, cy, ry, cz, rz;
  bool xx, xy, xz;
  int active;           // axes with steps left
  std::uint64_t* base;  // the current block's miss mask
  std::uint64_t* w;
  std::uint64_t m;
  std::uint64_t acc;
};

// VoxelRay's choice, step by step (x where tx < ty and tx < tz, else y where ty < tz, else z),
// until every axis is done. At a block crossing the walk flushes acc and calls
// `cross(dir, steps_left)` (dir = 2 * axis + (step > 0)), which returns the neighbour's miss mask;
// w keeps its word index there (for z, the entry word). The walk runs on local copies, so that
// the state stays in registers; k holds the final voxel (w, m) and acc on return.
template <bool PX, bool PY, bool PZ, class Cross>
inline void walk_blocks(BlockWalk& k, Cross&& cross) {
  constexpr unsigned rot_x = PX ? 1u : 63u;
  constexpr unsigned rot_y = PY ? 8u : 56u;
  constexpr std::ptrdiff_t sz = PZ ? 1 : -1;
  double tx = k.tx, ty = k.ty, tz = k.tz;
  const double dtx = k.dtx, dty = k.dty, dtz = k.dtz;
  std::uint32_t cx = k.cx, rx = k.rx, cy = k.cy, ry = k.ry, cz = k.cz, rz = k.rz;
  bool xx = k.xx, xy = k.xy, xz = k.xz;
  int active = k.active;
  std::uint64_t* base = k.base;
  std::uint64_t* w = k.w;
  std::uint64_t m = k.m;
  std::uint64_t acc = k.acc;
  auto enter = [&](int dir) {
    *w |= acc;
    acc = 0;
    const std::ptrdiff_t wi = w - base;
    base = cross(dir, cx + rx + cy + ry + cz + rz);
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
            start_run(rx, 8, cx, rx, xx);
            enter(PX ? 1 : 0);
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
            start_run(ry, 8, cy, ry, xy);
            enter(PY ? 3 : 2);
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
            start_run(rz, 8, cz, rz, xz);
            w = base + (PZ ? 0 : 7);
            enter(PZ ? 5 : 4);
          }
          if (cz == 0) {
            tz = VoxelRay::kNever;
            if (--active == 0) break;
          }
        }
      }
    }
  }
  k.base = base;
  k.w = w;
  k.m = m;
  k.acc = acc;
}

}  // namespace detail

// Inline members the scalar grid path and the SIMD set-up both call once per ray.
// Marks grid voxel (x, y, z) (coordinates from the grid's first voxel) in its block's hit mask.
inline void DynamicMap::mark_local_hit(std::int64_t x, std::int64_t y, std::int64_t z) {
  const std::uint64_t dim = local_dim_;
  const std::uint64_t block =
      static_cast<std::uint64_t>(x >> 3) +
      dim * (static_cast<std::uint64_t>(y >> 3) + dim * static_cast<std::uint64_t>(z >> 3));
  local_masks_[local_hit_words_ + block * 8 + static_cast<std::uint64_t>(z & 7)] |=
      std::uint64_t{1} << ((x & 7) | ((y & 7) << 3));
  local_dirty_[block] = 1;
}

// A ray of the grid ends in voxel kb: the scan's box grows to it and its hit is marked.
inline void DynamicMap::note_local_end(const std::int32_t kb[3], bool hit_end) {
  for (int i = 1; i < 3; ++i) {  // y and z: the flush reads rows
    local_box_lo_[i] = kb[i] < local_box_lo_[i] ? kb[i] : local_box_lo_[i];
    local_box_hi_[i] = kb[i] > local_box_hi_[i] ? kb[i] : local_box_hi_[i];
  }
  if (hit_end) {
    mark_local_hit(kb[0] - 8 * static_cast<std::int64_t>(local_lo_[0]),
                   kb[1] - 8 * static_cast<std::int64_t>(local_lo_[1]),
                   kb[2] - 8 * static_cast<std::int64_t>(local_lo_[2]));
  }
}

}  // namespace revisit::map
