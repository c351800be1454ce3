#pragma once
// Internal to core/explore: what the files of GainEvaluator's implementation share (fixed-point
// ray times, the traversal state, the block walker, the per-voxel terms). Not part of the API.
#include <cmath>
#include <cstdint>

#include "core/explore/gain.hpp"

namespace revisit::explore {
namespace detail {

constexpr float kPi = 3.14159265358979f;
constexpr float kTwoPi = 6.28318530717959f;
constexpr float kMaxBinRad = 10.0f * kPi / 180.0f + 1.0e-6f;
constexpr std::uint32_t kSigmaEntries = 256;
constexpr std::uint32_t kMaxInflation = 16;

// Ray parameters in fixed point: voxel units with 32 fraction bits. Integer compares and
// selects keep the traversal's loop-carried chain to a few cycles per step; with float state
// each step waits on a compare, a data-dependent branch and a store-to-load round trip.
using RayTime = std::uint64_t;
constexpr double kRayTimeOne = 4294967296.0;  // 2^32
constexpr float kRayTimeMax = 1073741824.0f;  // 2^30 voxels: far beyond any range

inline RayTime to_ray_time(float t) {
  const float c = t < 0.0f ? 0.0f : (t > kRayTimeMax ? kRayTimeMax : t);
  return static_cast<RayTime>(static_cast<double>(c) * kRayTimeOne);
}

// All ones if the 64-bit difference d is negative as a signed value, else zero.
inline RayTime sign_mask(RayTime d) { return RayTime{0} - (d >> 63); }

// Factor of a term by whether another ray already holds it (terms are finite and >= 0, so the
// product is the term or +0).
constexpr float kKeep[2] = {1.0f, 0.0f};

inline std::int32_t floor_to_int(float v) { return static_cast<std::int32_t>(std::floor(v)); }

// The walk enters the origin voxel at t = 0 and then takes every boundary crossing in time
// order; a crossing on axis a happens at t0 + j * dt (exact: integer adds).
inline std::uint32_t count_steps(const RayTime t0[3], const RayTime dt[3], RayTime end_t) {
  if (end_t == 0) return 0;
  std::uint64_t n = 1;
  for (int a = 0; a < 3; ++a) {
    if (end_t > t0[a]) n += (end_t - t0[a] - 1u) / dt[a] + 1u;
  }
  return static_cast<std::uint32_t>(n);
}

}  // namespace detail

using detail::RayTime;

struct GainEvaluator::Layout {
  std::uint32_t rays = 0;
  std::uint32_t window = 0;
  float near_radius_m = 0.0f;
  std::uint32_t near_side = 0;    // voxels along x and along y
  std::uint32_t near_height = 0;  // voxels along z
  std::size_t near_bytes = 0;
  std::size_t template_steps = 0;       // all rays' voxels to range (with a term grid)
  std::size_t template_near_steps = 0;  // of those, within the near field
};

// The traversal state of one ray: its steps and the fixed-point times of the next boundary per
// axis (where it is in the map or the grid is the walker's).
struct GainEvaluator::RayState {
  std::int32_t step[3];
  RayTime tx, ty, tz, dtx, dty, dtz;
  RayTime t = 0;
  // One traversal step into the next voxel along the axis whose boundary comes first (ties:
  // y before x, x or y before z). Masks, not branches: which axis comes first is unpredictable.
  std::uint32_t advance() {
    // Times stay below 2^62, so a difference's sign bit is the comparison, as a full mask.
    const RayTime x_first = detail::sign_mask(tx - ty);  // all ones when tx < ty
    const RayTime t_xy = ty + ((tx - ty) & x_first);
    const RayTime on_z = detail::sign_mask(tz - t_xy);  // all ones when tz < t_xy
    t = t_xy + ((tz - t_xy) & on_z);
    const RayTime on_y = ~x_first & ~on_z;
    tx += dtx & x_first & ~on_z;
    ty += dty & on_y;
    tz += dtz & on_z;
    return static_cast<std::uint32_t>((on_z & 2u) | (on_y & 1u));
  }
};

// Block (bx, by, bz) through the direct-mapped cache. The hit path is inlined into the rays'
// loops; a call there would spill their registers at every block a ray enters.
inline const map::Voxel* GainEvaluator::lookup_block(const VoxelSource& map, std::int32_t bx,
                                                     std::int32_t by, std::int32_t bz,
                                                     bool* checked) {
  const std::uint32_t h =
      (static_cast<std::uint32_t>(bx) * 73856093u ^ static_cast<std::uint32_t>(by) * 19349663u ^
       static_cast<std::uint32_t>(bz) * 83492791u) &
      (kBlockCacheSize - 1u);
  BlockCacheEntry& e = block_cache_[h];
  if (e.generation == generation_ && e.x == bx && e.y == by && e.z == bz) {
    *checked = e.checked;
    return e.voxels;
  }
  return fill_block(map, &e, bx, by, bz, checked);
}

// Reads the voxels a ray enters from the map, block by block through the block cache.
struct GainEvaluator::BlockWalker {
  GainEvaluator* self;
  const VoxelSource* map;
  const map::Voxel* block;
  bool dynamic_here;  // the dynamic term in this block: on, and not checked in the open session
  std::int32_t local;
  std::int32_t block_key[3];
  std::int32_t local_step[3];
  std::int32_t face[3];  // the axis' in-block bits at the face the ray leaves through
  const std::int32_t* step;

