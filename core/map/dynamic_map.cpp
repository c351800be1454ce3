#include "core/map/dynamic_map.hpp"

#include <cfloat>
#include <cmath>
#include <cstring>

#if defined(__x86_64__) && defined(__GNUC__)
#include <immintrin.h>
#define REVISIT_MAP_AVX2 1
#endif

#include "core/map/voxel_ray.hpp"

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

// One ray of the dense grid queued for the SIMD kernel: VoxelRay's state at the origin voxel
// (t of the next crossing, kNever for an axis without steps; t step; steps left) per axis. Its
// hit is marked when it is queued.
struct DynamicMap::LocalRay {
  double t[3];
  double dt[3];
  std::int64_t left[3];
  std::int64_t stride[3];  // change of the miss bitmap's bit index per step: +-1, +-G, +-G^2, 0
  std::int64_t total;      // steps left in all
};

namespace {
constexpr int kLaneCount = 8;  // 64-bit lanes of an AVX-512 register (AVX2 uses the first 4)
}  // namespace

// The SIMD kernel's lanes between batches of one scan (a ray keeps its lane until it is done).
struct DynamicMap::LocalLanes {
  double t[3][kLaneCount];
  double dt[3][kLaneCount];
  std::int64_t left[3][kLaneCount];
  std::int64_t stride[3][kLaneCount];
  std::int64_t bit[kLaneCount];  // the current voxel's bit index in the miss bitmap
  std::int64_t rem[kLaneCount];  // steps left (0: no ray in the lane)
};

