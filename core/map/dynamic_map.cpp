#include "core/map/dynamic_map.hpp"

#include <cfloat>
#include <cmath>
#include <cstring>

#include "core/map/dynamic_map_detail.hpp"
#include "core/map/voxel_ray.hpp"

namespace revisit::map {

using namespace detail;  // NOLINT(google-build-using-namespace): the implementation's own helpers

namespace {

constexpr std::uint32_t kMaxBlockCapacity = 1u << 24;
constexpr std::uint32_t kMaxCacheBits = 8;
// Voxel sizes the ray arithmetic is exact enough for: below 0.1 mm float ray lengths in voxels
// lose their integer part, above 1 km a voxel key range of 2^21 means nothing for a robot.
constexpr float kMinResolutionM = 1e-4f;
constexpr float kMaxResolutionM = 1e3f;
constexpr std::size_t kAlign = 64;
// Per pool slot: voxels, packed key, scan entry, session flag, session list entry.
constexpr std::size_t kBytesPerBlock =
    kBlockVoxels * sizeof(Voxel) + sizeof(std::uint64_t) + 2 * sizeof(std::uint32_t) + 1;

struct Layout {
  bool valid = false;
  std::uint32_t hash_size = 0;
  std::uint32_t scan_capacity = 0;
  std::uint32_t cache_size = 0;
  std::uint64_t fixed_bytes = 0;  // index + scan scratch + cache + local grid
  std::uint64_t total_bytes = 0;  // everything incl. alignment slack
  std::uint32_t local_dim = 0;    // blocks per edge of the dense grid, 0 = none
  std::int32_t local_half_voxels = 0;
};

constexpr std::uint64_t kMaxLocalBlocks = 1u << 24;  // so at most 256 blocks per edge
// Per block of the dense grid: miss and hit masks, list entry, dirty flag.
constexpr std::size_t kLocalBytesPerBlock = 16 * sizeof(std::uint64_t) + sizeof(std::uint32_t) + 1;
constexpr std::size_t kSpareWords = 8;  // after the grid's masks: what waiting SIMD lanes mark

Layout layout_of(const MapConfig& c) {
  Layout l;
  FixedLogOdds f;
  const double res = static_cast<double>(c.resolution_m);
  if (!(c.resolution_m >= kMinResolutionM && c.resolution_m <= kMaxResolutionM) ||
      !std::isfinite(1.0 / res) || to_fixed_log_odds(c.params, f) != Status::kOk ||
      c.block_capacity == 0 || c.block_capacity > kMaxBlockCapacity || c.max_probe == 0 ||
      c.block_cache_bits > kMaxCacheBits || !(c.local_range_m >= 0.0f) ||
      !std::isfinite(c.local_range_m)) {
    return l;
  }
  std::uint64_t local_blocks = 0;
  if (c.local_simd_max_lanes != 0 && c.local_simd_max_lanes != 4 && c.local_simd_max_lanes != 8 &&
      c.local_simd_max_lanes != 16) {
    return l;
  }
  if (c.local_range_m > 0.0f) {
    const double h = std::ceil(static_cast<double>(c.local_range_m) / res) + 1.0;
    if (!(h <= static_cast<double>(kMaxVoxelCoord))) return l;
    l.local_half_voxels = static_cast<std::int32_t>(h);
    const std::uint64_t dim = 2 * ((static_cast<std::uint64_t>(h) + 7) / 8) + 1;
    local_blocks = dim * dim * dim;
    if (local_blocks > kMaxLocalBlocks) return l;
    l.local_dim = static_cast<std::uint32_t>(dim);
  }
  const std::uint64_t requested =
      c.hash_capacity != 0 ? c.hash_capacity : std::uint64_t{2} * c.block_capacity;
  if (requested > (1u << 31) || requested < c.block_capacity) return l;
  l.hash_size = BlockIndex::table_size(static_cast<std::uint32_t>(requested));
  l.scan_capacity = c.scan_block_capacity != 0 ? c.scan_block_capacity : c.block_capacity;
  l.cache_size = c.block_cache_bits != 0 ? 1u << (3 * c.block_cache_bits) : 0u;
  l.fixed_bytes = BlockIndex::bytes_for(l.hash_size) +
                  (std::uint64_t{l.scan_capacity} + 1) * DynamicMap::kScanBlockBytes +
                  std::uint64_t{l.cache_size} * (sizeof(std::uint64_t) + sizeof(std::uint32_t)) +
                  local_blocks * kLocalBytesPerBlock + std::uint64_t{l.local_dim} * 64 +
                  (local_blocks != 0 ? kSpareWords * sizeof(std::uint64_t) : 0) +
                  (local_blocks != 0 ? kLocalQueueBytes + kLocalLanesBytes : 0);
  l.total_bytes = std::uint64_t{c.block_capacity} * kBytesPerBlock + l.fixed_bytes + 12 * kAlign;
  if (l.total_bytes > static_cast<std::uint64_t>(~std::size_t{0})) return l;
  l.valid = true;
  return l;
}

inline std::uint32_t cache_index(std::int32_t bx, std::int32_t by, std::int32_t bz,
                                 std::uint32_t bits) {
  const std::uint32_t m = (1u << bits) - 1u;
  return (static_cast<std::uint32_t>(bx) & m) | ((static_cast<std::uint32_t>(by) & m) << bits) |
         ((static_cast<std::uint32_t>(bz) & m) << (2 * bits));
}

// Key of a coordinate already scaled to voxel units; false if non-finite or beyond the extent.
inline bool scaled_to_key(double u, std::int32_t& k) {
  if (!(u >= -static_cast<double>(kMaxVoxelCoord) &&
        u < static_cast<double>(kMaxVoxelCoord) + 1.0)) {
    return false;
  }
  k = VoxelRay::floor_i(u);
  return true;
}

inline void update_counters(Voxel& v, VoxelState start, VoxelState now) {
  std::uint32_t c[4] = {n_free(v), n_fo(v), n_occ(v), n_of(v)};
  if (start == VoxelState::kFree) {
    ++c[0];
    if (now == VoxelState::kOccupied) ++c[1];
  } else if (start == VoxelState::kOccupied) {
    ++c[2];
    if (now == VoxelState::kFree) ++c[3];
  } else {
    return;
  }
  if (counters_saturated(c[0], c[1], c[2], c[3])) {
    for (std::uint32_t& n : c) n >>= 1;
  }
  set_counters(v, c[0], c[1], c[2], c[3]);
}

}  // namespace

std::size_t DynamicMap::required_bytes(const MapConfig& config) {
  const Layout l = layout_of(config);
  return l.valid ? static_cast<std::size_t>(l.total_bytes) : 0;
}

Status DynamicMap::init(const MapConfig& config, void* memory, std::size_t bytes) {
  MemoryArena arena(memory, bytes);
  return init(config, arena);
}

Status DynamicMap::init(const MapConfig& config, MemoryArena& arena) {
  voxels_ = nullptr;
  const Layout l = layout_of(config);
  if (!l.valid) return Status::kInvalidArgument;
  FixedLogOdds fixed;
  (void)to_fixed_log_odds(config.params, fixed);

  const std::uint32_t cap = config.block_capacity;
  Voxel* voxels =
      static_cast<Voxel*>(arena.take(std::size_t{cap} * kBlockVoxels * sizeof(Voxel), kAlign));
  slot_keys_ = arena.take_array<std::uint64_t>(cap);
  slot_scan_entry_ = arena.take_array<std::uint32_t>(cap);
  slot_in_session_ = arena.take_array<std::uint8_t>(cap);
  session_blocks_ = arena.take_array<std::uint32_t>(cap);
  scan_blocks_ = static_cast<ScanBlock*>(
      arena.take((std::size_t{l.scan_capacity} + 1) * sizeof(ScanBlock), kAlign));
  cache_keys_ = l.cache_size != 0 ? arena.take_array<std::uint64_t>(l.cache_size) : nullptr;
  cache_slots_ = l.cache_size != 0 ? arena.take_array<std::uint32_t>(l.cache_size) : nullptr;
  const std::size_t local_blocks = std::size_t{l.local_dim} * l.local_dim * l.local_dim;
  local_masks_ = local_blocks != 0
                     ? static_cast<std::uint64_t*>(arena.take(
                           (local_blocks * 16 + kSpareWords) * sizeof(std::uint64_t), kAlign))
                     : nullptr;
  local_list_ = local_blocks != 0 ? arena.take_array<std::uint32_t>(local_blocks) : nullptr;
  local_dirty_ = local_blocks != 0 ? arena.take_array<std::uint8_t>(local_blocks) : nullptr;
  local_row_ =
      local_blocks != 0 ? arena.take_array<std::uint64_t>(std::size_t{l.local_dim} * 8) : nullptr;
  local_queue_ = local_blocks != 0
                     ? static_cast<LocalQueue*>(arena.take(sizeof(LocalQueue), kAlign))
                     : nullptr;
  local_lanes_ = local_blocks != 0
                     ? static_cast<LocalLanes*>(arena.take(sizeof(LocalLanes), kAlign))
                     : nullptr;
  if ((local_blocks != 0 &&
       (local_masks_ == nullptr || local_list_ == nullptr || local_dirty_ == nullptr ||
        local_row_ == nullptr || local_queue_ == nullptr || local_lanes_ == nullptr)) ||
      voxels == nullptr || slot_keys_ == nullptr || slot_scan_entry_ == nullptr ||
      slot_in_session_ == nullptr || session_blocks_ == nullptr || scan_blocks_ == nullptr ||
      (l.cache_size != 0 && (cache_keys_ == nullptr || cache_slots_ == nullptr)) ||
      !index_.init(arena, l.hash_size, config.max_probe)) {
    return Status::kCapacity;
  }
  config_ = config;
  fixed_ = fixed;
  inv_res_ = 1.0 / static_cast<double>(config.resolution_m);
  bytes_reserved_ = static_cast<std::size_t>(l.total_bytes);
  fixed_bytes_ = static_cast<std::size_t>(l.fixed_bytes);
  scan_capacity_ = l.scan_capacity;
  spare_masks_ = scan_blocks_[scan_capacity_].miss;
  cache_bits_ = l.cache_size != 0 ? config.block_cache_bits : 0;
  local_dim_ = l.local_dim;
  local_half_blocks_ = static_cast<std::int32_t>(l.local_dim / 2);
  local_reach_ = static_cast<double>(l.local_half_voxels);
  for (std::size_t i = 0; i < local_blocks * 16; ++i) local_masks_[i] = 0;
  local_hit_words_ = local_blocks * 8;
  local_edge_ = 8 * static_cast<std::int64_t>(l.local_dim);
  for (std::size_t i = 0; i < local_blocks; ++i) local_dirty_[i] = 0;
  local_used_ = 0;
  local_active_ = false;
  local_queued_ = 0;
  local_scan_all_ = false;
  if (local_lanes_ != nullptr) {
    static_assert(sizeof(LocalLanes) == kLocalLanesBytes, "the lanes are part of the layout");
    for (int lane = 0; lane < kLanes; ++lane) {
      local_lanes_->rem[lane] = 0;
    }
  }
#if defined(REVISIT_MAP_AVX2)
  local_simd_ = local_blocks != 0 && config.local_simd && __builtin_cpu_supports("avx2") &&
                __builtin_cpu_supports("bmi") && __builtin_cpu_supports("bmi2");
  const std::uint32_t max_lanes =
      config.local_simd_max_lanes == 0 ? 16 : config.local_simd_max_lanes;
  local_simd_lanes_ =
      kernel_lanes(__builtin_cpu_supports("avx512f") != 0, max_lanes, local_spare_bit());
#else
  local_simd_ = false;
  local_simd_lanes_ = 0;
#endif
  voxels_ = voxels;
  clear();
  return Status::kOk;
}

void DynamicMap::clear() {
  if (voxels_ == nullptr) return;
  blocks_used_ = 0;
  index_.clear();
  if (cache_bits_ != 0) {
    const std::uint32_t n = 1u << (3 * cache_bits_);
    for (std::uint32_t i = 0; i < n; ++i) cache_keys_[i] = kNoBlock;
  }
  scan_used_ = 0;
  session_used_ = 0;
  session_ = 0;
  in_session_ = false;
  scan_dropped_ = false;
  counters_ = MapStats{};
}

bool DynamicMap::in_extent(const VoxelKey& k) {
  return k.x >= -kMaxVoxelCoord && k.x <= kMaxVoxelCoord && k.y >= -kMaxVoxelCoord &&
         k.y <= kMaxVoxelCoord && k.z >= -kMaxVoxelCoord && k.z <= kMaxVoxelCoord;
}

std::uint32_t DynamicMap::find_slot(std::uint64_t packed) const { return index_.find(packed); }

std::uint32_t DynamicMap::find_or_allocate_slot(std::uint64_t packed) {
  const std::uint32_t found = index_.find(packed);
  if (found != kNone) return found;
  const std::uint32_t s = blocks_used_;
  if (s == config_.block_capacity || !index_.insert(packed, s)) return kNone;
  ++blocks_used_;
  Voxel* v = voxels_ + std::size_t{s} * kBlockVoxels;
  for (std::uint32_t j = 0; j < kBlockVoxels; ++j) v[j] = kUnknownVoxel;
  slot_keys_[s] = packed;
  slot_scan_entry_[s] = kNone;
  slot_in_session_[s] = 0;
  return s;
}

DynamicMap::ScanBlock* DynamicMap::scan_block_at(std::int32_t bx, std::int32_t by,
                                                 std::int32_t bz) {
  static_assert(sizeof(ScanBlock) == kScanBlockBytes, "scan scratch size is part of the layout");
  const std::uint64_t packed = pack_block(bx, by, bz);
  std::uint32_t slot;
  if (cache_bits_ != 0) {
    const std::uint32_t ci = cache_index(bx, by, bz, cache_bits_);
    if (cache_keys_[ci] == packed) {
      slot = cache_slots_[ci];
    } else {
      slot = find_or_allocate_slot(packed);
      if (slot != kNone) {
        cache_keys_[ci] = packed;
        cache_slots_[ci] = slot;
      }
    }
  } else {
    slot = find_or_allocate_slot(packed);
  }
  if (slot == kNone) {
    scan_dropped_ = true;
    return nullptr;
  }
  std::uint32_t e = slot_scan_entry_[slot];
  if (e == kNone) {
    if (scan_used_ == scan_capacity_) {
      flush_scan();
      ++counters_.scan_flushes;
    }
    e = scan_used_++;
    ScanBlock& sb = scan_blocks_[e];
    sb.slot = slot;
    for (int w = 0; w < 8; ++w) {
      sb.miss[w] = 0;
      sb.hit[w] = 0;
    }
    for (std::uint32_t& n : sb.neighbour) n = kNone;
    slot_scan_entry_[slot] = e;
  }
  return &scan_blocks_[e];
}

void DynamicMap::apply_block(const ScanBlock& sb) { apply_masks(sb.slot, sb.miss, sb.hit); }

void DynamicMap::apply_masks(std::uint32_t slot, const std::uint64_t* miss,
                             const std::uint64_t* hit) {
  Voxel* v = voxels_ + std::size_t{slot} * kBlockVoxels;
  const bool session = in_session_;
  const std::uint32_t stamp = session_;
  if (session && slot_in_session_[slot] == 0) {
    slot_in_session_[slot] = 1;
    session_blocks_[session_used_++] = slot;
  }
  const std::int32_t lo_min = fixed_.min;
  const std::int32_t lo_max = fixed_.max;
  std::uint64_t newly_known = 0;
  auto update = [&](Voxel& x, std::int32_t delta) {
    const bool was_unknown = x.occupancy == kUnknownOccupancy;
    // First update in this session: stamp it and keep the state it started in (the stamp's
    // high bits go into the occupancy word, so test for unknown before).
    if (session && last_session(x) != stamp) set_session(x, stamp, state_of(x));
    const std::int32_t word = x.occupancy;
    std::int32_t lo = word & ~kOccupancyLowMask;
    if (was_unknown) {
      ++newly_known;
      lo = 0;
    }
    lo += delta;
    lo = lo < lo_min ? lo_min : (lo > lo_max ? lo_max : lo);
    x.occupancy = static_cast<std::int16_t>(lo | (word & kOccupancyLowMask));
  };
  for (std::uint32_t w = 0; w < 8; ++w) {
    std::uint64_t hits = hit[w];
    std::uint64_t misses = miss[w] & ~hits;
    Voxel* base = v + w * 64;
    while (hits != 0) {
      update(base[__builtin_ctzll(hits)], fixed_.hit);
      hits &= hits - 1;
    }
    while (misses != 0) {
      update(base[__builtin_ctzll(misses)], fixed_.miss);
      misses &= misses - 1;
    }
  }
  counters_.known_voxels += newly_known;
}

void DynamicMap::flush_scan() {
  if (scan_used_ > counters_.scan_blocks_peak) counters_.scan_blocks_peak = scan_used_;
  for (std::uint32_t e = 0; e < scan_used_; ++e) {
    apply_block(scan_blocks_[e]);
    slot_scan_entry_[scan_blocks_[e].slot] = kNone;
  }
  scan_used_ = 0;
}

namespace {

// The two point layouts insert_scan takes, as named types: a lambda defined in insert_scan would
// put "insert_scan" into the names of integrate_points and its lambdas, and callgrind's
// --toggle-collect='*insert_scan*' would switch counting off inside them if they were not inlined.
// Both are x, y, z floats point after point (Eigen::Vector3f is three floats, unpadded), which
// the SIMD set-ups read eight points at a time from xyz(i).
struct VectorPoints {
  const Eigen::Vector3f* points;
  Eigen::Vector3f operator()(std::size_t i) const { return points[i]; }
  const float* xyz(std::size_t i) const { return points[i].data(); }
};
static_assert(sizeof(Eigen::Vector3f) == 3 * sizeof(float), "points are read as packed floats");
struct PackedPoints {
  const float* data;
  Eigen::Vector3f operator()(std::size_t i) const {
    return Eigen::Vector3f(data[3 * i], data[3 * i + 1], data[3 * i + 2]);
  }
  const float* xyz(std::size_t i) const { return data + 3 * i; }
};

}  // namespace

template <typename PointAt>
Status DynamicMap::integrate_points(const Eigen::Vector3f& origin, PointAt point_at,
                                    std::size_t count, float max_range_m) {
  if (voxels_ == nullptr) return Status::kNotInitialised;
  if (!(max_range_m > 0.0f)) return Status::kInvalidArgument;
  if (!std::isfinite(origin.x()) || !std::isfinite(origin.y()) || !std::isfinite(origin.z())) {
    counters_.rejected_non_finite += count;
    return Status::kInvalidArgument;
  }
  const double a[3] = {static_cast<double>(origin.x()) * inv_res_,
                       static_cast<double>(origin.y()) * inv_res_,
                       static_cast<double>(origin.z()) * inv_res_};
  std::int32_t ka[3];
  if (!scaled_to_key(a[0], ka[0]) || !scaled_to_key(a[1], ka[1]) || !scaled_to_key(a[2], ka[2])) {
    counters_.rejected_out_of_extent += count;
    return Status::kOutOfBounds;
  }
  scan_dropped_ = false;
  origin_entry_ = kNone;
  const bool local = begin_local_scan(a, ka);
  const double reach = local_reach_;
  // An uncut ray is no longer than max range, and a cut one ends max range from the origin; with
  // max range <= local_range_m either end voxel is then at most ceil(local_range_m / res) voxels
  // from the origin's per axis: float rounding of the length, the cut and dx, dy, dz (relative
  // 1e-6 at most) stays far below the grid's 1-voxel margin.
  const bool uncut_fit = local && max_range_m <= config_.local_range_m;
  // A finite length in (0, max range] needs none of the checks below: the point is finite, not the
  // origin, and its ray is not cut.
  const float direct_limit = max_range_m < FLT_MAX ? max_range_m : FLT_MAX;
  std::uint64_t inserted = 0;
  std::uint64_t local_rays = 0;
  // One point by the general path (any point: cut, rejected, outside the grid).
  auto integrate_one = [&](std::size_t i) {
    const Eigen::Vector3f p = point_at(i);
    // Same float arithmetic as OctoMap's computeUpdate, so the cut at max range matches it.
    const float dx = p.x() - origin.x();
    const float dy = p.y() - origin.y();
    const float dz = p.z() - origin.z();
    const float dist = std::sqrt(dx * dx + dy * dy + dz * dz);
    Eigen::Vector3f end = p;
    bool hit = true;
    const bool direct = dist > 0.0f && dist <= direct_limit;
    if (!direct) {
      if (!std::isfinite(p.x()) || !std::isfinite(p.y()) || !std::isfinite(p.z())) {
        ++counters_.rejected_non_finite;
        return;
      }
      if (dx == 0.0f && dy == 0.0f && dz == 0.0f) {
        ++counters_.rejected_zero_length;
        return;
      }
      if (!(dist <= max_range_m)) {
        if (std::isfinite(dist)) {
          end = Eigen::Vector3f(origin.x() + (dx / dist) * max_range_m,
                                origin.y() + (dy / dist) * max_range_m,
                                origin.z() + (dz / dist) * max_range_m);
        } else {
          // The float length overflowed (a point ~1e19 m away): cut along the ray in double, or
          // the direction would be lost and the ray would end in its start voxel.
          const double ddx = static_cast<double>(p.x()) - static_cast<double>(origin.x());
          const double ddy = static_cast<double>(p.y()) - static_cast<double>(origin.y());
          const double ddz = static_cast<double>(p.z()) - static_cast<double>(origin.z());
          const double scale =
              static_cast<double>(max_range_m) / std::sqrt(ddx * ddx + ddy * ddy + ddz * ddz);
          end = Eigen::Vector3f(static_cast<float>(static_cast<double>(origin.x()) + ddx * scale),
                                static_cast<float>(static_cast<double>(origin.y()) + ddy * scale),
                                static_cast<float>(static_cast<double>(origin.z()) + ddz * scale));
        }
        hit = false;
      }
    }
    const double b[3] = {static_cast<double>(end.x()) * inv_res_,
                         static_cast<double>(end.y()) * inv_res_,
                         static_cast<double>(end.z()) * inv_res_};
    std::int32_t kb[3];
    // Inside the grid (which lies inside the extent) floor() needs no range check.
    if ((direct && uncut_fit) ||
        (local && std::fabs(b[0] - a[0]) < reach && std::fabs(b[1] - a[1]) < reach &&
         std::fabs(b[2] - a[2]) < reach)) {
      kb[0] = VoxelRay::floor_i(b[0]);
      kb[1] = VoxelRay::floor_i(b[1]);
      kb[2] = VoxelRay::floor_i(b[2]);
      if (local_simd_) {
        queue_local(a, b, ka, kb, hit);
      } else {
        trace_local(a, b, ka, kb, hit);
      }
      ++local_rays;
      ++inserted;
      return;
    }
    if (!scaled_to_key(b[0], kb[0]) || !scaled_to_key(b[1], kb[1]) || !scaled_to_key(b[2], kb[2])) {
      ++counters_.rejected_out_of_extent;
      return;
    }
    trace_ray(a, b, ka, kb, hit);
    ++inserted;
  };
  std::size_t i = 0;
#if defined(REVISIT_MAP_AVX2)
  if (local_simd_ && uncut_fit) {
    // Eight points at a time, read in place (a scan's last one to seven copied and padded with
    // the origin, which no lane takes): the rays with a direct length or cut at max range are
    // queued by the SIMD set-ups, the others take the general path (the queue's order does not
    // change the kernel's result).
    const float o[3] = {origin.x(), origin.y(), origin.z()};
    float last[24];
    for (; i < count; i += 8) {
      const std::size_t n = count - i < 8 ? count - i : 8;
      const float* xyz = point_at.xyz(i);
      if (n < 8) {
        for (std::size_t l = 0; l < 8; ++l) {
          const Eigen::Vector3f p = l < n ? point_at(i + l) : origin;
          for (int k = 0; k < 3; ++k) last[3 * l + static_cast<std::size_t>(k)] = p[k];
        }
        xyz = last;
      }
      const unsigned valid = (1u << n) - 1u;
      const unsigned queued = local_simd_lanes_ >= 8
                                  ? queue_local8_avx512(o, a, ka, xyz, direct_limit, valid)
                                  : queue_local8_avx2(o, a, ka, xyz, direct_limit, valid);
      // (Counted, not __builtin_popcount: without a popcnt target that is a libgcc call.)
      std::size_t general = 0;
      for (unsigned rest = valid & ~queued; rest != 0; rest &= rest - 1u) {
        integrate_one(i + static_cast<std::size_t>(__builtin_ctz(rest)));
        ++general;
      }
      local_rays += n - general;
      inserted += n - general;
    }
  }
#endif
  for (; i < count; ++i) integrate_one(i);
  if (local) {
    if (local_simd_) trace_local_batch(true);
    flush_local();
  }
  counters_.local_rays += local_rays;
  flush_scan();
  counters_.points_inserted += inserted;
  ++counters_.scans_inserted;
  return scan_dropped_ ? Status::kCapacity : Status::kOk;
}

Status DynamicMap::insert_scan(const Eigen::Vector3f& origin, const Eigen::Vector3f* points,
                               std::size_t count, float max_range_m) {
  if (points == nullptr && count != 0) return Status::kInvalidArgument;
  return integrate_points(origin, VectorPoints{points}, count, max_range_m);
}

Status DynamicMap::insert_scan(const float origin_xyz[3], const float* points_xyz,
                               std::size_t count, float max_range_m) {
  if (origin_xyz == nullptr || (points_xyz == nullptr && count != 0)) {
    return Status::kInvalidArgument;
  }
  const Eigen::Vector3f origin(origin_xyz[0], origin_xyz[1], origin_xyz[2]);
  return integrate_points(origin, PackedPoints{points_xyz}, count, max_range_m);
}

Status DynamicMap::begin_session() {
  if (voxels_ == nullptr) return Status::kNotInitialised;
  if (in_session_) return Status::kWrongState;
  if (session_ >= kMaxSessionNumber) return Status::kCapacity;
  ++session_;
  in_session_ = true;
  return Status::kOk;
}

Status DynamicMap::end_session() {
  if (voxels_ == nullptr) return Status::kNotInitialised;
  if (!in_session_) return Status::kWrongState;
  const std::uint32_t stamp = session_;
  for (std::uint32_t i = 0; i < session_used_; ++i) {
    const std::uint32_t slot = session_blocks_[i];
    Voxel* v = voxels_ + std::size_t{slot} * kBlockVoxels;
    for (std::uint32_t j = 0; j < kBlockVoxels; ++j) {
      if (last_session(v[j]) == stamp)
        update_counters(v[j], session_start_state(v[j]), state_of(v[j]));
    }
    slot_in_session_[slot] = 0;
  }
  session_used_ = 0;
  in_session_ = false;
  ++counters_.sessions_completed;
  return Status::kOk;
}

Status DynamicMap::key_of(const Eigen::Vector3f& point, VoxelKey& key) const {
  VoxelKey k;
  if (!scaled_to_key(static_cast<double>(point.x()) * inv_res_, k.x) ||
      !scaled_to_key(static_cast<double>(point.y()) * inv_res_, k.y) ||
      !scaled_to_key(static_cast<double>(point.z()) * inv_res_, k.z)) {
    return Status::kOutOfBounds;
  }
  key = k;
  return Status::kOk;
}

VoxelKey DynamicMap::key_of(const Eigen::Vector3f& point) const {
  return {static_cast<std::int32_t>(std::floor(static_cast<double>(point.x()) * inv_res_)),
          static_cast<std::int32_t>(std::floor(static_cast<double>(point.y()) * inv_res_)),
          static_cast<std::int32_t>(std::floor(static_cast<double>(point.z()) * inv_res_))};
}

Eigen::Vector3f DynamicMap::center_of(const VoxelKey& key) const {
  const double r = static_cast<double>(config_.resolution_m);
  return {static_cast<float>((static_cast<double>(key.x) + 0.5) * r),
          static_cast<float>((static_cast<double>(key.y) + 0.5) * r),
          static_cast<float>((static_cast<double>(key.z) + 0.5) * r)};
}

const Voxel* DynamicMap::find_voxel(const VoxelKey& key) const {
  if (voxels_ == nullptr || !in_extent(key)) return nullptr;
  const std::uint32_t slot = find_slot(pack_block(key.x >> 3, key.y >> 3, key.z >> 3));
  if (slot == kNone) return nullptr;
  return voxels_ + std::size_t{slot} * kBlockVoxels + local_index(key);
}

VoxelState DynamicMap::state(const VoxelKey& key) const {
  const Voxel* v = find_voxel(key);
  return v == nullptr ? VoxelState::kUnknown : state_of(*v);
}

VoxelState DynamicMap::state_at(const Eigen::Vector3f& point) const {
  VoxelKey k;
  return key_of(point, k) == Status::kOk ? state(k) : VoxelState::kUnknown;
}

VoxelInfo DynamicMap::info(const VoxelKey& key) const {
  VoxelInfo out;
  const Voxel* v = find_voxel(key);
  if (v == nullptr) return out;
  out.raw = *v;
  out.state = state_of(*v);
  if (is_known(*v)) {
    const float lo = static_cast<float>(log_odds(*v)) / kLogOddsScale;
    out.probability = 1.0f - 1.0f / (1.0f + std::exp(lo));
  }
  out.p_fo = map::p_fo(*v);
  out.p_of = map::p_of(*v);
  out.last_seen_session = last_session(*v);
  out.observed_in_current_session = in_session_ && last_session(*v) == session_;
  return out;
}

VoxelInfo DynamicMap::info_at(const Eigen::Vector3f& point) const {
  VoxelKey k;
  return key_of(point, k) == Status::kOk ? info(k) : VoxelInfo{};
}

Status DynamicMap::first_blocking(const Eigen::Vector3f& from, const Eigen::Vector3f& to,
                                  bool unknown_blocks, SegmentHit& hit) const {
  hit = SegmentHit{};
  if (voxels_ == nullptr) return Status::kNotInitialised;
  VoxelKey kf;
  VoxelKey kt;
  if (key_of(from, kf) != Status::kOk || key_of(to, kt) != Status::kOk) {
    return Status::kOutOfBounds;
  }
  const double a[3] = {static_cast<double>(from.x()) * inv_res_,
                       static_cast<double>(from.y()) * inv_res_,
                       static_cast<double>(from.z()) * inv_res_};
  const double b[3] = {static_cast<double>(to.x()) * inv_res_,
                       static_cast<double>(to.y()) * inv_res_,
                       static_cast<double>(to.z()) * inv_res_};
  const std::int32_t ka[3] = {kf.x, kf.y, kf.z};
  const std::int32_t kb[3] = {kt.x, kt.y, kt.z};
  const double length_m = static_cast<double>((to - from).norm());
  VoxelRay ray(a, b, ka, kb);
  // The index is probed once per block, not per voxel.
  VoxelKey block{ka[0] >> 3, ka[1] >> 3, ka[2] >> 3};
  std::uint32_t slot = find_slot(pack_block(block.x, block.y, block.z));
  for (;;) {
    const VoxelKey k{ray.key()[0], ray.key()[1], ray.key()[2]};
    const VoxelKey kblock = block_of(k);
    if (kblock != block) {
      block = kblock;
      slot = find_slot(pack_block(block.x, block.y, block.z));
    }
    const VoxelState s = slot == kNone
                             ? VoxelState::kUnknown
                             : state_of(voxels_[std::size_t{slot} * kBlockVoxels + local_index(k)]);
    if (s == VoxelState::kOccupied || (unknown_blocks && s == VoxelState::kUnknown)) {
      hit.found = true;
      hit.key = k;
      hit.state = s;
      hit.distance_m = static_cast<float>(ray.t_entry() * length_m);
      return Status::kOk;
    }
    if (ray.remaining() == 0) return Status::kOk;
    ray.step();
  }
}

VoxelKey DynamicMap::block_key(std::uint32_t i) const { return unpack_block(slot_keys_[i]); }

Status DynamicMap::restore_block(const VoxelKey& block, const Voxel* voxels) {
  if (voxels_ == nullptr) return Status::kNotInitialised;
  if (in_session_) return Status::kWrongState;
  constexpr std::int32_t kMaxBlock = (1 << 17) - 1;
  if (voxels == nullptr) return Status::kInvalidArgument;
  if (block.x < -kMaxBlock - 1 || block.x > kMaxBlock || block.y < -kMaxBlock - 1 ||
      block.y > kMaxBlock || block.z < -kMaxBlock - 1 || block.z > kMaxBlock) {
    return Status::kOutOfBounds;
  }
  const std::uint32_t slot = find_or_allocate_slot(pack_block(block.x, block.y, block.z));
  if (slot == kNone) return Status::kCapacity;
  Voxel* v = voxels_ + std::size_t{slot} * kBlockVoxels;
  for (std::uint32_t j = 0; j < kBlockVoxels; ++j) {
    if (is_known(v[j])) --counters_.known_voxels;
    v[j] = voxels[j];
    if (is_known(v[j])) ++counters_.known_voxels;
  }
  return Status::kOk;
}

Status DynamicMap::restore_session_counter(std::uint32_t last_session) {
  if (voxels_ == nullptr) return Status::kNotInitialised;
  if (in_session_) return Status::kWrongState;
  if (last_session > kMaxSessionNumber) return Status::kInvalidArgument;
  session_ = last_session;
  return Status::kOk;
}

MapStats DynamicMap::stats() const {
  MapStats s = counters_;
  s.blocks_used = blocks_used_;
  s.block_capacity = config_.block_capacity;
  s.bytes_in_use = std::size_t{blocks_used_} * kBytesPerBlock + fixed_bytes_;
  s.bytes_reserved = bytes_reserved_;
  return s;
}

}  // namespace revisit::map
