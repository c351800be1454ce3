#pragma once
#include <cstddef>
#include <cstdint>

#include "core/common/memory_arena.hpp"
#include "core/common/status.hpp"
#include "core/explore/voxel_source.hpp"
#include "core/plan/plan_types.hpp"

namespace revisit::explore {

// Parameters of the information gain (thesis §3.2.1, eq. 3.1-3.5). Angles in radians.
struct GainConfig {
  float hfov_rad = 2.0071287f;     // 115 deg: the window of yaw bins a view covers
  float vfov_rad = 1.0471976f;     // 60 deg: rays span elevations [-vfov/2, +vfov/2]
  float range_m = 7.0f;            // voxels entered beyond this are not counted
  std::uint32_t yaw_bins = 72;     // 360 deg / yaw_bins per bin (must be <= 10 deg: >= 36)
  std::uint32_t rays_per_bin = 1;  // ray columns inside one bin
  std::uint32_t ray_rows = 7;      // ray elevations, evenly spaced over the vfov (1 = level)

  // Term weights; a term is off when its flag is false (the thesis's "dynamic gain off").
  float w_unknown = 1.0f;  // wα
  float w_dynamic = 1.0f;  // wβ
  float w_revisit = 1.0f;  // wγ
  bool unknown_on = true;
  bool dynamic_on = true;
  bool revisit_on = true;

  float sigmoid_a = 0.5f;  // slope of σ(Δ) = 1 / (1 + exp(-a (Δ - b))), Δ in sessions
  float sigmoid_b = 6.0f;  // offset in sessions
  // Free voxels this many ray steps (or fewer) before an occupied voxel carry no dynamic
  // term: noise makes the free space in front of surfaces look dynamic (thesis Fig. 3.1).
  std::uint32_t inflation_steps = 4;
  // The dynamic term counts only for voxels seen to change at least this often (n_fo + n_of).
  // 0 is the thesis: the uniform prior then gives every rarely observed voxel p ~ 1/2, so a
  // large wβ mostly rewards little-seen static space instead of the things that change.
  std::uint32_t dynamic_min_changes = 0;
  // When true, a block (8^3 voxels) in which any voxel was observed in the open session
  // carries no dynamic term: a changing object is checked once it has been seen from one side,
  // instead of pulling the robot round it to see every face (off in the thesis).
  bool dynamic_once_per_block = false;

  // Only voxels inside these bounds count; rays stop where they leave them.
  plan::Aabb bounds{{-1.0e4f, -1.0e4f, -1.0e4f}, {1.0e4f, 1.0e4f, 1.0e4f}};
  // Cap on the near field's de-duplication bytes (see GainEvaluator); init fails above it.
  std::size_t max_near_field_bytes = 1u << 20;
  // Capacity (voxels, 8 bytes each) of the term grid: while a map is held (one replan), the
  // terms of every voxel in the bounds are computed once and rays read them from this dense
  // grid instead of the map's blocks. 0, or bounds with more voxels, reads the blocks.
  std::uint32_t term_grid_voxels = 0;
};

// The gain at one position for the best view direction.
struct GainResult {
  float gain = 0.0f;              // sum over the best window of yaw bins
  float yaw_rad = 0.0f;           // centre of that window, in (-pi, pi]
  std::uint32_t best_bin = 0;     // first bin of the window
  std::uint32_t voxel_steps = 0;  // voxels the rays entered (work done)
};

struct GainStats {
  std::uint64_t evaluations = 0;
  std::uint64_t voxel_steps = 0;          // voxels entered by rays (each costs at most one read)
  std::uint64_t block_lookups = 0;        // VoxelSource::block() calls (one per block change)
  std::uint64_t rejected = 0;             // positions that were not finite / outside the bounds
  std::uint64_t term_grids_built = 0;     // hold_map() calls that filled the term grid
  std::uint64_t term_grid_too_small = 0;  // hold_map() calls whose bounds did not fit it
};

// Information gain at a candidate position with the best of the yaws.
//
// Rays leave the position at `ray_rows` elevations and yaw_bins * rays_per_bin headings (bin
// centres never lie on an axis). Each ray walks the voxels it crosses (exact traversal) until
// range, the bounds, or the first occupied voxel, which is counted (a depth of one voxel).
// A voxel contributes
//   wα·[unknown] + wβ·(φ·[free]·p_fo·[not within inflation] + [occupied]·p_of) + wγ·σ(Δ)
// with φ = res / range and Δ = sessions since it was last seen (γ for known voxels only), and
// nothing if it was observed in the open session. Each ray's sum goes to its yaw bin; the
// gain of a yaw is the sum over the window of bins its horizontal FOV covers, and the best
// window is found with prefix sums over the bins.
//
// Each voxel counts at most once per evaluation: two rays at angle δ apart can only cross the
// same voxel within diag/sin(δ) of the origin (diag = res·√3), so only voxels entered within
// that "near field" are de-duplicated, with a byte per voxel cleared per evaluation; beyond it
// no voxel can be shared. Memory: all from the arena at init; evaluate() never allocates and its
// work is bounded by rays x (range / res) steps.
class GainEvaluator {
 public:
  static std::size_t required_bytes(const GainConfig& config, float resolution_m);
  // Of those, the rays' voxel templates the term grid's walk reads (0 without a term grid).
  static std::size_t ray_template_bytes(const GainConfig& config, float resolution_m);
  // kInvalidArgument for a bad config (bins wider than 10 deg, window wider than the circle,
  // non-positive range/resolution, too large a near field); kCapacity if the arena is too small.
  Status init(const GainConfig& config, float resolution_m, MemoryArena& arena);

