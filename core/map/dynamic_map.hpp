#pragma once
#include <Eigen/Core>
#include <cstddef>
#include <cstdint>

#include "core/common/memory_arena.hpp"
#include "core/common/status.hpp"
#include "core/map/block_index.hpp"
#include "core/map/map_types.hpp"
#include "core/map/occupancy_params.hpp"
#include "core/map/voxel.hpp"
#include "core/map/voxel_ray.hpp"

namespace revisit::map {

constexpr std::int32_t kBlockDim = 8;        // voxels per block edge
constexpr std::uint32_t kBlockVoxels = 512;  // 8 x 8 x 8
// Voxel (x, y, z) of a block is at index (x & 7) + 8 * (y & 7) + 64 * (z & 7).
constexpr std::uint32_t local_index(const VoxelKey& k) {
  return static_cast<std::uint32_t>((k.x & 7) | ((k.y & 7) << 3) | ((k.z & 7) << 6));
}
// Block coordinates of a voxel (floor division by 8), and the first voxel of a block.
constexpr VoxelKey block_of(const VoxelKey& k) { return {k.x >> 3, k.y >> 3, k.z >> 3}; }
constexpr VoxelKey block_origin(const VoxelKey& b) { return {b.x * 8, b.y * 8, b.z * 8}; }

// Capacities and model of one map; fixed for the map's lifetime.
struct MapConfig {
  float resolution_m = 0.1f;  // voxel edge, 1e-4 .. 1e3 m
  OccupancyParams params = OccupancyParams::default_preset();
  std::uint32_t block_capacity = 4096;  // blocks of 512 voxels (3 KiB each) in the pool
  // Slots of the block index (open addressing); rounded up to a power of two.
  // 0 = 2 x block_capacity. Must be >= block_capacity.
  std::uint32_t hash_capacity = 0;
  // Longest probe sequence of the index; an insert that finds no free slot within it is
  // treated as a full pool (kCapacity). Bounds every lookup.
  std::uint32_t max_probe = 64;
  // Blocks one insert_scan may touch before its pending updates are applied early
  // (a "flush", counted in MapStats; only then can a voxel get two updates in one scan).
  // 0 = block_capacity. Costs 160 bytes per block.
  std::uint32_t scan_block_capacity = 0;
  // Direct-mapped cache of block lookups: 2^(3 * block_cache_bits) entries of 12 bytes.
  // 0 disables it (every block change then probes the index).
  std::uint32_t block_cache_bits = 4;
  // Range of the dense per-scan grid, metres; 0 = no grid. With it, each ray whose end lies within
  // ceil(local_range_m / res) + 1 voxels of the scan origin on every axis is marked in dense miss
  // and hit bit masks of the blocks around the origin (no block lookups while tracing), and each
  // touched block is applied once when the scan ends; other rays take the hashed scratch path.
  // Same map either way. Costs 133 bytes per block of the cube of (2 * ceil(h / 8) + 1)^3 blocks,
  // h = ceil(local_range_m / res) + 1 (W1 at 0.1 m, 6 m: 17^3 blocks, 653 KB).
  float local_range_m = 0.0f;
  // Trace the grid's rays several at a time with SIMD when the CPU has it (x86-64, GCC/Clang):
  // sixteen with AVX-512 (two register sets of eight; eight where the grid has over 127 blocks
  // per edge), else four with AVX2; the same double operations per lane, so the same map.
  // false = always the scalar loop.
  bool local_simd = true;
  // At most this many lanes (4, 8 or 16; 0 = as many as the CPU has). 8 or 16 on a CPU without
  // AVX-512 gives 4; simd_lanes() says what init chose.
  std::uint32_t local_simd_max_lanes = 0;
};

// Counters of a map. "Rejected" points are skipped entirely (no voxel touched).
struct MapStats {
  std::uint32_t blocks_used = 0;
  std::uint32_t block_capacity = 0;
  std::uint64_t known_voxels = 0;
  // Memory the map occupies of its buffer: used blocks (voxels + per-block bookkeeping) plus
  // the fixed index, scan scratch, session list and cache. bytes_reserved = required_bytes().
  std::size_t bytes_in_use = 0;
  std::size_t bytes_reserved = 0;
  std::uint64_t dropped_updates = 0;      // voxel updates lost because the pool or index was full
  std::uint64_t rejected_non_finite = 0;  // NaN/inf point, or every point of a non-finite origin
  std::uint64_t rejected_out_of_extent = 0;  // an endpoint or the origin beyond |key| < 2^20
  std::uint64_t rejected_zero_length = 0;    // point == origin
  std::uint64_t points_inserted = 0;         // points that updated the map
  std::uint64_t scans_inserted = 0;          // insert_scan calls that returned kOk or kCapacity
  std::uint64_t scan_flushes = 0;            // see MapConfig::scan_block_capacity
  std::uint32_t scan_blocks_peak = 0;        // most blocks one scan touched (to size the scratch)
  std::uint64_t local_rays = 0;              // rays traced in the dense grid (local_range_m)
  std::uint32_t sessions_completed = 0;
};

// Everything known about one voxel, decoded.
struct VoxelInfo {
  VoxelState state = VoxelState::kUnknown;
  float probability = 0.5f;                  // clamped occupancy probability; 0.5 when unknown
  float p_fo = 0.5f;                         // P(free -> occupied between sessions)
  float p_of = 0.5f;                         // P(occupied -> free between sessions)
  std::uint32_t last_seen_session = 0;       // 0 = never observed inside a session
  bool observed_in_current_session = false;  // only while a session is open
  Voxel raw = kUnknownVoxel;                 // counters: n_free(raw), n_fo(raw), ...
};

// Result of DynamicMap::first_blocking().
struct SegmentHit {
  bool found = false;                       // a blocking voxel lies on the segment
  VoxelKey key;                             // that voxel
  VoxelState state = VoxelState::kUnknown;  // its state (occupied, or unknown if those block)
  float distance_m = 0.0f;                  // from the segment start to where it enters the voxel
};

// The dynamic occupancy map: hashed 8x8x8 blocks in a fixed pool, occupancy log-odds and the
// per-voxel Markov transition counters learned between sessions.
//
// Contract:
// - init() takes every byte it will ever use from the caller; after it nothing allocates and every
//   call is bounded by its inputs and the capacities.
// - insert_scan() follows OctoMap's insertPointCloud(discretize=false): the free set of a scan is
//   every voxel the exact ray origin->point crosses except the end voxel, the occupied set the end
//   voxels of points within range; occupied wins, each voxel gets one update per scan. A point
//   beyond max range is cut at max range along its ray: free up to (not incl.) the cut voxel, no
//   hit.
// - Outside a session insert_scan() changes occupancy only (no stamps, no counters), e.g. for
//   building a map from a log. Inside one, every observed voxel is stamped with the session and its
//   state at session start is remembered; end_session() then updates the counters of exactly the
//   voxels observed in the session, with work bounded by the blocks touched in it.
// - Bad input never corrupts the map: rejected points are counted, a full pool gives kCapacity
//   and counted dropped updates, and everything already in the map stays valid and queryable.
class DynamicMap final : public OccupancyQuery {
 public:
  DynamicMap() = default;
  DynamicMap(const DynamicMap&) = delete;
  DynamicMap& operator=(const DynamicMap&) = delete;