namespace {

constexpr std::uint32_t kLocalBatch = 64;
constexpr std::size_t kLocalRayBytes = 13 * 8;  // sizeof(DynamicMap::LocalRay)
constexpr int kLanes = kLaneCount;
constexpr std::size_t kLocalLanesBytes = 14 * kLanes * 8;  // sizeof(DynamicMap::LocalLanes)
constexpr std::uint32_t kNone = BlockIndex::kNone;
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
  if (c.local_simd_max_lanes != 0 && c.local_simd_max_lanes != 4 && c.local_simd_max_lanes != 8) {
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
                  (local_blocks != 0 ? kLocalBatch * kLocalRayBytes + kLocalLanesBytes : 0);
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
  local_masks_ = local_blocks != 0 ? static_cast<std::uint64_t*>(arena.take(
                                         local_blocks * 16 * sizeof(std::uint64_t), kAlign))
                                   : nullptr;
  local_list_ = local_blocks != 0 ? arena.take_array<std::uint32_t>(local_blocks) : nullptr;
  local_dirty_ = local_blocks != 0 ? arena.take_array<std::uint8_t>(local_blocks) : nullptr;
  local_row_ =
      local_blocks != 0 ? arena.take_array<std::uint64_t>(std::size_t{l.local_dim} * 8) : nullptr;
  local_rays_ = local_blocks != 0 ? arena.take_array<LocalRay>(kLocalBatch) : nullptr;
  local_lanes_ = local_blocks != 0
                     ? static_cast<LocalLanes*>(arena.take(sizeof(LocalLanes), kAlign))
                     : nullptr;
  if ((local_blocks != 0 &&
       (local_masks_ == nullptr || local_list_ == nullptr || local_dirty_ == nullptr ||
        local_row_ == nullptr || local_rays_ == nullptr || local_lanes_ == nullptr)) ||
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
  local_simd_lanes_ = config.local_simd_max_lanes != 4 && __builtin_cpu_supports("avx512f") ? 8 : 4;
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

namespace {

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

}  // namespace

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
  constexpr std::int32_t sz = PZ ? 1 : -1;
  std::uint32_t left_x, left_y, left_z;
  double tx, ty, tz, dtx, dty, dtz;
  local_axis<PX>(a[0], b[0], ka[0], kb[0], local_up_[0], local_down_[0], left_x, tx, dtx);
  local_axis<PY>(a[1], b[1], ka[1], kb[1], local_up_[1], local_down_[1], left_y, ty, dty);
  local_axis<PZ>(a[2], b[2], ka[2], kb[2], local_up_[2], local_down_[2], left_z, tz, dtz);
  std::uint32_t cx, rx, cy, ry, cz, rz;
  bool xx, xy, xz;
  start_run(left_x, PX ? local_to_pos_[0] : local_to_neg_[0], cx, rx, xx);
  start_run(left_y, PY ? local_to_pos_[1] : local_to_neg_[1], cy, ry, xy);
  start_run(left_z, PZ ? local_to_pos_[2] : local_to_neg_[2], cz, rz, xz);
  constexpr unsigned rot_x = PX ? 1u : 63u;
  constexpr unsigned rot_y = PY ? 8u : 56u;
  int active = (left_x != 0) + (left_y != 0) + (left_z != 0);

  const std::int32_t dim = static_cast<std::int32_t>(local_dim_);
  const std::int32_t step_x = PX ? 1 : -1;
  const std::int32_t step_y = PY ? dim : -dim;
  const std::int32_t step_z = PZ ? dim * dim : -(dim * dim);
  std::uint64_t* const masks = local_masks_;
  std::uint8_t* const dirty = local_dirty_;
  std::uint32_t* const list = local_list_;
  std::uint32_t used = local_used_;
  std::uint32_t gi = local_origin_;
  if (dirty[gi] == 0) {
    dirty[gi] = 1;
    list[used++] = gi;
  }
  std::uint64_t* base = masks + std::size_t{gi} * 8;
  std::uint64_t* w = base + local_lz_;
  std::uint64_t m = local_m0_;
  std::uint64_t acc = 0;

  auto switch_block = [&](std::int32_t step) {
    *w |= acc;
    acc = 0;
    const std::ptrdiff_t wi = w - base;
    gi = static_cast<std::uint32_t>(static_cast<std::int32_t>(gi) + step);
    base = masks + std::size_t{gi} * 8;
    w = base + wi;
    if (dirty[gi] == 0) {
      dirty[gi] = 1;
      list[used++] = gi;
    }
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
            m = rotl(m, PX ? 56u : 8u);
            start_run(rx, 8, cx, rx, xx);
            switch_block(step_x);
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
            start_run(ry, 8, cy, ry, xy);
            switch_block(step_y);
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
            w = base + (sz > 0 ? 0 : 7);
            switch_block(step_z);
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
  if (hit_end) w[local_hit_words_] |= m;
  local_used_ = used;
}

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

void DynamicMap::queue_local(const double a[3], const double b[3], const std::int32_t ka[3],
                             const std::int32_t kb[3], bool hit_end) {
  static_assert(sizeof(LocalRay) == kLocalRayBytes, "queued rays are part of the layout");
  LocalRay& r = local_rays_[local_queued_];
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
  commit_local_ray(kb, hit_end);
}

// The ray just written at the queue's end (end voxel kb) joins the queue: the scan's box grows
// to its end voxel, its hit is marked, and a full queue is traced.
inline void DynamicMap::commit_local_ray(const std::int32_t kb[3], bool hit_end) {
  for (int i = 0; i < 3; ++i) {
    local_box_lo_[i] = kb[i] < local_box_lo_[i] ? kb[i] : local_box_lo_[i];
    local_box_hi_[i] = kb[i] > local_box_hi_[i] ? kb[i] : local_box_hi_[i];
  }
  if (hit_end) {
    mark_local_hit(kb[0] - 8 * static_cast<std::int64_t>(local_lo_[0]),
                   kb[1] - 8 * static_cast<std::int64_t>(local_lo_[1]),
                   kb[2] - 8 * static_cast<std::int64_t>(local_lo_[2]));
  }
  if (++local_queued_ == kLocalBatch) trace_local_batch(false);
}

#if defined(REVISIT_MAP_AVX2)
// queue_local for four points whose rays are not cut and fit the grid (length in (0, limit]): the
// same float length and the same double expressions per lane, so the same queued rays. Returns
// the lanes queued; the others are left to the general path.
__attribute__((target("avx2"))) unsigned DynamicMap::queue_local4(const float o[3],
                                                                  const double a[3],
                                                                  const std::int32_t ka[3],
                                                                  const float* px, const float* py,
                                                                  const float* pz, float limit) {
  const __m128 dx = _mm_sub_ps(_mm_load_ps(px), _mm_set1_ps(o[0]));
  const __m128 dy = _mm_sub_ps(_mm_load_ps(py), _mm_set1_ps(o[1]));
  const __m128 dz = _mm_sub_ps(_mm_load_ps(pz), _mm_set1_ps(o[2]));
  const __m128 dist = _mm_sqrt_ps(
      _mm_add_ps(_mm_add_ps(_mm_mul_ps(dx, dx), _mm_mul_ps(dy, dy)), _mm_mul_ps(dz, dz)));
  const __m128 direct = _mm_and_ps(_mm_cmp_ps(dist, _mm_setzero_ps(), _CMP_GT_OQ),
                                   _mm_cmp_ps(dist, _mm_set1_ps(limit), _CMP_LE_OQ));
  const unsigned lanes = static_cast<unsigned>(_mm_movemask_ps(direct));
  if (lanes == 0) return 0;
  const float* const p[3] = {px, py, pz};
  const std::int64_t g = local_edge_;
  const std::int64_t unit[3] = {1, g, g * g};
  alignas(32) double t[3][4], dt[3][4];
  alignas(32) std::int64_t left[3][4], stride[3][4];
  alignas(16) std::int32_t kb[3][4];
  const __m256d never = _mm256_set1_pd(VoxelRay::kNever);
  const __m256d neg_zero = _mm256_set1_pd(-0.0);
  for (int i = 0; i < 3; ++i) {
    const __m256d b = _mm256_mul_pd(_mm256_cvtps_pd(_mm_load_ps(p[i])), _mm256_set1_pd(inv_res_));
    const __m128i k = _mm256_cvttpd_epi32(_mm256_floor_pd(b));
    _mm_store_si128(reinterpret_cast<__m128i*>(kb[i]), k);
    const __m256i diff = _mm256_sub_epi64(_mm256_cvtepi32_epi64(k), _mm256_set1_epi64x(ka[i]));
    const __m256i pos = _mm256_cmpgt_epi64(diff, _mm256_setzero_si256());
    const __m256i neg = _mm256_cmpgt_epi64(_mm256_setzero_si256(), diff);
    const __m256d posd = _mm256_castsi256_pd(pos);
    const __m256d negd = _mm256_castsi256_pd(neg);
    // |kb - ka|, and the stride with the step's sign.
    const __m256i absdiff = _mm256_sub_epi64(_mm256_xor_si256(diff, neg), neg);
    _mm256_store_si256(reinterpret_cast<__m256i*>(left[i]), absdiff);
    const __m256i u = _mm256_set1_epi64x(unit[i]);
    _mm256_store_si256(
        reinterpret_cast<__m256i*>(stride[i]),
        _mm256_or_si256(_mm256_and_si256(pos, u),
                        _mm256_and_si256(neg, _mm256_sub_epi64(_mm256_setzero_si256(), u))));
    // VoxelRay::init: going up dt = 1 / d, t = (ka + 1 - a) / d; going down dt = -1 / d,
    // t = (a - ka) / -d (a negation of the quotient: IEEE division is sign-symmetric).
    const __m256d d = _mm256_sub_pd(b, _mm256_set1_pd(a[i]));
    const __m256d inv = _mm256_div_pd(_mm256_set1_pd(1.0), d);
    const __m256d up = _mm256_div_pd(_mm256_set1_pd(local_up_[i]), d);
    const __m256d down = _mm256_xor_pd(_mm256_div_pd(_mm256_set1_pd(local_down_[i]), d), neg_zero);
    const __m256d dt_i =
        _mm256_or_pd(_mm256_and_pd(posd, inv), _mm256_and_pd(negd, _mm256_xor_pd(inv, neg_zero)));
    _mm256_store_pd(dt[i], dt_i);
    _mm256_store_pd(t[i], _mm256_blendv_pd(_mm256_blendv_pd(never, down, negd), up, posd));
  }
  for (unsigned rest = lanes; rest != 0; rest &= rest - 1u) {
    const int l = __builtin_ctz(rest);
    LocalRay& r = local_rays_[local_queued_];
    for (int i = 0; i < 3; ++i) {
      r.t[i] = t[i][l];
      r.dt[i] = dt[i][l];
      r.left[i] = left[i][l];
      r.stride[i] = stride[i][l];
    }
    r.total = left[0][l] + left[1][l] + left[2][l];
    const std::int32_t end[3] = {kb[0][l], kb[1][l], kb[2][l]};
    commit_local_ray(end, true);
  }
  return lanes;
}
#endif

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

std::int64_t DynamicMap::local_origin_bit() const {
  const std::int64_t g = local_edge_;
  return static_cast<std::int64_t>(local_origin_voxel_[0]) +
         g * (static_cast<std::int64_t>(local_origin_voxel_[1]) +
              g * static_cast<std::int64_t>(local_origin_voxel_[2]));
}

#if defined(REVISIT_MAP_AVX2)
// Empties the queue for a kernel: returns how many rays it holds (the flush then reads the
// kernel's bitmap).
std::uint32_t DynamicMap::take_queue() {
  const std::uint32_t n = local_queued_;
  local_queued_ = 0;
  local_scan_all_ = true;
  return n;
}

// The next of the first n queued rays from *next on that has a step (the others only had their
// hit, marked already), or nullptr.
const DynamicMap::LocalRay* DynamicMap::next_ray_with_steps(std::uint32_t* next,
                                                            std::uint32_t n) const {
  while (*next < n && local_rays_[*next].total == 0) ++*next;
  return *next < n ? &local_rays_[(*next)++] : nullptr;
}

// The scan's last rays: finish them one by one.
void DynamicMap::finish_lanes(int lanes) {
  LocalLanes& L = *local_lanes_;
  for (int l = 0; l < lanes; ++l) {
    if (L.rem[l] == 0) continue;
    LocalRay r;
    for (int i = 0; i < 3; ++i) {
      r.t[i] = L.t[i][l];
      r.dt[i] = L.dt[i][l];
      r.left[i] = L.left[i][l];
      r.stride[i] = L.stride[i][l];
    }
    r.total = L.rem[l];
    trace_local_resume(r, L.bit[l]);
    L.rem[l] = 0;
  }
}

void DynamicMap::trace_local_batch(bool finish) {
  if (local_simd_lanes_ == 8) {
    trace_local_batch8(finish);
  } else {
    trace_local_batch4(finish);
  }
}

// Four rays at a time, one per 64-bit lane, with VoxelRay's choice made branch-free: x where
// tx < ty and tx < tz, else y where ty < tz, else z (the same comparisons, so ties go the same
// way); the chosen t gets + dt (the others + 0.0, exact), and on an axis's last step + kNever
// instead, which leaves exactly kNever as VoxelRay's exhausted axis. The branch-free choice is
// what pays: the scalar loop's time is in mispredicted axis choices. Steps left are counted down
// in a register, and a lane whose ray ends takes the next queued ray in place (a broadcast
// blended into that lane), so the other lanes run on without a store and reload. Lanes keep
// their rays across batches; `finish` (end of the scan) completes the last ones one by one.
__attribute__((target("avx2,bmi,bmi2"))) void DynamicMap::trace_local_batch4(bool finish) {
  constexpr int kWidth = 4;
  const std::uint32_t n = take_queue();
  const long long origin_bit = local_origin_bit();
  LocalLanes& L = *local_lanes_;
  std::uint32_t next = 0;
  const __m256d never = _mm256_set1_pd(VoxelRay::kNever);
  const __m256i one = _mm256_set1_epi64x(1);
  const __m256i zero = _mm256_setzero_si256();
  const __m256i low6 = _mm256_set1_epi64x(63);
  std::uint64_t* const lin = local_masks_;
  __m256d tx = _mm256_load_pd(L.t[0]);
  __m256d ty = _mm256_load_pd(L.t[1]);
  __m256d tz = _mm256_load_pd(L.t[2]);
  __m256d dx = _mm256_load_pd(L.dt[0]);
  __m256d dy = _mm256_load_pd(L.dt[1]);
  __m256d dz = _mm256_load_pd(L.dt[2]);
  __m256i lx = _mm256_load_si256(reinterpret_cast<const __m256i*>(L.left[0]));
  __m256i ly = _mm256_load_si256(reinterpret_cast<const __m256i*>(L.left[1]));
  __m256i lz = _mm256_load_si256(reinterpret_cast<const __m256i*>(L.left[2]));
  __m256i sx = _mm256_load_si256(reinterpret_cast<const __m256i*>(L.stride[0]));
  __m256i sy = _mm256_load_si256(reinterpret_cast<const __m256i*>(L.stride[1]));
  __m256i sz = _mm256_load_si256(reinterpret_cast<const __m256i*>(L.stride[2]));
  __m256i bit = _mm256_load_si256(reinterpret_cast<const __m256i*>(L.bit));
  __m256i rem = _mm256_load_si256(reinterpret_cast<const __m256i*>(L.rem));
  unsigned idle =
      static_cast<unsigned>(_mm256_movemask_pd(_mm256_castsi256_pd(_mm256_cmpeq_epi64(rem, zero))));
  for (;;) {
    // Idle lanes (steps left 0) take the next queued rays with steps; the walk runs while every
    // lane has one.
    while (idle != 0) {
      const LocalRay* const ray = next_ray_with_steps(&next, n);
      if (ray == nullptr) break;
      const LocalRay& r = *ray;
      const int l = __builtin_ctz(idle);
      const __m256i lane = _mm256_cmpeq_epi64(_mm256_set_epi64x(3, 2, 1, 0), _mm256_set1_epi64x(l));
      const __m256d laned = _mm256_castsi256_pd(lane);
      tx = _mm256_blendv_pd(tx, _mm256_broadcast_sd(&r.t[0]), laned);
      ty = _mm256_blendv_pd(ty, _mm256_broadcast_sd(&r.t[1]), laned);
      tz = _mm256_blendv_pd(tz, _mm256_broadcast_sd(&r.t[2]), laned);
      dx = _mm256_blendv_pd(dx, _mm256_broadcast_sd(&r.dt[0]), laned);
      dy = _mm256_blendv_pd(dy, _mm256_broadcast_sd(&r.dt[1]), laned);
      dz = _mm256_blendv_pd(dz, _mm256_broadcast_sd(&r.dt[2]), laned);
      lx = _mm256_blendv_epi8(lx, _mm256_set1_epi64x(r.left[0]), lane);
      ly = _mm256_blendv_epi8(ly, _mm256_set1_epi64x(r.left[1]), lane);
      lz = _mm256_blendv_epi8(lz, _mm256_set1_epi64x(r.left[2]), lane);
      sx = _mm256_blendv_epi8(sx, _mm256_set1_epi64x(r.stride[0]), lane);
      sy = _mm256_blendv_epi8(sy, _mm256_set1_epi64x(r.stride[1]), lane);
      sz = _mm256_blendv_epi8(sz, _mm256_set1_epi64x(r.stride[2]), lane);
      bit = _mm256_blendv_epi8(bit, _mm256_set1_epi64x(origin_bit), lane);
      rem = _mm256_blendv_epi8(rem, _mm256_set1_epi64x(r.total), lane);
      idle &= idle - 1u;
    }
    if (idle != 0) break;  // the queue is empty
    do {
      // Mark the current voxels: word bit / 64, bit bit % 64 of the linear miss bitmap.
      alignas(32) std::int64_t word[kWidth];
      alignas(32) std::uint64_t mask[kWidth];
      _mm256_store_si256(reinterpret_cast<__m256i*>(word), _mm256_srli_epi64(bit, 6));
      _mm256_store_si256(reinterpret_cast<__m256i*>(mask),
                         _mm256_sllv_epi64(one, _mm256_and_si256(bit, low6)));
      for (int l = 0; l < kWidth; ++l) {
        lin[word[l]] |= mask[l];
      }
      const __m256d c1 = _mm256_cmp_pd(tx, ty, _CMP_LT_OQ);
      const __m256d c2 = _mm256_cmp_pd(tx, tz, _CMP_LT_OQ);
      const __m256d c3 = _mm256_cmp_pd(ty, tz, _CMP_LT_OQ);
      const __m256d mx = _mm256_and_pd(c1, c2);
      const __m256d my = _mm256_andnot_pd(mx, c3);
      const __m256d mz =
          _mm256_xor_pd(_mm256_or_pd(mx, c3), _mm256_castsi256_pd(_mm256_set1_epi64x(-1)));
      const __m256i ix = _mm256_castpd_si256(mx);
      const __m256i iy = _mm256_castpd_si256(my);
      const __m256i iz = _mm256_castpd_si256(mz);
      // One axis is chosen per lane, so the three masked strides add up to that axis's stride.
      bit = _mm256_add_epi64(
          bit, _mm256_or_si256(_mm256_or_si256(_mm256_and_si256(ix, sx), _mm256_and_si256(iy, sy)),
                               _mm256_and_si256(iz, sz)));
      // The axis's last step (left == 1) adds kNever: t + 1e300 rounds to exactly 1e300.
      const __m256d ddx =
          _mm256_blendv_pd(dx, never, _mm256_castsi256_pd(_mm256_cmpeq_epi64(lx, one)));
      const __m256d ddy =
          _mm256_blendv_pd(dy, never, _mm256_castsi256_pd(_mm256_cmpeq_epi64(ly, one)));
      const __m256d ddz =
          _mm256_blendv_pd(dz, never, _mm256_castsi256_pd(_mm256_cmpeq_epi64(lz, one)));
      lx = _mm256_add_epi64(lx, ix);  // the mask is -1 where chosen
      ly = _mm256_add_epi64(ly, iy);
      lz = _mm256_add_epi64(lz, iz);
      tx = _mm256_add_pd(tx, _mm256_and_pd(mx, ddx));
      ty = _mm256_add_pd(ty, _mm256_and_pd(my, ddy));
      tz = _mm256_add_pd(tz, _mm256_and_pd(mz, ddz));
      rem = _mm256_sub_epi64(rem, one);
      idle = static_cast<unsigned>(
          _mm256_movemask_pd(_mm256_castsi256_pd(_mm256_cmpeq_epi64(rem, zero))));
    } while (idle == 0);
  }
  _mm256_store_pd(L.t[0], tx);
  _mm256_store_pd(L.t[1], ty);
  _mm256_store_pd(L.t[2], tz);
  _mm256_store_pd(L.dt[0], dx);
  _mm256_store_pd(L.dt[1], dy);
  _mm256_store_pd(L.dt[2], dz);
  _mm256_store_si256(reinterpret_cast<__m256i*>(L.left[0]), lx);
  _mm256_store_si256(reinterpret_cast<__m256i*>(L.left[1]), ly);
  _mm256_store_si256(reinterpret_cast<__m256i*>(L.left[2]), lz);
  _mm256_store_si256(reinterpret_cast<__m256i*>(L.stride[0]), sx);
  _mm256_store_si256(reinterpret_cast<__m256i*>(L.stride[1]), sy);
  _mm256_store_si256(reinterpret_cast<__m256i*>(L.stride[2]), sz);
  _mm256_store_si256(reinterpret_cast<__m256i*>(L.bit), bit);
  _mm256_store_si256(reinterpret_cast<__m256i*>(L.rem), rem);
  if (finish) finish_lanes(kWidth);
}

#if defined(__GNUC__) && !defined(__clang__)
// GCC 12's AVX-512 headers trip its own maybe-uninitialized check (_mm512_undefined_* inside
// the set1 intrinsics); the kernel initialises everything it reads.
#pragma GCC diagnostic push
#pragma GCC diagnostic ignored "-Wmaybe-uninitialized"
#endif
// The same kernel on eight lanes with AVX-512: comparisons give lane masks, and the chosen axis's
// t, steps left and bit index are updated under them (the same double operations per lane). The
// lanes' steps left are counted down in a register too, and a lane whose ray ends takes the next
// queued ray in place (masked broadcasts), so the other seven run on without a store and reload.
__attribute__((target("avx512f,bmi,bmi2"))) void DynamicMap::trace_local_batch8(bool finish) {
  constexpr int kWidth = 8;
  const std::uint32_t n = take_queue();
  const long long origin_bit = local_origin_bit();
  LocalLanes& L = *local_lanes_;
  std::uint32_t next = 0;
  const __m512d never = _mm512_set1_pd(VoxelRay::kNever);
  const __m512i one = _mm512_set1_epi64(1);
  const __m512i zero = _mm512_setzero_si512();
  const __m512i low6 = _mm512_set1_epi64(63);
  std::uint64_t* const lin = local_masks_;
  __m512d tx = _mm512_load_pd(L.t[0]);
  __m512d ty = _mm512_load_pd(L.t[1]);
  __m512d tz = _mm512_load_pd(L.t[2]);
  __m512d dx = _mm512_load_pd(L.dt[0]);
  __m512d dy = _mm512_load_pd(L.dt[1]);
  __m512d dz = _mm512_load_pd(L.dt[2]);
  __m512i lx = _mm512_load_si512(L.left[0]);
  __m512i ly = _mm512_load_si512(L.left[1]);
  __m512i lz = _mm512_load_si512(L.left[2]);
  __m512i sx = _mm512_load_si512(L.stride[0]);
  __m512i sy = _mm512_load_si512(L.stride[1]);
  __m512i sz = _mm512_load_si512(L.stride[2]);
  __m512i bit = _mm512_load_si512(L.bit);
  __m512i rem = _mm512_load_si512(L.rem);
  // Lanes without a ray (steps left 0) take the next queued rays with steps; the walk runs while
  // every lane has one. (A loop, not a lambda: a lambda would not get this function's target.)
  unsigned idle = _mm512_cmpeq_epi64_mask(rem, zero);
  for (;;) {
    while (idle != 0) {
      const LocalRay* const ray = next_ray_with_steps(&next, n);
      if (ray == nullptr) break;
      const LocalRay& r = *ray;
      const __mmask8 k = static_cast<__mmask8>(idle & (0u - idle));
      tx = _mm512_mask_broadcastsd_pd(tx, k, _mm_load_sd(&r.t[0]));
      ty = _mm512_mask_broadcastsd_pd(ty, k, _mm_load_sd(&r.t[1]));
      tz = _mm512_mask_broadcastsd_pd(tz, k, _mm_load_sd(&r.t[2]));
      dx = _mm512_mask_broadcastsd_pd(dx, k, _mm_load_sd(&r.dt[0]));
      dy = _mm512_mask_broadcastsd_pd(dy, k, _mm_load_sd(&r.dt[1]));
      dz = _mm512_mask_broadcastsd_pd(dz, k, _mm_load_sd(&r.dt[2]));
      lx = _mm512_mask_set1_epi64(lx, k, r.left[0]);
      ly = _mm512_mask_set1_epi64(ly, k, r.left[1]);
      lz = _mm512_mask_set1_epi64(lz, k, r.left[2]);
      sx = _mm512_mask_set1_epi64(sx, k, r.stride[0]);
      sy = _mm512_mask_set1_epi64(sy, k, r.stride[1]);
      sz = _mm512_mask_set1_epi64(sz, k, r.stride[2]);
      bit = _mm512_mask_set1_epi64(bit, k, origin_bit);
      rem = _mm512_mask_set1_epi64(rem, k, r.total);
      idle &= idle - 1u;
    }
    if (idle != 0) break;  // the queue is empty
    do {
      alignas(64) std::int64_t word[kWidth];
      alignas(64) std::uint64_t mask[kWidth];
      _mm512_store_si512(word, _mm512_srli_epi64(bit, 6));
      _mm512_store_si512(mask, _mm512_sllv_epi64(one, _mm512_and_si512(bit, low6)));
      for (int l = 0; l < kWidth; ++l) {
        lin[word[l]] |= mask[l];
      }
      const __mmask8 c1 = _mm512_cmp_pd_mask(tx, ty, _CMP_LT_OQ);
      const __mmask8 c2 = _mm512_cmp_pd_mask(tx, tz, _CMP_LT_OQ);
      const __mmask8 c3 = _mm512_cmp_pd_mask(ty, tz, _CMP_LT_OQ);
      const __mmask8 mx = static_cast<__mmask8>(c1 & c2);
      const __mmask8 my = static_cast<__mmask8>(~mx & c3);
      const __mmask8 mz = static_cast<__mmask8>(~(mx | c3));
      const __m512i stride = _mm512_mask_blend_epi64(mx, _mm512_mask_blend_epi64(my, sz, sy), sx);
      bit = _mm512_add_epi64(bit, stride);
      const __m512d ddx = _mm512_mask_mov_pd(dx, _mm512_cmpeq_epi64_mask(lx, one), never);
      const __m512d ddy = _mm512_mask_mov_pd(dy, _mm512_cmpeq_epi64_mask(ly, one), never);
      const __m512d ddz = _mm512_mask_mov_pd(dz, _mm512_cmpeq_epi64_mask(lz, one), never);
      lx = _mm512_mask_sub_epi64(lx, mx, lx, one);
      ly = _mm512_mask_sub_epi64(ly, my, ly, one);
      lz = _mm512_mask_sub_epi64(lz, mz, lz, one);
      tx = _mm512_mask_add_pd(tx, mx, tx, ddx);
      ty = _mm512_mask_add_pd(ty, my, ty, ddy);
      tz = _mm512_mask_add_pd(tz, mz, tz, ddz);
      rem = _mm512_sub_epi64(rem, one);
      idle = _mm512_cmpeq_epi64_mask(rem, zero);
    } while (idle == 0);
  }
  _mm512_store_pd(L.t[0], tx);
  _mm512_store_pd(L.t[1], ty);
  _mm512_store_pd(L.t[2], tz);
  _mm512_store_pd(L.dt[0], dx);
  _mm512_store_pd(L.dt[1], dy);
  _mm512_store_pd(L.dt[2], dz);
  _mm512_store_si512(L.left[0], lx);
  _mm512_store_si512(L.left[1], ly);
  _mm512_store_si512(L.left[2], lz);
  _mm512_store_si512(L.stride[0], sx);
  _mm512_store_si512(L.stride[1], sy);
  _mm512_store_si512(L.stride[2], sz);
  _mm512_store_si512(L.bit, bit);
  _mm512_store_si512(L.rem, rem);
  if (finish) finish_lanes(kWidth);
}
#if defined(__GNUC__) && !defined(__clang__)
#pragma GCC diagnostic pop
#endif
#else
void DynamicMap::trace_local_batch(bool /*finish*/) {
  const std::uint32_t n = local_queued_;
  local_queued_ = 0;
  local_scan_all_ = true;
  for (std::uint32_t i = 0; i < n; ++i) trace_local_resume(local_rays_[i], local_origin_bit());
}
#endif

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
  // An uncut ray is no longer than max range; with max range <= local_range_m its end voxel is
  // then at most ceil(local_range_m / res) voxels from the origin's per axis: float rounding of
  // the length and of dx, dy, dz (relative 1e-6 at most) stays far below the grid's 1-voxel margin.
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
    // Four points at a time: the rays with a direct length are queued by the SIMD set-up, the
    // others take the general path (the queue's order does not change the kernel's result).
    const float o[3] = {origin.x(), origin.y(), origin.z()};
    alignas(16) float px[4], py[4], pz[4];
    for (; i + 4 <= count; i += 4) {
      for (int l = 0; l < 4; ++l) {
        const Eigen::Vector3f p = point_at(i + static_cast<std::size_t>(l));
        px[l] = p.x();
        py[l] = p.y();
        pz[l] = p.z();
      }
      const unsigned queued = queue_local4(o, a, ka, px, py, pz, direct_limit);
      for (unsigned l = 0; l < 4; ++l) {
        if (((queued >> l) & 1u) != 0) {
          ++local_rays;
          ++inserted;
        } else {
          integrate_one(i + l);
        }
      }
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
  return integrate_points(
      origin, [points](std::size_t i) { return points[i]; }, count, max_range_m);
}

Status DynamicMap::insert_scan(const float origin_xyz[3], const float* points_xyz,
                               std::size_t count, float max_range_m) {
  if (origin_xyz == nullptr || (points_xyz == nullptr && count != 0)) {
    return Status::kInvalidArgument;
  }
  const Eigen::Vector3f origin(origin_xyz[0], origin_xyz[1], origin_xyz[2]);
  return integrate_points(
      origin,
      [points_xyz](std::size_t i) {
        return Eigen::Vector3f(points_xyz[3 * i], points_xyz[3 * i + 1], points_xyz[3 * i + 2]);
      },
      count, max_range_m);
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
