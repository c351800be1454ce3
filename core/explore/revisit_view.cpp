#include "core/explore/revisit_view.hpp"

#include <cmath>

#include "core/map/voxel_ray.hpp"

namespace revisit::explore {
namespace {

constexpr float kPi = 3.14159265358979f;
constexpr float kTwoPi = 2.0f * kPi;
constexpr std::uint32_t kMaxSessionsSince = 64;  // 1 - (1 - p)^Δ is within 2^-64 of 1 beyond
constexpr std::size_t kPad = 16;

std::int32_t floor_key(float x, float inv_res) {
  return static_cast<std::int32_t>(std::floor(x * inv_res));
}

}  // namespace

std::size_t RevisitViewFinder::required_bytes(const RevisitConfig& c) {
  return sizeof(Block) * c.max_blocks + (2 * sizeof(float) + sizeof(std::uint32_t)) * c.yaw_bins +
         4 * kPad;
}

Status RevisitViewFinder::init(const RevisitConfig& config, const GainConfig& camera,
                               float resolution_m, const plan::Aabb& bounds, MemoryArena& arena) {
  const float bin_rad = kTwoPi / static_cast<float>(config.yaw_bins == 0 ? 1 : config.yaw_bins);
  const std::uint32_t window = static_cast<std::uint32_t>(camera.hfov_rad / bin_rad);
  if (config.max_blocks == 0 || config.candidates == 0 || config.yaw_bins == 0 || window == 0 ||
      window > config.yaw_bins || !(resolution_m > 0.0f) || !bounds.valid() ||
      !plan::is_finite(bounds.min) || !plan::is_finite(bounds.max) ||
      !(config.min_view_m >= 0.0f) || !(config.max_view_m >= config.min_view_m) ||
      !std::isfinite(config.max_view_m) || !(config.max_distance_m > 0.0f) ||
      !(config.lambda >= 0.0f) || !std::isfinite(config.min_expected_changes) ||
      !(config.min_transition_p >= 0.0f && config.min_transition_p <= 1.0f) ||
      !(config.min_mean_change_p >= 0.0f && config.min_mean_change_p <= 1.0f) ||
      !(config.way_home_max_detour_m > 0.0f) || !(camera.range_m > 0.0f) ||
      !(camera.vfov_rad > 0.0f)) {
    return Status::kInvalidArgument;
  }
  if (arena.remaining() < required_bytes(config)) return Status::kCapacity;
  blocks_ = arena.take_array<Block>(config.max_blocks);
  bins_ = arena.take_array<float>(config.yaw_bins);
  bin_voxels_ = arena.take_array<float>(config.yaw_bins);
  bin_blocks_ = arena.take_array<std::uint32_t>(config.yaw_bins);
  if (blocks_ == nullptr || bins_ == nullptr || bin_voxels_ == nullptr || bin_blocks_ == nullptr) {
    return Status::kCapacity;
  }
  config_ = config;
  res_m_ = resolution_m;
  half_vfov_rad_ = 0.5f * camera.vfov_rad;
  // Views to fly to are scored on what lies within max_view_m (a camera sees far things at few
  // pixels); parking, which costs nothing, on all the camera sees.
  camera_range_m_ = camera.range_m;
  view_range_m_ = camera.range_m < config.max_view_m ? camera.range_m : config.max_view_m;
  bounds_ = bounds;
  window_bins_ = window;
  block_count_ = 0;
  return Status::kOk;
}

float RevisitViewFinder::change_weight(const map::Voxel& v, std::uint32_t open_session,
                                       std::uint32_t current_session) const {
  if (!map::is_known(v)) return 0.0f;
  std::uint32_t last = map::last_session(v);
  if (open_session != 0 && last == open_session) {
    if (!next_session_) return 0.0f;  // seen in this session already
    last = current_session;
    ++current_session;  // weighed for the next session, as if this one had ended
  }
  if (map::n_fo(v) + map::n_of(v) < config_.min_changes) return 0.0f;
  const float p = map::state_of(v) == map::VoxelState::kOccupied ? map::p_of(v) : map::p_fo(v);
  if (p < config_.min_transition_p) return 0.0f;
  std::uint32_t since = current_session > last ? current_session - last : 1u;
  if (since > kMaxSessionsSince) since = kMaxSessionsSince;
  return 1.0f - std::pow(1.0f - p, static_cast<float>(since));
}

void RevisitViewFinder::keep_block(const Block& b) {
  if (block_count_ < config_.max_blocks) {
    blocks_[block_count_++] = b;
    return;
  }
  std::uint32_t lightest = 0;
  for (std::uint32_t i = 1; i < block_count_; ++i) {
    if (blocks_[i].weight < blocks_[lightest].weight) lightest = i;
  }
  if (b.weight > blocks_[lightest].weight) blocks_[lightest] = b;
}

namespace {

// Whether all six face neighbours of voxel `i` of a block are known; `around` holds the block's
// face neighbours (index 2 * axis + (step > 0)), nullptr where a block holds no observation.
bool neighbours_known(const map::Voxel* block, const map::Voxel* const around[6], std::uint32_t i) {
  const std::uint32_t local[3] = {i & 7u, (i >> 3) & 7u, i >> 6};
  static constexpr std::uint32_t kStride[3] = {1u, 8u, 64u};
  for (int axis = 0; axis < 3; ++axis) {
    for (int up = 0; up < 2; ++up) {
      const bool leaves = up != 0 ? local[axis] == 7u : local[axis] == 0u;
      const map::Voxel* v = nullptr;
      if (!leaves) {
        v = block + (up != 0 ? i + kStride[axis] : i - kStride[axis]);
      } else if (around[2 * axis + up] != nullptr) {
        // The same voxel row on the far side of the face: the other end of the axis.
        v = around[2 * axis + up] + (up != 0 ? i - 7u * kStride[axis] : i + 7u * kStride[axis]);
      }
      if (v == nullptr || !map::is_known(*v)) return false;
    }
  }
  return true;
}

}  // namespace

void RevisitViewFinder::weigh_blocks(const VoxelSource& map) {
  block_count_ = 0;
  changing_blocks_ = 0;
  const float inv_res = 1.0f / res_m_;
  const std::int32_t lo[3] = {floor_key(bounds_.min.x, inv_res) >> 3,
                              floor_key(bounds_.min.y, inv_res) >> 3,
                              floor_key(bounds_.min.z, inv_res) >> 3};
  const std::int32_t hi[3] = {floor_key(bounds_.max.x, inv_res) >> 3,
                              floor_key(bounds_.max.y, inv_res) >> 3,
                              floor_key(bounds_.max.z, inv_res) >> 3};
  const std::uint32_t open = map.open_session();
  const std::uint32_t current = map.current_session();
  for (std::int32_t bz = lo[2]; bz <= hi[2]; ++bz) {
    for (std::int32_t by = lo[1]; by <= hi[1]; ++by) {
      for (std::int32_t bx = lo[0]; bx <= hi[0]; ++bx) {
        const map::VoxelKey key{bx, by, bz};
        const map::Voxel* voxels = map.block(key);
        if (voxels == nullptr) continue;
        const map::Voxel* around[6] = {nullptr, nullptr, nullptr, nullptr, nullptr, nullptr};
        bool around_read = false;
        float weight = 0.0f;
        float count = 0.0f;
        float sum[3] = {0.0f, 0.0f, 0.0f};
        for (std::uint32_t i = 0; i < map::kBlockVoxels; ++i) {
          const float w = change_weight(voxels[i], open, current);
          if (w <= 0.0f) continue;
          if (!around_read) {
            around_read = true;
            around[0] = map.block(map::VoxelKey{bx - 1, by, bz});
            around[1] = map.block(map::VoxelKey{bx + 1, by, bz});
            around[2] = map.block(map::VoxelKey{bx, by - 1, bz});
            around[3] = map.block(map::VoxelKey{bx, by + 1, bz});
            around[4] = map.block(map::VoxelKey{bx, by, bz - 1});
            around[5] = map.block(map::VoxelKey{bx, by, bz + 1});
          }
          // A voxel next to space never observed is the surface of something never seen
          // through (a wall's inside): such surfaces flip with the view angle (a half-filled
          // voxel is a miss for grazing rays, a hit for direct ones), not because they change.
          if (!neighbours_known(voxels, around, i)) continue;
          weight += w;
          count += 1.0f;
          sum[0] += w * static_cast<float>(i & 7);
          sum[1] += w * static_cast<float>((i >> 3) & 7);
          sum[2] += w * static_cast<float>(i >> 6);
        }
        if (weight <= 0.0f) continue;
        ++changing_blocks_;
        Block b;
        b.key = key;
        b.weight = weight;
        b.voxels = count;
        // Weighted mean of the voxel centres.
        b.centroid = plan::Vec3f{(static_cast<float>(bx * 8) + sum[0] / weight + 0.5f) * res_m_,
                                 (static_cast<float>(by * 8) + sum[1] / weight + 0.5f) * res_m_,
                                 (static_cast<float>(bz * 8) + sum[2] / weight + 0.5f) * res_m_};
        keep_block(b);
      }
    }
  }
}

bool RevisitViewFinder::sight_line_clear(const VoxelSource& map, const plan::Vec3f& from,
                                         const Block& to) const {
  const double inv_res = 1.0 / static_cast<double>(res_m_);
  const double a[3] = {static_cast<double>(from.x) * inv_res, static_cast<double>(from.y) * inv_res,
                       static_cast<double>(from.z) * inv_res};
  const double b[3] = {static_cast<double>(to.centroid.x) * inv_res,
                       static_cast<double>(to.centroid.y) * inv_res,
                       static_cast<double>(to.centroid.z) * inv_res};
  map::VoxelRay ray(a, b);
  map::VoxelKey cached_key{};
  const map::Voxel* cached = nullptr;
  bool have_cached = false;
  for (;;) {
    const map::VoxelKey k{ray.key()[0], ray.key()[1], ray.key()[2]};
    const map::VoxelKey bk = map::block_of(k);
    if (bk == to.key) return true;  // what blocks the view inside the block is what changes
    if (!have_cached || bk != cached_key) {
      cached = map.block(bk);
      cached_key = bk;
      have_cached = true;
    }
    if (cached != nullptr &&
        map::state_of(cached[map::local_index(k)]) == map::VoxelState::kOccupied) {
      return false;
    }
    if (ray.remaining() == 0) return true;
    ray.step();
  }
}

float RevisitViewFinder::score(const VoxelSource& map, const plan::Vec3f& c, float range_m,
                               float* yaw_rad, float* voxels, std::uint32_t* seen) {
  const std::uint32_t n = config_.yaw_bins;
  for (std::uint32_t i = 0; i < n; ++i) {
    bins_[i] = 0.0f;
    bin_voxels_[i] = 0.0f;
    bin_blocks_[i] = 0;
  }
  const float bin_rad = kTwoPi / static_cast<float>(n);
  for (std::uint32_t i = 0; i < block_count_; ++i) {
    const Block& b = blocks_[i];
    const plan::Vec3f d = b.centroid - c;
    const float horizontal = std::sqrt(d.x * d.x + d.y * d.y);
    const float dist = plan::norm(d);
    if (dist > range_m || dist < 1e-3f) continue;
    if (std::fabs(std::atan2(d.z, horizontal)) > half_vfov_rad_) continue;
    if (!sight_line_clear(map, c, b)) continue;
    std::uint32_t bin = static_cast<std::uint32_t>((std::atan2(d.y, d.x) + kPi) / bin_rad);
    if (bin >= n) bin = n - 1;
    bins_[bin] += b.weight;
    bin_voxels_[bin] += b.voxels;
    ++bin_blocks_[bin];
  }
  // Best circular window of window_bins_ bins (sums over each window from scratch: at most
  // yaw_bins^2 additions, and no drift from a running sum).
  float best = -1.0f;
  std::uint32_t best_first = 0;
  for (std::uint32_t first = 0; first < n; ++first) {
    float sum = 0.0f;
    for (std::uint32_t i = 0; i < window_bins_; ++i) sum += bins_[(first + i) % n];
    if (sum > best) {
      best = sum;
      best_first = first;
    }
  }
  float best_voxels = 0.0f;
  std::uint32_t best_count = 0;
  // The heading: the weighted mean direction of the window's bins (every window holding the
  // same blocks ties; the mean centres the view on them).
  float sin_sum = 0.0f;
  float cos_sum = 0.0f;
  for (std::uint32_t i = 0; i < window_bins_; ++i) {
    const std::uint32_t b = (best_first + i) % n;
    best_voxels += bin_voxels_[b];
    best_count += bin_blocks_[b];
    const float centre = (static_cast<float>(b) + 0.5f) * bin_rad - kPi;
    sin_sum += bins_[b] * std::sin(centre);
    cos_sum += bins_[b] * std::cos(centre);
  }
  const float yaw =
      best > 0.0f
          ? std::atan2(sin_sum, cos_sum)
          : (static_cast<float>(best_first) + 0.5f * static_cast<float>(window_bins_)) * bin_rad -
                kPi;
  *yaw_rad = yaw > kPi ? yaw - kTwoPi : yaw;
  *voxels = best_voxels;
  *seen = best_count;
  return best;
}

Status RevisitViewFinder::park_yaw(const VoxelSource& map, const plan::Vec3f& position,
                                   float* yaw_rad, float* expected_changes) {
  if (blocks_ == nullptr) return Status::kNotInitialised;
  if (!plan::is_finite(position) || !bounds_.contains(position)) return Status::kOutOfBounds;
  next_session_ = true;
  weigh_blocks(map);
  next_session_ = false;
  float voxels = 0.0f;
  std::uint32_t seen = 0;
  float yaw = 0.0f;
  const float expected =
      block_count_ == 0 ? 0.0f : score(map, position, camera_range_m_, &yaw, &voxels, &seen);
  if (expected_changes != nullptr) *expected_changes = expected;
  if (block_count_ == 0 || expected < config_.min_expected_changes) return Status::kNotFound;
  *yaw_rad = yaw;
  return Status::kOk;
}

Status RevisitViewFinder::find(const VoxelSource& map, plan::EdgeChecker& checker,
                               const plan::Vec3f& start, Rng& rng, RevisitView* out,
                               const plan::Vec3f* then_to) {
  if (blocks_ == nullptr) return Status::kNotInitialised;
  *out = RevisitView{};
  if (!plan::is_finite(start) || !bounds_.contains(start)) return Status::kOutOfBounds;
  weigh_blocks(map);
  out->changing_blocks = changing_blocks_;
  if (block_count_ == 0) return Status::kNotFound;
  // A view on the way home costs no exploring time: any expected change is worth it.
  const float min_mean_p = then_to != nullptr ? 0.0f : config_.min_mean_change_p;
  const float direct = then_to != nullptr ? plan::distance(start, *then_to) : 0.0f;
  float total = 0.0f;
  for (std::uint32_t i = 0; i < block_count_; ++i) total += blocks_[i].weight;
  checker.hold_map();
  float best = -1.0f;
  for (std::uint32_t k = 0; k <= config_.candidates; ++k) {
    // The start itself (a turn on the spot), then around blocks drawn by weight, at a random
    // heading, distance and height.
    plan::Vec3f c = start;
    if (k > 0) {
      float u = rng.uniform01() * total;
      std::uint32_t i = 0;
      while (i + 1 < block_count_ && u >= blocks_[i].weight) u -= blocks_[i++].weight;
      const plan::Vec3f& target = blocks_[i].centroid;
      const float heading = rng.uniform(-kPi, kPi);
      const float dist = rng.uniform(config_.min_view_m, config_.max_view_m);
      c = plan::Vec3f{target.x + dist * std::cos(heading), target.y + dist * std::sin(heading),
                      target.z + rng.uniform(-0.5f, 1.0f)};
    }
    if (!bounds_.contains(c)) continue;
    // The flight it adds: to it, or on the way to then_to, the detour.
    const float flight = then_to != nullptr
                             ? plan::distance(c, start) + plan::distance(c, *then_to) - direct
                             : plan::distance(c, start);
    if (flight > (then_to != nullptr ? config_.way_home_max_detour_m : config_.max_distance_m) ||
        !checker.edge_free(c, c)) {
      continue;
    }
    float yaw = 0.0f;
    std::uint32_t seen = 0;
    float voxels = 0.0f;
    const float expected = score(map, c, view_range_m_, &yaw, &voxels, &seen);
    const float discounted = expected * std::exp(-config_.lambda * flight);
    if (expected >= config_.min_expected_changes && expected >= min_mean_p * voxels &&
        discounted > best) {
      best = discounted;
      out->position = c;
      out->yaw_rad = yaw;
      out->expected_changes = expected;
      out->changing_voxels = voxels;
      out->blocks_seen = seen;
    }
  }
  checker.release_map();
  return best >= 0.0f ? Status::kOk : Status::kNotFound;
}

}  // namespace revisit::explore