  // Bytes (including alignment slack) that init() needs for this config; 0 if it is invalid.
  static std::size_t required_bytes(const MapConfig& config);
  // kInvalidArgument for bad params/resolution/capacities, kCapacity if the buffer is too small.
  Status init(const MapConfig& config, void* memory, std::size_t bytes);
  Status init(const MapConfig& config, MemoryArena& arena);
  bool initialised() const { return voxels_ != nullptr; }
  const MapConfig& config() const { return config_; }
  const FixedLogOdds& fixed_log_odds() const { return fixed_; }

  // Integrates one scan (points in the world frame, origin = sensor position).
  // max_range_m > 0 (infinity = unlimited). kOk; kCapacity if some updates were dropped (pool or
  // index full; counted); kInvalidArgument for a bad max range or null points with count > 0;
  // kNotInitialised. Rejected points (counted by reason) do not make the call fail.
  Status insert_scan(const Eigen::Vector3f& origin, const Eigen::Vector3f* points,
                     std::size_t count, float max_range_m);
  // Same, with points as packed x,y,z floats (3 * count floats).
  Status insert_scan(const float origin_xyz[3], const float* points_xyz, std::size_t count,
                     float max_range_m);

  // Sessions are numbered 1, 2, ... (at most kMaxSessionNumber = 4095, the 12 bits a voxel keeps).
  // kWrongState if one is already open / none is open; kCapacity when the numbers are used up.
  Status begin_session();
  Status end_session();
  bool in_session() const { return in_session_; }
  // The open session, or the last one begun (0 before the first).
  std::uint32_t current_session() const { return session_; }

