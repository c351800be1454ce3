#include "core/explore/gain.hpp"

#include <cmath>
#include <cstring>

#include "core/explore/gain_detail.hpp"

namespace revisit::explore {

using namespace detail;  // NOLINT(google-build-using-namespace): the implementation's own helpers

namespace {

float wrap_pi(float a) {
  while (a > kPi) a -= kTwoPi;
  while (a <= -kPi) a += kTwoPi;
  return a;
}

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

void GainEvaluator::setup_ray(const float dir[3], RaySetup* setup) {
  // Components within 1e-9 of zero: the ray never crosses that axis' boundaries.
  for (int a = 0; a < 3; ++a) {
    const float d = dir[a];
    const bool moves = d > 1.0e-9f || d < -1.0e-9f;
    setup->step[a] = !moves ? 0 : (d > 0.0f ? 1 : -1);
    setup->inv_dir[a] = moves ? 1.0f / d : 0.0f;
    setup->t_delta[a] = to_ray_time(moves ? 1.0f / (d > 0.0f ? d : -d) : kRayTimeMax);
  }
}

GainEvaluator::RayState GainEvaluator::ray_from(const RaySetup& setup, const float origin[3],
                                                const std::int32_t okey[3]) {
  RayState r;
  RayTime t_max[3];
  for (int a = 0; a < 3; ++a) {
    r.step[a] = setup.step[a];
    // To the first boundary ahead: the voxel's upper face going up, its lower face going down.
    t_max[a] =
        setup.step[a] == 0
            ? setup.t_delta[a]
            : to_ray_time((static_cast<float>(okey[a] + (setup.step[a] > 0 ? 1 : 0)) - origin[a]) *
                          setup.inv_dir[a]);
  }
  r.tx = t_max[0];
  r.ty = t_max[1];
  r.tz = t_max[2];
  r.dtx = setup.t_delta[0];
  r.dty = setup.t_delta[1];
  r.dtz = setup.t_delta[2];
  return r;
}

std::uint64_t GainEvaluator::range_end_time(const GainConfig& c, float res) {
  return to_ray_time(c.range_m * (1.0f / res) - 1.0e-3f);  // as evaluate() cuts a ray at range
}

void GainEvaluator::template_extent(const GainConfig& c, float res, float near_m,
                                    const RaySetup& setup, RayTemplate* t) {
  // From the centre of the origin voxel, as every walk on the term grid starts.
  const float inv_res = 1.0f / res;
  const float centre[3] = {0.5f, 0.5f, 0.5f};
  const std::int32_t key[3] = {0, 0, 0};
  const RayState r = ray_from(setup, centre, key);
  t->t0[0] = r.tx;
  t->t0[1] = r.ty;
  t->t0[2] = r.tz;
  t->steps = steps_before(r, range_end_time(c, res));
  const std::uint32_t near_steps = steps_before(r, to_ray_time(near_m * inv_res));
  t->near_steps = near_steps < t->steps ? near_steps : t->steps;
}

std::uint32_t GainEvaluator::steps_before(const RayState& r, std::uint64_t end_t) {
  const RayTime t0[3] = {r.tx, r.ty, r.tz};
  const RayTime dt[3] = {r.dtx, r.dty, r.dtz};
  return count_steps(t0, dt, end_t);
}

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
  // Rays rise or fall at most sin(vfov / 2) per unit of length, so the near field is flatter.
  const float rise = std::sin(0.5f * c.vfov_rad) * near + diag;
  std::uint32_t half_z = static_cast<std::uint32_t>(std::ceil(rise / res)) + 2u;
  if (half_z > half) half_z = half;
  const std::uint64_t side = 2u * std::uint64_t{half} + 1u;
  const std::uint64_t height = 2u * std::uint64_t{half_z} + 1u;
  const std::uint64_t bytes = side * side * height;  // one byte per voxel
  if (bytes > c.max_near_field_bytes) return false;
  out->template_steps = 0;
  out->template_near_steps = 0;
  if (c.term_grid_voxels > 0) {
    for (std::uint32_t i = 0; i < n; ++i) {
      float dir[3];
      ray_direction(c, i, dir);
      RaySetup setup;
      setup_ray(dir, &setup);
      RayTemplate t;
      template_extent(c, res, near, setup, &t);
      out->template_steps += t.steps;
      out->template_near_steps += t.near_steps;
    }
  }
  out->rays = n;
  out->window = window;
  out->near_radius_m = near;
  out->near_side = static_cast<std::uint32_t>(side);
  out->near_height = static_cast<std::uint32_t>(height);
  out->near_bytes = static_cast<std::size_t>(bytes);
  return true;
}

std::size_t GainEvaluator::required_bytes(const GainConfig& config, float resolution_m) {
  Layout l;
  if (!layout(config, resolution_m, &l)) return 0;
  const std::size_t slack = 8 * 16;
  return slack + sizeof(std::uint16_t) * l.rays + sizeof(float) * config.yaw_bins +
         sizeof(float) * (config.yaw_bins + l.window + 1) + l.near_bytes +
         sizeof(float) * kSigmaEntries + sizeof(RaySetup) * l.rays +
         sizeof(VoxelTerms) * std::size_t{config.term_grid_voxels} + template_bytes(l);
}

std::size_t GainEvaluator::template_bytes(const Layout& l) {
  if (l.template_steps == 0) return 0;
  return 3 * 8 + sizeof(RayTemplate) * l.rays +
         sizeof(std::int32_t) * (l.template_steps + l.template_near_steps);
}

std::size_t GainEvaluator::ray_template_bytes(const GainConfig& config, float resolution_m) {
  Layout l;
  return layout(config, resolution_m, &l) ? template_bytes(l) : 0;
}

Status GainEvaluator::init(const GainConfig& config, float resolution_m, MemoryArena& arena) {
  Layout l;
  if (!layout(config, resolution_m, &l)) return Status::kInvalidArgument;
  std::uint16_t* ray_bin = arena.take_array<std::uint16_t>(l.rays);
  float* bins = arena.take_array<float>(config.yaw_bins);
  float* prefix = arena.take_array<float>(config.yaw_bins + l.window + 1u);
  std::uint8_t* near_field = arena.take_array<std::uint8_t>(l.near_bytes);
  float* sigma = arena.take_array<float>(kSigmaEntries);
  RaySetup* ray_setup = arena.take_array<RaySetup>(l.rays);
  VoxelTerms* grid =
      config.term_grid_voxels > 0 ? arena.take_array<VoxelTerms>(config.term_grid_voxels) : nullptr;
  const bool templates = l.template_steps > 0;
  RayTemplate* ray_templates = templates ? arena.take_array<RayTemplate>(l.rays) : nullptr;
  std::int32_t* step_grid = templates ? arena.take_array<std::int32_t>(l.template_steps) : nullptr;
  std::int32_t* step_near =
      templates ? arena.take_array<std::int32_t>(l.template_near_steps) : nullptr;
  if (ray_bin == nullptr || bins == nullptr || prefix == nullptr || near_field == nullptr ||
      sigma == nullptr || ray_setup == nullptr ||
      (config.term_grid_voxels > 0 && grid == nullptr) ||
      (templates && (ray_templates == nullptr || step_grid == nullptr || step_near == nullptr))) {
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
  near_half_z_ = static_cast<std::int32_t>((l.near_height - 1u) / 2u);
  near_bytes_ = l.near_bytes;
  const std::uint32_t per_bin = config.rays_per_bin * config.ray_rows;
  for (std::uint32_t r = 0; r < l.rays; ++r) {
    float dir[3];
    ray_direction(config, r, dir);
    ray_bin[r] = static_cast<std::uint16_t>(r / per_bin);
    setup_ray(dir, &ray_setup[r]);  // what the traversal needs of the direction alone
  }
  ray_setup_ = ray_setup;
  templates_ = ray_templates;
  step_grid_ = step_grid;
  step_near_ = step_near;
  grid_ = grid;
  grid_capacity_ = config.term_grid_voxels;
  grid_fits_ = grid != nullptr && term_grid_geometry();
  range_end_t_ = range_end_time(config, resolution_m);
  if (templates && grid_fits_) {
    // The voxels of every ray from the centre of the origin voxel, in walk order.
    const float centre[3] = {0.5f, 0.5f, 0.5f};
    const std::int32_t key[3] = {0, 0, 0};
    const std::int32_t side = static_cast<std::int32_t>(near_side_);
    std::uint32_t first = 0, near_first = 0;
    for (std::uint32_t i = 0; i < l.rays; ++i) {
      RayTemplate& t = ray_templates[i];
      template_extent(config, resolution_m, l.near_radius_m, ray_setup[i], &t);
      t.first = first;
      t.near_first = near_first;
      RayState r = ray_from(ray_setup[i], centre, key);
      std::int32_t at[3] = {0, 0, 0};
      for (std::uint32_t k = 0; k < t.steps; ++k) {
        step_grid[first + k] = at[0] + grid_stride_[1] * at[1] + grid_stride_[2] * at[2];
        if (k < t.near_steps) step_near[near_first + k] = at[0] + side * (at[1] + side * at[2]);
        const std::uint32_t axis = r.advance();
        at[axis] += r.step[axis];
      }
      first += t.steps;
      near_first += t.near_steps;
    }
    // Every view enters the same voxel pattern, so which near-field voxels more than one ray
    // enters is known now: a ray claims voxels only up to its last shared one, and walks the
    // rest like the far field (a voxel no other ray enters needs no claim).
    std::uint8_t* const count = near_field + (near_half_ * (1 + side) + near_half_z_ * side * side);
    for (std::uint32_t i = 0; i < l.rays; ++i) {
      const RayTemplate& t = ray_templates[i];
      for (std::uint32_t k = 0; k < t.near_steps; ++k) {
        std::uint8_t& c = count[step_near[t.near_first + k]];
        if (c < 2) ++c;
      }
    }
    for (std::uint32_t i = 0; i < l.rays; ++i) {
      RayTemplate& t = ray_templates[i];
      std::uint32_t shared = 0;
      for (std::uint32_t k = 0; k < t.near_steps; ++k) {
        if (count[step_near[t.near_first + k]] > 1) shared = k + 1;
      }
      t.near_steps = shared;
    }
    std::memset(near_field, 0, l.near_bytes);
  }
  for (std::uint32_t d = 0; d < kSigmaEntries; ++d) {
    sigma[d] =
        1.0f / (1.0f + std::exp(-config.sigmoid_a * (static_cast<float>(d) - config.sigmoid_b)));
  }
  for (std::uint32_t n = 0; n < map::kCounterTableSize; ++n)
    recip_[n] = 1.0f / static_cast<float>(n + 2u);
  static_assert(sizeof(revisit_term_) == sizeof(float) * kSigmaEntries, "one per sigma entry");
  for (std::uint32_t d = 0; d < kSigmaEntries; ++d) {
    revisit_term_[d] = config.revisit_on ? config.w_revisit * sigma[d] : 0.0f;
  }
  unknown_term_ = config.unknown_on ? config.w_unknown : 0.0f;
  for (std::uint32_t n = 0; n < map::kCounterTableSize; ++n) {
    free_dyn_factor_[n] = config.w_dynamic * phi_ * static_cast<float>(n + 1u);
    occ_dyn_factor_[n] = config.w_dynamic * static_cast<float>(n + 1u);
  }
  std::memset(bins, 0, sizeof(float) * config.yaw_bins);
  ray_bin_ = ray_bin;
  bins_ = bins;
  prefix_ = prefix;
  near_field_ = near_field;
  sigma_table_ = sigma;
  grid_ready_ = false;
  stats_ = GainStats{};
  return Status::kOk;
}

void GainEvaluator::forget_blocks() {
  if (++generation_ == 0) {  // wrapped: forget every entry explicitly
    for (BlockCacheEntry& e : block_cache_) e.generation = 0;
    generation_ = 1;
  }
}

void GainEvaluator::read_sessions(const VoxelSource& map) {
  open_session_ = map.open_session();
  current_session_ = map.current_session();
  open_stamp_ = open_session_ == 0u ? 0x10000u : open_session_;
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
      e->checked = map::last_session(e->voxels[i]) == open_session_;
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
  read_sessions(map);
  if (!hold_blocks_) forget_blocks();
  std::memset(near_field_, 0, near_bytes_);
  std::memset(bins_, 0, sizeof(float) * config_.yaw_bins);

  // Rays leave from the centre of the position's voxel (so every view's rays enter the same
  // voxel pattern, which the term grid's walk reads from per-ray templates).
  const std::int32_t okey[3] = {floor_to_int(p.x * inv_res_), floor_to_int(p.y * inv_res_),
                                floor_to_int(p.z * inv_res_)};
  const float origin[3] = {static_cast<float>(okey[0]) + 0.5f, static_cast<float>(okey[1]) + 0.5f,
                           static_cast<float>(okey[2]) + 0.5f};  // voxel units
  const float lo[3] = {config_.bounds.min.x, config_.bounds.min.y, config_.bounds.min.z};
  const float hi[3] = {config_.bounds.max.x, config_.bounds.max.y, config_.bounds.max.z};
  const float pm[3] = {origin[0] * res_m_, origin[1] * res_m_, origin[2] * res_m_};
  if (grid_ready_) {
    grid_origin_index_ = (okey[0] - grid_lo_[0]) + (okey[1] - grid_lo_[1]) * grid_stride_[1] +
                         (okey[2] - grid_lo_[2]) * grid_stride_[2];
  } else {
    origin_block_ =
        lookup_block(map, okey[0] >> 3, okey[1] >> 3, okey[2] >> 3, &origin_block_checked_);
  }
  near_origin_index_ = near_half_ * (1 + static_cast<std::int32_t>(near_side_)) +
                       near_half_z_ * static_cast<std::int32_t>(near_side_ * near_side_);
  std::uint32_t steps = 0;
  for (std::uint32_t r = 0; r < ray_count_; ++r) {
    const RaySetup& setup = ray_setup_[r];
    // Where the ray leaves the bounds (the origin is inside, so it never re-enters).
    float t_end = config_.range_m;
    for (int a = 0; a < 3; ++a) {
      if (setup.step[a] != 0) {
        const float t = ((setup.step[a] > 0 ? hi[a] : lo[a]) - pm[a]) * setup.inv_dir[a];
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

}  // namespace revisit::explore