  // kOk; kOutOfBounds (result zero) for a non-finite position or one outside the bounds;
  // kInvalidArgument if the map's resolution differs from init's; kNotInitialised.
  Status evaluate(const VoxelSource& map, const plan::Vec3f& position, GainResult* out);

  // Holds `map` for a batch of evaluations on it that it does not change in between (one
  // replan): block look-ups are kept from one evaluation to the next and, with a term grid that
  // covers the bounds, every voxel's terms are computed here once. Evaluations must then be on
  // this map; release_map() forgets it all.
  void hold_map(const VoxelSource& map);
  void release_map();
  // Whether the held map's terms are in the term grid (evaluations read it, not the blocks).
  bool term_grid_ready() const { return grid_ready_; }

  // Per-bin gains of the last evaluation (yaw_bins values; bin b covers yaws
  // [b, b+1) * 2pi / yaw_bins).
  const float* bin_gains() const { return bins_; }
  std::uint32_t window_bins() const { return window_bins_; }
  std::uint32_t ray_count() const { return ray_count_; }
  float near_field_m() const { return near_radius_m_; }
  // The best window over the current bin_gains() (exposed for tests).
  void best_window(std::uint32_t* first_bin, float* gain) const;

  const GainConfig& config() const { return config_; }
  const GainStats& stats() const { return stats_; }
  bool initialised() const { return ray_setup_ != nullptr; }

  // σ(Δ) as used by evaluate() (Δ clamped to the table).
  float sigmoid(std::uint32_t sessions_since_seen) const;

 private:
  struct Layout;
  static bool layout(const GainConfig& config, float resolution_m, Layout* out);
  float cast_ray(const VoxelSource& map, std::uint32_t ray, const float origin[3],
                 const std::int32_t origin_key[3], float t_end, std::uint32_t* steps);
  struct RayState;
  struct RaySetup;
  struct BlockWalker;
  static void setup_ray(const float dir[3], RaySetup* setup);
  // The traversal state at the start of a ray from `origin` (voxel units) in voxel `okey`.
  static RayState ray_from(const RaySetup& setup, const float origin[3],
                           const std::int32_t okey[3]);
  // How many voxels the walk of r enters before end_t (closed form of its steps).
  static std::uint32_t steps_before(const RayState& r, std::uint64_t end_t);
  template <class Walker>
  float walk_ray(Walker w, RayState r, std::uint64_t end_t, std::uint32_t* steps);
  float walk_template(std::uint32_t ray, std::uint64_t end_t, std::uint32_t* steps);
  static std::size_t template_bytes(const Layout& l);
  struct RayTemplate;
  // A ray's walk from a voxel centre: its boundary times, and its voxels to range and within
  // the near field (t's first and near_first are not set).
  // Where a ray to range ends (fixed point): every template runs to it.
  static std::uint64_t range_end_time(const GainConfig& c, float res);
  static void template_extent(const GainConfig& c, float res, float near_m, const RaySetup& setup,
                              RayTemplate* t);
  bool voxel_terms(const map::Voxel& v, bool dynamic_here, float* now, float* dyn) const;
  void build_term_grid(const VoxelSource& map);
  // The term grid's extent and strides for the bounds (fixed at init); false if it does not fit.
  bool term_grid_geometry();
  // The map's open and current session, and the stamp the open one gives voxels.
  void read_sessions(const VoxelSource& map);
  void forget_blocks();
  // `checked`: whether the block counts as checked for the dynamic term (see GainConfig).
  const map::Voxel* lookup_block(const VoxelSource& map, std::int32_t bx, std::int32_t by,
                                 std::int32_t bz, bool* checked);
  struct BlockCacheEntry;
  const map::Voxel* fill_block(const VoxelSource& map, BlockCacheEntry* e, std::int32_t bx,
                               std::int32_t by, std::int32_t bz, bool* checked);