  // Keys: voxel k spans [k*res, (k+1)*res), k = floor(x * (1/res)) computed in double as OctoMap.
  // kOutOfBounds for non-finite points or |k| >= 2^20.
  Status key_of(const Eigen::Vector3f& point, VoxelKey& key) const;
  // Unchecked version (caller knows the point is valid).
  VoxelKey key_of(const Eigen::Vector3f& point) const;
  Eigen::Vector3f center_of(const VoxelKey& key) const;
  static bool in_extent(const VoxelKey& key);

  // OccupancyQuery. Points/keys outside the extent, and never observed voxels, are unknown.
  float resolution_m() const override { return config_.resolution_m; }
  VoxelState state(const VoxelKey& key) const override;
  VoxelState state_at(const Eigen::Vector3f& point) const;
  VoxelInfo info(const VoxelKey& key) const;
  VoxelInfo info_at(const Eigen::Vector3f& point) const;
  float probability(const VoxelKey& key) const { return info(key).probability; }
  float p_fo(const VoxelKey& key) const { return info(key).p_fo; }
  float p_of(const VoxelKey& key) const { return info(key).p_of; }
  std::uint32_t last_seen_session(const VoxelKey& key) const { return info(key).last_seen_session; }
  // The raw voxel, or nullptr if its block is not allocated.
  const Voxel* find_voxel(const VoxelKey& key) const;

  // First voxel along the segment from -> to (both voxels included, exact traversal) that is
  // occupied, or also unknown when unknown_blocks. kOk (hit.found tells), kOutOfBounds if an
  // endpoint is non-finite or outside the extent. Work bounded by |to - from| / res.
  Status first_blocking(const Eigen::Vector3f& from, const Eigen::Vector3f& to, bool unknown_blocks,
                        SegmentHit& hit) const;

  // Allocated blocks, in allocation order: block i has block coordinates block_key(i)
  // (voxel = 8 * block + local) and kBlockVoxels voxels indexed by local_index().
  std::uint32_t block_count() const { return blocks_used_; }
  VoxelKey block_key(std::uint32_t i) const;
  const Voxel* block_voxels(std::uint32_t i) const {
    return voxels_ + std::size_t{i} * kBlockVoxels;
  }
  template <typename F>  // f(const VoxelKey& block, const Voxel* voxels)
  void for_each_block(F&& f) const {
    for (std::uint32_t i = 0; i < blocks_used_; ++i) f(block_key(i), block_voxels(i));
  }
  template <typename F>  // f(const VoxelKey& voxel, const Voxel& v) for every known voxel
  void for_each_known_voxel(F&& f) const {
    for (std::uint32_t i = 0; i < blocks_used_; ++i) {
      const VoxelKey o = block_origin(block_key(i));
      const Voxel* v = block_voxels(i);
      for (std::uint32_t j = 0; j < kBlockVoxels; ++j) {
        if (!is_known(v[j])) continue;
        f(VoxelKey{o.x + static_cast<std::int32_t>(j & 7),
                   o.y + static_cast<std::int32_t>((j >> 3) & 7),
                   o.z + static_cast<std::int32_t>(j >> 6)},
          v[j]);
      }
    }
  }

  // For loaders: empty the map (capacities kept, counters zeroed), write a whole block of raw
  // voxels (allocating it if needed; kCapacity when full, kOutOfBounds for a bad block key,
  // kWrongState inside a session), and restore the session number (not inside a session).
  void clear();
  Status restore_block(const VoxelKey& block, const Voxel* voxels);
  Status restore_session_counter(std::uint32_t last_session);

  MapStats stats() const;
  // Lanes of the dense grid's SIMD kernel chosen at init (0: the scalar loop, or no grid).
  int simd_lanes() const { return local_simd_ ? local_simd_lanes_ : 0; }

 private:
  struct ScanBlock;  // per-scan scratch of one touched block (miss/hit bit masks)

 public:
  static constexpr std::size_t kScanBlockBytes = 160;  // sizeof(ScanBlock)