  bool in_unknown_block() const { return block == nullptr; }
  // Moves along `axis`; true when that left the block (the next one is not looked up yet).
  bool move_in_block(std::uint32_t axis) {
    static constexpr std::int32_t kFaceBits[3] = {7, 7 << 3, 7 << 6};
    if ((local & kFaceBits[axis]) == face[axis]) {
      local ^= kFaceBits[axis];
      block_key[axis] += step[axis];
      return true;
    }
    local += local_step[axis];
    return false;
  }
  void enter_block() {
    bool checked = false;
    block = self->lookup_block(*map, block_key[0], block_key[1], block_key[2], &checked);
    dynamic_here = self->config_.dynamic_on && !checked;
  }
  void move(std::uint32_t axis) {
    if (move_in_block(axis)) enter_block();
  }
  bool terms(float* now, float* dyn) const {
    if (block == nullptr) {
      *now = self->unknown_term_;
      *dyn = 0.0f;
      return false;
    }
    return self->voxel_terms(block[local], dynamic_here, now, dyn);
  }
};

// The terms of one voxel: `now` counts at once, `dyn` (a free voxel's dynamic term) only if no
// occupied voxel follows within the inflation. Returns whether the voxel is occupied.
inline bool GainEvaluator::voxel_terms(const map::Voxel& v, bool dynamic_here, float* now,
                                       float* dyn) const {
  *dyn = 0.0f;
  if (v.occupancy == map::kUnknownOccupancy) {
    *now = unknown_term_;
    return false;
  }
  const bool occupied = v.occupancy >= 0;
  float term = 0.0f;
  const std::uint32_t seen = map::last_session(v);
  if (seen != open_stamp_) {  // not yet seen in the open session
    const std::uint32_t since = current_session_ - seen;
    term = revisit_term_[since < detail::kSigmaEntries ? since : detail::kSigmaEntries - 1u];
    if (dynamic_here) {
      const std::uint32_t fo = map::n_fo(v);
      const std::uint32_t of = map::n_of(v);
      if (fo + of >= config_.dynamic_min_changes) {
        if (occupied) {
          term += occ_dyn_factor_[of] * recip_[map::n_occ(v)];
        } else {
          *dyn = free_dyn_factor_[fo] * recip_[map::n_free(v)];
        }
      }
    }
  }
  *now = term;
  return occupied;
}

}  // namespace revisit::explore