  GainConfig config_{};
  float res_m_ = 0.1f;
  float inv_res_ = 10.0f;
  float phi_ = 0.0f;
  std::uint32_t ray_count_ = 0;
  std::uint32_t window_bins_ = 0;
  // Per ray, what its traversal needs of the direction alone (set at init).
  struct RaySetup {
    std::uint64_t t_delta[3];  // fixed-point voxels between boundaries per axis
    float inv_dir[3];          // 1 / direction (0 where the ray does not move along the axis)
    std::int32_t step[3];      // -1, 0 or +1
  };
  RaySetup* ray_setup_ = nullptr;
  // With a term grid: per ray, the voxels it enters from the centre of the origin voxel up to
  // range, in walk order (steps first..first+steps-1 of the step arrays).
  struct RayTemplate {
    std::uint64_t t0[3];  // the walk's first boundary times from the centre (fixed point)
    std::uint32_t first;
    std::uint32_t steps;
    std::uint32_t near_first;  // its near-field steps in step_near_
    std::uint32_t near_steps;  // steps inside the near field (a prefix of the ray's)
  };
  RayTemplate* templates_ = nullptr;
  std::uint64_t range_end_t_ = 0;      // range_end_time(): a ray cut before it has fewer steps
  std::int32_t* step_grid_ = nullptr;  // per step: offset in the term grid
  std::int32_t* step_near_ = nullptr;  // per near step: offset in the near field

  std::uint16_t* ray_bin_ = nullptr;
  float* bins_ = nullptr;               // yaw_bins
  float* prefix_ = nullptr;             // yaw_bins + window_bins + 1
  std::uint8_t* near_field_ = nullptr;  // per voxel: bit 0 entered, bit 1 dynamic term claimed
  std::uint32_t near_side_ = 0;         // voxels along x and y of the near-field box (z: fewer)
  std::int32_t near_half_ = 0;
  std::int32_t near_half_z_ = 0;
  std::size_t near_bytes_ = 0;
  float near_radius_m_ = 0.0f;
  float* sigma_table_ = nullptr;              // kSigmaEntries
  float recip_[map::kCounterTableSize] = {};  // 1 / (n + 2) for every counter value n
  // The per-voxel factors that only depend on the config, multiplied once at init (the same
  // products the terms would form per voxel): wγ·σ(Δ), wβ·φ·(n + 1) and wβ·(n + 1).
  float revisit_term_[256] = {};  // kSigmaEntries (zero with the term off)
  float unknown_term_ = 0.0f;     // wα, or zero with the term off
  float free_dyn_factor_[map::kCounterTableSize] = {};
  float occ_dyn_factor_[map::kCounterTableSize] = {};

  // Per-evaluation state shared by the rays: a direct-mapped cache of block look-ups, valid for
  // one evaluation (generation-stamped; the map may allocate blocks between evaluations).
  struct BlockCacheEntry {
    std::int32_t x = 0, y = 0, z = 0;
    std::uint32_t generation = 0;
    const map::Voxel* voxels = nullptr;
    bool checked = false;
  };
  static constexpr std::uint32_t kBlockCacheSize = 1024;
  BlockCacheEntry block_cache_[kBlockCacheSize];
  std::uint32_t generation_ = 0;
  // The term grid: dyn < 0 marks an occupied voxel. x fastest; one voxel of margin round the
  // bounds' voxels.
  struct VoxelTerms {
    float now;
    float dyn;
  };
  VoxelTerms* grid_ = nullptr;
  std::size_t grid_capacity_ = 0;
  bool grid_ready_ = false;
  bool grid_fits_ = false;  // the bounds' voxels fit the term grid
  std::int32_t grid_lo_[3] = {};
  std::int32_t grid_dim_[3] = {};
  std::int32_t grid_stride_[3] = {};
  std::int32_t grid_origin_index_ = 0;
  std::uint32_t open_stamp_ = 0x10000u;  // open session, or a value no 12-bit stamp takes
  bool hold_blocks_ = false;
  std::uint32_t open_session_ = 0;
  std::uint32_t current_session_ = 0;
  const map::Voxel* origin_block_ = nullptr;
  bool origin_block_checked_ = false;
  std::int32_t near_origin_index_ = 0;

  GainStats stats_{};
};

}  // namespace revisit::explore