 private:
  std::uint32_t find_slot(std::uint64_t packed) const;
  std::uint32_t find_or_allocate_slot(std::uint64_t packed);
  ScanBlock* scan_block_at(std::int32_t bx, std::int32_t by, std::int32_t bz);
  // Not named *insert_scan*: callgrind's --toggle-collect='*insert_scan*' would switch
  // collection off inside it if it were ever out of line.
  template <typename PointAt>
  Status integrate_points(const Eigen::Vector3f& origin, PointAt point_at, std::size_t count,
                          float max_range_m);
  void trace_ray(const double a[3], const double b[3], const std::int32_t ka[3],
                 const std::int32_t kb[3], bool hit_end);
  template <bool PX, bool PY, bool PZ>
  void trace_ray_signed(const VoxelRay& ray, bool hit_end);
  void trace_local(const double a[3], const double b[3], const std::int32_t ka[3],
                   const std::int32_t kb[3], bool hit_end);
  template <bool PX, bool PY, bool PZ>
  void trace_local_signed(const double a[3], const double b[3], const std::int32_t ka[3],
                          const std::int32_t kb[3], bool hit_end);
  bool begin_local_scan(const double a[3], const std::int32_t ka[3]);
  struct LocalRay;    // one ray's walk state (the scalar walk)
  struct LocalQueue;  // the SIMD kernels' queue of rays
  void queue_local(const double a[3], const double b[3], const std::int32_t ka[3],
                   const std::int32_t kb[3], bool hit_end);
  void note_local_end(const std::int32_t kb[3], bool hit_end);
  void make_local_ray(const double a[3], const double b[3], const std::int32_t ka[3],
                      const std::int32_t kb[3], LocalRay& r) const;
  unsigned queue_local8_avx2(const float o[3], const double a[3], const std::int32_t ka[3],
                             const float* xyz, float limit, unsigned valid);
  unsigned queue_local8_avx512(const float o[3], const double a[3], const std::int32_t ka[3],
                               const float* xyz, float limit, unsigned valid);
  unsigned queue_ends4(const double a[3], const std::int32_t ka[3], const float* ex,
                       const float* ey, const float* ez, unsigned direct, unsigned cut,
                       std::int32_t* kb);
  unsigned queue_ends8(const double a[3], const std::int32_t ka[3], const float end[3][8],
                       unsigned direct, unsigned cut);
  void commit_lanes(unsigned with_steps);
  void note_local_ends8(unsigned lanes, unsigned hits, const std::int32_t* kb);
  void merge_local_box_lanes();
  struct LocalLanes;  // the SIMD kernel's lanes
  void trace_local_batch(bool finish);
  void trace_local_batch4(bool finish);
  void trace_local_batch8(bool finish);   // AVX-512, 64-bit lanes
  void trace_local_batch16(bool finish);  // AVX-512, 32-bit bit indices
  void finish_lanes(int lanes);
  std::uint32_t take_queue();
  static std::uint32_t next_queued(std::uint32_t* next, std::uint32_t n);
  void trace_local_resume(LocalRay& r, std::int64_t bit);
  std::int64_t local_origin_bit() const;
  std::int64_t local_spare_bit() const { return static_cast<std::int64_t>(local_hit_words_) * 128; }
  void mark_local_hit(std::int64_t x, std::int64_t y, std::int64_t z);
  void flush_local();
  void flush_scan();
  void apply_block(const ScanBlock& sb);
  void apply_masks(std::uint32_t slot, const std::uint64_t* miss, const std::uint64_t* hit);

  MapConfig config_{};
  FixedLogOdds fixed_{};
  double inv_res_ = 10.0;
  std::size_t bytes_reserved_ = 0;
  std::size_t fixed_bytes_ = 0;  // index + scratch + cache (counted in bytes_in_use)

  Voxel* voxels_ = nullptr;                   // block_capacity * 512
  std::uint64_t* slot_keys_ = nullptr;        // packed block key per pool slot
  std::uint32_t* slot_scan_entry_ = nullptr;  // index into scan_blocks_, or kNone
  std::uint8_t* slot_in_session_ = nullptr;   // 1 while listed in session_blocks_
  std::uint32_t blocks_used_ = 0;

  BlockIndex index_{};

