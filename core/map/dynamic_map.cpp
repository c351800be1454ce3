#include "core/map/dynamic_map.hpp"

#include <cmath>
#include <cstring>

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

namespace {

constexpr std::uint32_t kNone = BlockIndex::kNone;
constexpr std::uint32_t kMaxSession = 0xFFFFu;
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
  std::uint64_t fixed_bytes = 0;  // index + scan scratch + cache
  std::uint64_t total_bytes = 0;  // everything incl. alignment slack
};

Layout layout_of(const MapConfig& c) {
  Layout l;
  FixedLogOdds f;
  const double res = static_cast<double>(c.resolution_m);
  if (!(c.resolution_m >= kMinResolutionM && c.resolution_m <= kMaxResolutionM) ||
      !std::isfinite(1.0 / res) || to_fixed_log_odds(c.params, f) != Status::kOk ||
      c.block_capacity == 0 || c.block_capacity > kMaxBlockCapacity || c.max_probe == 0 ||
      c.block_cache_bits > kMaxCacheBits) {
    return l;
  }
  const std::uint64_t requested =
      c.hash_capacity != 0 ? c.hash_capacity : std::uint64_t{2} * c.block_capacity;
  if (requested > (1u << 31) || requested < c.block_capacity) return l;
  l.hash_size = BlockIndex::table_size(static_cast<std::uint32_t>(requested));
  l.scan_capacity = c.scan_block_capacity != 0 ? c.scan_block_capacity : c.block_capacity;
  l.cache_size = c.block_cache_bits != 0 ? 1u << (3 * c.block_cache_bits) : 0u;
  l.fixed_bytes = BlockIndex::bytes_for(l.hash_size) +
                  (std::uint64_t{l.scan_capacity} + 1) * DynamicMap::kScanBlockBytes +
                  std::uint64_t{l.cache_size} * (sizeof(std::uint64_t) + sizeof(std::uint32_t));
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
  if (c[0] == kCounterMax || c[1] == kCounterMax || c[2] == kCounterMax || c[3] == kCounterMax) {
    for (std::uint32_t& n : c) n >>= 1;
  }
  v.markov = (v.markov & ~((1u << kShiftStart) - 1u)) | (c[0] << kShiftFree) | (c[1] << kShiftFo) |
             (c[2] << kShiftOcc) | (c[3] << kShiftOf);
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
  if (voxels == nullptr || slot_keys_ == nullptr || slot_scan_entry_ == nullptr ||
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

void DynamicMap::apply_block(const ScanBlock& sb) {
  const std::uint32_t slot = sb.slot;
  Voxel* v = voxels_ + std::size_t{slot} * kBlockVoxels;
  const bool session = in_session_;
  const std::uint16_t stamp = static_cast<std::uint16_t>(session_);
  if (session && slot_in_session_[slot] == 0) {
    slot_in_session_[slot] = 1;
    session_blocks_[session_used_++] = slot;
  }
  const std::int32_t lo_min = fixed_.min;
  const std::int32_t lo_max = fixed_.max;
  std::uint64_t newly_known = 0;
  auto update = [&](Voxel& x, std::int32_t delta) {
    std::int32_t lo = x.log_odds;
    if (lo == kUnknownLogOdds) {
      ++newly_known;
      lo = 0;
    }
    if (session && x.last_session != stamp) {
      x.markov = (x.markov & ~(3u << kShiftStart)) |
                 (static_cast<std::uint32_t>(state_of(x)) << kShiftStart);
      x.last_session = stamp;
    }
    lo += delta;
    lo = lo < lo_min ? lo_min : (lo > lo_max ? lo_max : lo);
    x.log_odds = static_cast<std::int16_t>(lo);
  };
  for (std::uint32_t w = 0; w < 8; ++w) {
    std::uint64_t hits = sb.hit[w];
    std::uint64_t misses = sb.miss[w] & ~hits;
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
  std::uint64_t inserted = 0;
  for (std::size_t i = 0; i < count; ++i) {
    const Eigen::Vector3f p = point_at(i);
    if (!std::isfinite(p.x()) || !std::isfinite(p.y()) || !std::isfinite(p.z())) {
      ++counters_.rejected_non_finite;
      continue;
    }
    // Same float arithmetic as OctoMap's computeUpdate, so the cut at max range matches it.
    const float dx = p.x() - origin.x();
    const float dy = p.y() - origin.y();
    const float dz = p.z() - origin.z();
    if (dx == 0.0f && dy == 0.0f && dz == 0.0f) {
      ++counters_.rejected_zero_length;
      continue;
    }
    const float dist = std::sqrt(dx * dx + dy * dy + dz * dz);
    Eigen::Vector3f end = p;
    bool hit = true;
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
    const double b[3] = {static_cast<double>(end.x()) * inv_res_,
                         static_cast<double>(end.y()) * inv_res_,
                         static_cast<double>(end.z()) * inv_res_};
    std::int32_t kb[3];
    if (!scaled_to_key(b[0], kb[0]) || !scaled_to_key(b[1], kb[1]) || !scaled_to_key(b[2], kb[2])) {
      ++counters_.rejected_out_of_extent;
      continue;
    }
    trace_ray(a, b, ka, kb, hit);
    ++inserted;
  }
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
  if (session_ >= kMaxSession) return Status::kCapacity;
  ++session_;
  in_session_ = true;
  return Status::kOk;
}

Status DynamicMap::end_session() {
  if (voxels_ == nullptr) return Status::kNotInitialised;
  if (!in_session_) return Status::kWrongState;
  const std::uint16_t stamp = static_cast<std::uint16_t>(session_);
  for (std::uint32_t i = 0; i < session_used_; ++i) {
    const std::uint32_t slot = session_blocks_[i];
    Voxel* v = voxels_ + std::size_t{slot} * kBlockVoxels;
    for (std::uint32_t j = 0; j < kBlockVoxels; ++j) {
      if (v[j].last_session == stamp)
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
    const float lo = static_cast<float>(v->log_odds) / kLogOddsScale;
    out.probability = 1.0f - 1.0f / (1.0f + std::exp(lo));
  }
  out.p_fo = map::p_fo(*v);
  out.p_of = map::p_of(*v);
  out.last_seen_session = v->last_session;
  out.observed_in_current_session = in_session_ && v->last_session == session_;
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
  if (last_session > kMaxSession) return Status::kInvalidArgument;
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
