#include "core/explore/gain.hpp"

#include <cmath>
#include <cstring>

namespace revisit::explore {
namespace {

constexpr float kPi = 3.14159265358979f;
constexpr float kTwoPi = 6.28318530717959f;
constexpr float kMaxBinRad = 10.0f * kPi / 180.0f + 1.0e-6f;
constexpr std::uint32_t kSigmaEntries = 256;
constexpr std::uint32_t kMaxInflation = 16;
constexpr std::uint32_t kFarVoxel = 0xFFFFFFFFu;  // beyond the near field: never shared

// Ray parameters in fixed point: voxel units with 32 fraction bits. Integer compares and
// selects keep the traversal's loop-carried chain to a few cycles per step; with float state
// each step waits on a compare, a data-dependent branch and a store-to-load round trip.
using RayTime = std::uint64_t;
constexpr double kRayTimeOne = 4294967296.0;  // 2^32
constexpr float kRayTimeMax = 1073741824.0f;  // 2^30 voxels: far beyond any range

RayTime to_ray_time(float t) {
  const float c = t < 0.0f ? 0.0f : (t > kRayTimeMax ? kRayTimeMax : t);
  return static_cast<RayTime>(static_cast<double>(c) * kRayTimeOne);
}

float wrap_pi(float a) {
  while (a > kPi) a -= kTwoPi;
  while (a <= -kPi) a += kTwoPi;
  return a;
}

// v if keep, else +0, without a branch (whether another ray was first is not predictable).
float keep_if(float v, bool keep) {
  std::uint32_t bits;
  std::memcpy(&bits, &v, sizeof bits);
  bits &= 0u - static_cast<std::uint32_t>(keep);
  std::memcpy(&v, &bits, sizeof v);
  return v;
}

std::int32_t floor_to_int(float v) { return static_cast<std::int32_t>(std::floor(v)); }

// Ray directions in evaluation order: bin-major, then column, then row.
void ray_direction(const GainConfig& c, std::uint32_t ray, float out[3]) {
  const std::uint32_t per_bin = c.rays_per_bin * c.ray_rows;
  const std::uint32_t bin = ray / per_bin;
  const std::uint32_t column = (ray % per_bin) / c.ray_rows;
  const std::uint32_t row = ray % c.ray_rows;
  const float bin_rad = kTwoPi / static_cast<float>(c.yaw_bins);
  const float yaw = (static_cast<float>(bin) +
                     (static_cast<float>(column) + 0.5f) / static_cast<float>(c.rays_per_bin)) *
                    bin_rad;
  float elevation = 0.0f;
  if (c.ray_rows > 1) {
    elevation = -0.5f * c.vfov_rad +
                c.vfov_rad * static_cast<float>(row) / static_cast<float>(c.ray_rows - 1);
  }
  out[0] = std::cos(elevation) * std::cos(yaw);
  out[1] = std::cos(elevation) * std::sin(yaw);
  out[2] = std::sin(elevation);
}

}  // namespace

struct GainEvaluator::Layout {
  std::uint32_t rays = 0;
  std::uint32_t window = 0;
  float near_radius_m = 0.0f;
  std::uint32_t near_side = 0;
  std::size_t near_bytes = 0;
};

bool GainEvaluator::layout(const GainConfig& c, float res, Layout* out) {
  if (!(res > 0.0f) || !std::isfinite(res)) return false;
  if (!(c.range_m > 0.0f) || !std::isfinite(c.range_m)) return false;
  if (c.yaw_bins < 1 || c.yaw_bins > 4096 || c.rays_per_bin < 1 || c.rays_per_bin > 64) {
    return false;
  }
  if (c.ray_rows < 1 || c.ray_rows > 256) return false;
  if (kTwoPi / static_cast<float>(c.yaw_bins) > kMaxBinRad) return false;
  if (!(c.hfov_rad > 0.0f) || !(c.hfov_rad <= kTwoPi) || !(c.vfov_rad >= 0.0f) ||
      !(c.vfov_rad < kPi)) {
    return false;
  }
  if (c.inflation_steps > kMaxInflation || !(c.sigmoid_a >= 0.0f) || !std::isfinite(c.sigmoid_b)) {
    return false;
  }
  if (!c.bounds.valid()) return false;
  const std::uint64_t rays = std::uint64_t{c.yaw_bins} * c.rays_per_bin * c.ray_rows;
  if (rays > 65535) return false;
  const float bin_rad = kTwoPi / static_cast<float>(c.yaw_bins);
  std::uint32_t window = static_cast<std::uint32_t>(std::lround(c.hfov_rad / bin_rad));
  if (window < 1) window = 1;
  if (window > c.yaw_bins) return false;

  // Smallest angle between two rays (brute force, init only).
  const std::uint32_t n = static_cast<std::uint32_t>(rays);
  float max_cos = -1.0f;
  for (std::uint32_t i = 0; i < n; ++i) {
    float a[3];
    ray_direction(c, i, a);
    for (std::uint32_t j = i + 1; j < n; ++j) {
      float b[3];
      ray_direction(c, j, b);
      const float d = a[0] * b[0] + a[1] * b[1] + a[2] * b[2];
      if (d > max_cos) max_cos = d;
    }
  }
  const float diag = res * 1.7320508f;
  float near = 0.0f;
  if (n > 1) {
    if (max_cos > 1.0f) max_cos = 1.0f;
    const float sin_min = std::sqrt(1.0f - max_cos * max_cos);
    if (!(sin_min > 1.0e-4f)) return false;
    near = diag / sin_min;
  }
  // The origin voxel and its neighbours are always de-duplicated (all rays share them).
  if (near < 2.0f * diag) near = 2.0f * diag;
  if (near > c.range_m + diag) near = c.range_m + diag;
  const std::uint32_t half = static_cast<std::uint32_t>(std::ceil((near + diag) / res)) + 1u;
  const std::uint64_t side = 2u * std::uint64_t{half} + 1u;
  const std::uint64_t bytes = (side * side * side + 7u) / 8u;
  if (bytes > c.max_near_field_bytes) return false;
  out->rays = n;
  out->window = window;
  out->near_radius_m = near;
  out->near_side = static_cast<std::uint32_t>(side);
  out->near_bytes = static_cast<std::size_t>(bytes);
  return true;
}

std::size_t GainEvaluator::required_bytes(const GainConfig& config, float resolution_m) {
  Layout l;
  if (!layout(config, resolution_m, &l)) return 0;
  const std::size_t slack = 8 * 16;
  return slack + sizeof(float) * 3 * l.rays + sizeof(std::uint16_t) * l.rays +
         sizeof(float) * config.yaw_bins + sizeof(float) * (config.yaw_bins + l.window + 1) +
         2 * l.near_bytes + sizeof(float) * kSigmaEntries;
}

Status GainEvaluator::init(const GainConfig& config, float resolution_m, MemoryArena& arena) {
  Layout l;
  if (!layout(config, resolution_m, &l)) return Status::kInvalidArgument;
  float* dirs = arena.take_array<float>(3u * l.rays);
  std::uint16_t* ray_bin = arena.take_array<std::uint16_t>(l.rays);
  float* bins = arena.take_array<float>(config.yaw_bins);
  float* prefix = arena.take_array<float>(config.yaw_bins + l.window + 1u);
  std::uint8_t* near_bits = arena.take_array<std::uint8_t>(2 * l.near_bytes);
  float* sigma = arena.take_array<float>(kSigmaEntries);
  if (dirs == nullptr || ray_bin == nullptr || bins == nullptr || prefix == nullptr ||
      near_bits == nullptr || sigma == nullptr) {
    return Status::kCapacity;
  }
  config_ = config;
  res_m_ = resolution_m;
  inv_res_ = 1.0f / resolution_m;
  phi_ = resolution_m / config.range_m;
  ray_count_ = l.rays;
  window_bins_ = l.window;
  near_radius_m_ = l.near_radius_m;
  near_side_ = l.near_side;
  near_half_ = static_cast<std::int32_t>((l.near_side - 1u) / 2u);
  near_bytes_ = l.near_bytes;
  const std::uint32_t per_bin = config.rays_per_bin * config.ray_rows;
  for (std::uint32_t r = 0; r < l.rays; ++r) {
    ray_direction(config, r, dirs + 3u * r);
    ray_bin[r] = static_cast<std::uint16_t>(r / per_bin);
  }
  for (std::uint32_t d = 0; d < kSigmaEntries; ++d) {
    sigma[d] =
        1.0f / (1.0f + std::exp(-config.sigmoid_a * (static_cast<float>(d) - config.sigmoid_b)));
  }
  for (std::uint32_t n = 0; n < 130; ++n) recip_[n] = 1.0f / static_cast<float>(n + 2u);
  static_assert(sizeof(revisit_term_) == sizeof(float) * kSigmaEntries, "one per sigma entry");
  for (std::uint32_t d = 0; d < kSigmaEntries; ++d) revisit_term_[d] = config.w_revisit * sigma[d];
  for (std::uint32_t n = 0; n <= map::kCounterMax; ++n) {
    free_dyn_factor_[n] = config.w_dynamic * phi_ * static_cast<float>(n + 1u);
    occ_dyn_factor_[n] = config.w_dynamic * static_cast<float>(n + 1u);
  }
  std::memset(bins, 0, sizeof(float) * config.yaw_bins);
  ray_bin_ = ray_bin;
  bins_ = bins;
  prefix_ = prefix;
  near_bits_ = near_bits;
  sigma_table_ = sigma;
  dirs_ = dirs;
  stats_ = GainStats{};
  return Status::kOk;
}

void GainEvaluator::forget_blocks() {
  if (++generation_ == 0) {  // wrapped: forget every entry explicitly
    for (BlockCacheEntry& e : block_cache_) e.generation = 0;
    generation_ = 1;
  }
}

void GainEvaluator::hold_blocks(bool hold) {
  forget_blocks();
  hold_blocks_ = hold;
}

float GainEvaluator::sigmoid(std::uint32_t sessions_since_seen) const {
  return sigma_table_[sessions_since_seen < kSigmaEntries ? sessions_since_seen
                                                          : kSigmaEntries - 1u];
}

void GainEvaluator::best_window(std::uint32_t* first_bin, float* gain) const {
  const std::uint32_t n = config_.yaw_bins;
  const std::uint32_t w = window_bins_;
  prefix_[0] = 0.0f;
  for (std::uint32_t i = 0; i < n + w; ++i) prefix_[i + 1] = prefix_[i] + bins_[i % n];
  std::uint32_t best = 0;
  float best_gain = prefix_[w] - prefix_[0];
  for (std::uint32_t s = 1; s < n; ++s) {
    const float g = prefix_[s + w] - prefix_[s];
    if (g > best_gain) {
      best_gain = g;
      best = s;
    }
  }
  *first_bin = best;
  *gain = best_gain;
}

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

__attribute__((noinline)) const map::Voxel* GainEvaluator::fill_block(
    const VoxelSource& map, BlockCacheEntry* e, std::int32_t bx, std::int32_t by, std::int32_t bz,
    bool* checked) {
  e->generation = generation_;
  e->x = bx;
  e->y = by;
  e->z = bz;
  e->voxels = map.block(map::VoxelKey{bx, by, bz});
  e->checked = false;
  if (config_.dynamic_once_per_block && e->voxels != nullptr && open_session_ != 0u) {
    for (std::uint32_t i = 0; i < map::kBlockVoxels && !e->checked; ++i) {
      e->checked = e->voxels[i].last_session == open_session_;
    }
  }
  ++stats_.block_lookups;
  *checked = e->checked;
  return e->voxels;
}

Status GainEvaluator::evaluate(const VoxelSource& map, const plan::Vec3f& p, GainResult* out) {
  if (out == nullptr) return Status::kInvalidArgument;
  *out = GainResult{};
  if (!initialised()) return Status::kNotInitialised;
  if (map.resolution_m() != res_m_) return Status::kInvalidArgument;
  if (!plan::is_finite(p) || !config_.bounds.contains(p)) {
    ++stats_.rejected;
    return Status::kOutOfBounds;
  }
  open_session_ = map.open_session();
  current_session_ = map.current_session();
  if (!hold_blocks_) forget_blocks();
  std::memset(near_bits_, 0, 2 * near_bytes_);
  std::memset(bins_, 0, sizeof(float) * config_.yaw_bins);

  const float origin[3] = {p.x * inv_res_, p.y * inv_res_, p.z * inv_res_};  // voxel units
  const std::int32_t okey[3] = {floor_to_int(origin[0]), floor_to_int(origin[1]),
                                floor_to_int(origin[2])};
  const float lo[3] = {config_.bounds.min.x, config_.bounds.min.y, config_.bounds.min.z};
  const float hi[3] = {config_.bounds.max.x, config_.bounds.max.y, config_.bounds.max.z};
  const float pm[3] = {p.x, p.y, p.z};
  origin_block_ =
      lookup_block(map, okey[0] >> 3, okey[1] >> 3, okey[2] >> 3, &origin_block_checked_);
  near_origin_index_ = near_half_ * (1 + static_cast<std::int32_t>(near_side_) +
                                     static_cast<std::int32_t>(near_side_ * near_side_));
  std::uint32_t steps = 0;
  for (std::uint32_t r = 0; r < ray_count_; ++r) {
    const float* d = dirs_ + 3u * r;
    // Where the ray leaves the bounds (the origin is inside, so it never re-enters).
    float t_end = config_.range_m;
    for (int a = 0; a < 3; ++a) {
      if (d[a] > 1.0e-9f) {
        const float t = (hi[a] - pm[a]) / d[a];
        if (t < t_end) t_end = t;
      } else if (d[a] < -1.0e-9f) {
        const float t = (lo[a] - pm[a]) / d[a];
        if (t < t_end) t_end = t;
      }
    }
    // A voxel entered exactly where the ray leaves the bounds lies outside them: stop a hair
    // short of the exit so that rounding never lets it in.
    bins_[ray_bin_[r]] += cast_ray(map, r, origin, okey, t_end * inv_res_ - 1.0e-3f, &steps);
  }
  std::uint32_t first = 0;
  float gain = 0.0f;
  best_window(&first, &gain);
  const float bin_rad = kTwoPi / static_cast<float>(config_.yaw_bins);
  out->gain = gain;
  out->best_bin = first;
  out->yaw_rad =
      wrap_pi((static_cast<float>(first) + 0.5f * static_cast<float>(window_bins_)) * bin_rad);
  out->voxel_steps = steps;
  ++stats_.evaluations;
  stats_.voxel_steps += steps;
  return Status::kOk;
}

// Walks one ray in voxel units (t_end = where counting stops, in voxels) and returns its gain.
float GainEvaluator::cast_ray(const VoxelSource& map, std::uint32_t ray, const float origin[3],
                              const std::int32_t okey[3], float t_end, std::uint32_t* steps) {
  const float* d = dirs_ + 3u * ray;
  std::int32_t step[3];
  RayTime t_max[3];
  RayTime t_delta[3];
  for (int a = 0; a < 3; ++a) {
    if (d[a] > 1.0e-9f) {
      step[a] = 1;
      t_delta[a] = to_ray_time(1.0f / d[a]);
      t_max[a] = to_ray_time((static_cast<float>(okey[a] + 1) - origin[a]) / d[a]);
    } else if (d[a] < -1.0e-9f) {
      step[a] = -1;
      t_delta[a] = to_ray_time(-1.0f / d[a]);
      t_max[a] = to_ray_time((static_cast<float>(okey[a]) - origin[a]) / d[a]);
    } else {
      step[a] = 0;
      t_delta[a] = to_ray_time(kRayTimeMax);
      t_max[a] = to_ray_time(kRayTimeMax);
    }
  }
  const std::int32_t side = static_cast<std::int32_t>(near_side_);
  RayTime tx = t_max[0], ty = t_max[1], tz = t_max[2];
  const RayTime dtx = t_delta[0], dty = t_delta[1], dtz = t_delta[2];
  // Per axis (indexed by the step's axis): the change of the in-block index and of the
  // near-field index, the in-block bits of that axis and their value at the block face the ray
  // leaves through (7 going up, 0 going down). Only the block key is kept, not the voxel key.
  std::int32_t block_key[3] = {okey[0] >> 3, okey[1] >> 3, okey[2] >> 3};
  const std::int32_t local_step[3] = {step[0], step[1] * 8, step[2] * 64};
  const std::int32_t near_step[3] = {step[0], step[1] * side, step[2] * side * side};
  const std::int32_t face_bits[3] = {7, 7 << 3, 7 << 6};
  const std::int32_t face[3] = {step[0] > 0 ? 7 : 0, step[1] > 0 ? 7 << 3 : 0,
                                step[2] > 0 ? 7 << 6 : 0};
  const RayTime near_t = to_ray_time(near_radius_m_ * inv_res_);
  const RayTime end_t = to_ray_time(t_end);
  const bool unknown_on = config_.unknown_on;
  const bool dynamic_on = config_.dynamic_on;
  const std::uint32_t min_changes = config_.dynamic_min_changes;
  const bool revisit_on = config_.revisit_on;
  const float w_unknown = config_.w_unknown;
  // No session open: a value no 16-bit stamp can take.
  const std::uint32_t open = open_session_ == 0u ? 0x10000u : open_session_;
  const std::uint32_t current = current_session_;

  // A free voxel's dynamic term counts once, from the first ray that passes it with no
  // occupied voxel within `inflation` steps after it (bit 2 of the near field); its other terms
  // count from the first ray that enters it (bit 1).
  std::uint8_t* const seen_bits = near_bits_;
  std::uint8_t* const dyn_bits = near_bits_ + near_bytes_;
  float sum = 0.0f;
  // Delay line of the free voxels' dynamic terms, slot = step number n & kLineMask: the term of
  // step s is added at the first step after s + inflation (in step order, as if it had waited in
  // a queue), or dropped when an occupied voxel comes first. Empty slots hold +0, which leaves
  // the sum bit for bit unchanged (it is never -0), so each step adds its slot with no test.
  // Near the origin the dynamic bit is claimed when the term enters the line and given back
  // when it is dropped: no other ray runs in between, so that is the same as claiming it late.
  constexpr std::uint32_t kLineMask = 2u * kMaxInflation - 1u;
  auto slot = [](std::int32_t at) { return static_cast<std::uint32_t>(at) & kLineMask; };
  float line[2 * kMaxInflation] = {};
  std::uint32_t line_bit[2 * kMaxInflation];  // near-field index claimed at step s, or kFarVoxel
  const std::int32_t lag = static_cast<std::int32_t>(config_.inflation_steps) + 1;
  std::int32_t committed = 0;  // every step up to this one has left the line
  auto commit_due = [&](std::int32_t n) {
    while (committed + lag < n) {
      ++committed;
      sum += line[slot(committed)];
      line[slot(committed)] = 0.0f;
    }
  };

  const map::Voxel* block = origin_block_;
  bool checked = origin_block_checked_;
  // The dynamic term in this block: on, and the block not checked in the open session.
  bool dynamic_here = dynamic_on && !checked;
  auto enter_block = [&]() {
    block = lookup_block(map, block_key[0], block_key[1], block_key[2], &checked);
    dynamic_here = dynamic_on && !checked;
  };
  std::int32_t local = (okey[0] & 7) | ((okey[1] & 7) << 3) | ((okey[2] & 7) << 6);
  std::int32_t near_idx = near_origin_index_;
  std::int32_t n = 0;
  std::int32_t near_last = 0;  // last step taken inside the near field
  RayTime t = 0;
  // One traversal step into the next voxel along the axis whose boundary comes first (ties:
  // x before y, then the lower of those before z). Returns the axis; the caller moves `local`
  // (one add, or at a block face a flip of that axis' bits) and, in the near field, near_idx.
  auto advance = [&]() {
    const bool x_first = tx < ty;
    const RayTime t_xy = x_first ? tx : ty;
    const bool on_z = tz < t_xy;
    t = on_z ? tz : t_xy;
    const bool on_x = x_first && !on_z;
    const bool on_y = !x_first && !on_z;
    tx += dtx & (RayTime{0} - RayTime{on_x});
    ty += dty & (RayTime{0} - RayTime{on_y});
    tz += dtz & (RayTime{0} - RayTime{on_z});
    return (static_cast<std::uint32_t>(on_z) << 1) | static_cast<std::uint32_t>(on_y);
  };
  // Moves `local` along `axis`; true when that left the block (block_key moved with it).
  auto move_local = [&](std::uint32_t axis) {
    if ((local & face_bits[axis]) == face[axis]) {
      local ^= face_bits[axis];
      block_key[axis] += step[axis];
      return true;
    }
    local += local_step[axis];
    return false;
  };
  auto drop_pending = [&]() {
    // Free voxels within `inflation` steps before it carry no dynamic term.
    for (std::int32_t s = committed < 0 ? 1 : committed + 1; s < n; ++s) {
      line[slot(s)] = 0.0f;
      if (s <= near_last) {
        const std::uint32_t idx = line_bit[slot(s)];
        if (idx != kFarVoxel) {
          dyn_bits[idx >> 3] = static_cast<std::uint8_t>(dyn_bits[idx >> 3] & ~(1u << (idx & 7u)));
        }
      }
    }
  };
  // Voxels that may be shared with other rays: each is claimed in the near-field bitmap.
  const RayTime near_end = near_t < end_t ? near_t : end_t;
  while (t < near_end) {
    // One step a voxel and no skips here, so exactly one slot falls due (an unused, zero one
    // during the first `lag` steps).
    ++n;
    committed = n - lag;
    sum += line[slot(committed)];
    line[slot(committed)] = 0.0f;
    near_last = n;
    const std::uint32_t idx = static_cast<std::uint32_t>(near_idx);
    const std::uint8_t mask = static_cast<std::uint8_t>(1u << (idx & 7u));
    const std::uint8_t seen = seen_bits[idx >> 3];
    const bool counted = (seen & mask) == 0;
    seen_bits[idx >> 3] = static_cast<std::uint8_t>(seen | mask);
    line_bit[slot(n)] = kFarVoxel;
    // A voxel another ray entered first adds +0.
    if (block == nullptr) {
      if (unknown_on) sum += keep_if(w_unknown, counted);
    } else {
      const map::Voxel& v = block[local];
      if (v.log_odds == map::kUnknownLogOdds) {
        if (unknown_on) sum += keep_if(w_unknown, counted);
      } else {
        const bool occupied = v.log_odds >= 0;
        if (v.last_session != open) {  // not yet seen in the open session
          if (revisit_on) {
            const std::uint32_t since = current - v.last_session;
            const float revisit = revisit_term_[since < kSigmaEntries ? since : kSigmaEntries - 1u];
            sum += keep_if(revisit, counted);
          }
          if (dynamic_here && map::n_fo(v) + map::n_of(v) >= min_changes) {
            if (occupied) {
              if (counted) {
                sum += occ_dyn_factor_[map::n_of(v)] * recip_[map::n_occ(v)];
              }
            } else if ((dyn_bits[idx >> 3] & mask) == 0) {
              dyn_bits[idx >> 3] = static_cast<std::uint8_t>(dyn_bits[idx >> 3] | mask);
              line[slot(n)] = free_dyn_factor_[map::n_fo(v)] * recip_[map::n_free(v)];
              line_bit[slot(n)] = idx;
            }
          }
        }
        if (occupied) {
          drop_pending();
          *steps += static_cast<std::uint32_t>(n);
          return sum;
        }
      }
    }
    const std::uint32_t axis = advance();
    near_idx += near_step[axis];
    if (move_local(axis)) enter_block();
  }
  // Beyond the near field no voxel is shared: nothing to claim.
  while (t < end_t) {
    if (block == nullptr) {
      // An unobserved block is unknown throughout: count the voxels to where the ray leaves it
      // without reading any.
      std::uint32_t k = 0;
      bool left = false;
      do {
        ++k;
        left = move_local(advance());
      } while (!left && t < end_t);
      n += static_cast<std::int32_t>(k);
      if (unknown_on) sum += w_unknown * static_cast<float>(k);
      if (left && t < end_t) enter_block();
      continue;
    }
    ++n;
    // One slot falls due per step; after a skip also those of the skipped steps, in order.
    if (committed + lag + 1 < n) commit_due(n - 1);
    committed = n - lag;
    sum += line[slot(committed)];
    line[slot(committed)] = 0.0f;
    const map::Voxel& v = block[local];
    if (v.log_odds == map::kUnknownLogOdds) {
      if (unknown_on) sum += w_unknown;
    } else {
      const bool occupied = v.log_odds >= 0;
      if (v.last_session != open) {  // not yet seen in the open session
        if (revisit_on) {
          const std::uint32_t since = current - v.last_session;
          sum += revisit_term_[since < kSigmaEntries ? since : kSigmaEntries - 1u];
        }
        if (dynamic_here && map::n_fo(v) + map::n_of(v) >= min_changes) {
          if (occupied) {
            sum += occ_dyn_factor_[map::n_of(v)] * recip_[map::n_occ(v)];
          } else {
            line[slot(n)] = free_dyn_factor_[map::n_fo(v)] * recip_[map::n_free(v)];
          }
        }
      }
      if (occupied) {
        drop_pending();
        *steps += static_cast<std::uint32_t>(n);
        return sum;
      }
    }
    if (move_local(advance())) enter_block();
  }
  commit_due(n + lag);  // the ray ended with no occupied voxel: every waiting term counts
  *steps += static_cast<std::uint32_t>(n);
  return sum;
}

}  // namespace revisit::explore