  ScanBlock* scan_blocks_ = nullptr;
  std::uint32_t scan_capacity_ = 0;
  std::uint32_t scan_used_ = 0;
  std::uint64_t* spare_masks_ = nullptr;  // masks of the spare entry (rays through dropped blocks)
  std::uint32_t origin_entry_ = 0xFFFFFFFFu;  // scan entry of the current scan's origin block
  std::uint64_t origin_flushes_ = 0;          // scan_flushes when origin_entry_ was taken

  std::uint32_t* session_blocks_ = nullptr;  // capacity = block_capacity (each block once)
  std::uint32_t session_used_ = 0;

  // Dense per-scan grid (MapConfig::local_range_m): local_dim_^3 blocks, block (x, y, z) of the
  // cube at index x + dim * (y + dim * z); the cube's first block is local_lo_ (block
  // coordinates) during a scan. local_masks_ holds 8 * dim^3 words of misses, then as many of
  // hits (8 per block, word z % 8, bit x % 8 + 8 (y % 8)), then a spare line that a SIMD lane
  // waiting for its next ray marks (local_spare_bit: never read). The misses are 8 words per block
  // in that layout for the scalar loop (which flags and lists touched blocks), or one linear bitmap
  // for the SIMD kernel: grid voxel (x, y, z) at bit x + G (y + G z), G = 8 * dim, so that a step
  // along an axis is one add.
  std::uint64_t* local_masks_ = nullptr;
  std::size_t local_hit_words_ = 0;     // 8 * dim^3: where the hits start
  std::int64_t local_edge_ = 0;         // G
  std::uint64_t* local_row_ = nullptr;  // flush scratch: one row of blocks' miss words
  std::uint32_t* local_list_ = nullptr;
  std::uint8_t* local_dirty_ = nullptr;
  std::uint32_t local_dim_ = 0;         // blocks per edge, 0 = no grid
  std::int32_t local_half_blocks_ = 0;  // blocks on each side of the origin's block
  double local_reach_ = 0.0;            // a ray uses the grid if |b - a| < this per axis (voxels)
  std::int32_t local_lo_[3] = {0, 0, 0};
  std::uint32_t local_origin_ = 0;  // grid index of the origin's block
  // Per scan, from the origin a (voxel units) and its voxel ka: VoxelRay's numerators of the
  // first crossing, ka + 1 - a (positive direction) and a - ka (negative), and the origin
  // voxel's place in its block (steps to the block's + and - faces, word, mark bit).
  double local_up_[3] = {0.0, 0.0, 0.0};
  double local_down_[3] = {0.0, 0.0, 0.0};
  std::uint32_t local_to_pos_[3] = {0, 0, 0};
  std::uint32_t local_to_neg_[3] = {0, 0, 0};
  std::uint32_t local_lz_ = 0;
  // Per scan: the box of the queued rays' end voxels and the origin's (keys); their voxels lie in
  // it, so the flush reads only its rows of the bitmap (y and z are kept; x, which no row needs,
  // stays the origin's).
  std::int32_t local_box_lo_[3] = {0, 0, 0};
  std::int32_t local_box_hi_[3] = {0, 0, 0};
  // The SIMD set-ups' part of that box in y and z (the flush's rows), per lane of eight: y lo,
  // y hi, z lo, z hi; merged into local_box_* when the flush reads the bitmap.
  std::int32_t local_box_lanes_[4][8] = {};
  std::uint64_t local_m0_ = 0;
  std::uint32_t local_used_ = 0;
  bool local_active_ = false;    // the grid is usable for the current scan
  bool local_simd_ = false;      // the SIMD kernel is used (config and CPU)
  int local_simd_lanes_ = 0;     // its width: 4 (AVX2), 8 or 16 (AVX-512)
  bool local_scan_all_ = false;  // the SIMD kernel ran this scan: flush reads the bitmap
  LocalQueue* local_queue_ = nullptr;
  LocalLanes* local_lanes_ = nullptr;
  std::uint32_t local_queued_ = 0;
  std::int32_t local_origin_voxel_[3] = {0, 0, 0};  // the origin voxel in grid coordinates

  std::uint64_t* cache_keys_ = nullptr;
  std::uint32_t* cache_slots_ = nullptr;
  std::uint32_t cache_bits_ = 0;

  std::uint32_t session_ = 0;
  bool in_session_ = false;
  bool scan_dropped_ = false;

  MapStats counters_{};
};

}  // namespace revisit::map
