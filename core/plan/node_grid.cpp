#include "core/plan/node_grid.hpp"

#include <cmath>
#include <cstring>
#if defined(__SSE2__)
#include <emmintrin.h>
#endif
#if defined(__x86_64__) && defined(__GNUC__)
#include <immintrin.h>
#define REVISIT_GRID_AVX 1
#endif

#include "core/common/floor_int.hpp"

namespace revisit::plan {
namespace {

// Clamped so that conversions stay defined for any input; init() refuses bounds where the
// clamp could matter.
std::int32_t cell_coord(float v, float limit) {
  if (!(v > -limit)) return -static_cast<std::int32_t>(limit);
  if (v > limit) return static_cast<std::int32_t>(limit);
  return floor_int(v);
}

float min2(float a, float b) { return a < b ? a : b; }
std::int32_t clamp_i(std::int32_t v, std::int32_t lo, std::int32_t hi) {
  return v < lo ? lo : (v > hi ? hi : v);
}

// Four-lane vectors (GNU vector extensions: SSE on x86-64, NEON on aarch64, lowered to scalar
// code on the Cortex-M7) for the scans over the position arrays and blocks. The float
// operations per lane are exactly the scalar ones (no contraction, see the compile options),
// so every path gives the same bits as squared_norm(position - p).
using F4 = float __attribute__((vector_size(16)));
using I4 = std::int32_t __attribute__((vector_size(16)));
constexpr std::uint32_t kLanes = 4;

F4 load4(const float* p) {
  F4 v;
  std::memcpy(&v, p, sizeof v);
  return v;
}
F4 splat4(float v) { return F4{v, v, v, v}; }

// Scans take two vectors per step (two independent dependency chains). Slot arrays are
// padded to whole steps; the padding holds +inf like an empty slot. A block is one step.
constexpr std::uint32_t kStep = 2 * kLanes;
static_assert(NodeGrid::kBlockSlots == kStep, "a block is one scan step");
std::uint32_t padded(std::uint32_t n) { return (n + kStep - 1) / kStep * kStep; }

F4 select4(I4 mask, F4 a, F4 b) {
  return reinterpret_cast<F4>((mask & reinterpret_cast<I4>(a)) | (~mask & reinterpret_cast<I4>(b)));
}

// Lane-wise a < b ? a : b (exactly minps's rule, so both paths give the same bits).
F4 min4(F4 a, F4 b) {
#if defined(__SSE2__)
  return reinterpret_cast<F4>(_mm_min_ps(reinterpret_cast<__m128>(a), reinterpret_cast<__m128>(b)));
#else
  return select4(a < b, a, b);
#endif
}

// Lane k of a step (a: lanes 0-3, b: lanes 4-7) as bit k.
std::uint32_t lane_bits(I4 a, I4 b) {
#if defined(__SSE2__)
  return static_cast<std::uint32_t>(_mm_movemask_ps(reinterpret_cast<__m128>(a))) |
         static_cast<std::uint32_t>(_mm_movemask_ps(reinterpret_cast<__m128>(b))) << 4;
#else
  const I4 w = (a & I4{1, 2, 4, 8}) | (b & I4{16, 32, 64, 128});
  return static_cast<std::uint32_t>(w[0] | w[1] | w[2] | w[3]);
#endif
}

bool any_lane(I4 m) {
#if defined(__SSE2__)
  return _mm_movemask_ps(reinterpret_cast<__m128>(m)) != 0;
#else
  return (m[0] | m[1] | m[2] | m[3]) != 0;
#endif
}

std::uint32_t lowest_bit(std::uint32_t bits) {
  return static_cast<std::uint32_t>(__builtin_ctz(bits));
}

// Squared distances of one step of eight positions from p.
struct Step {
  F4 d2[2];
  float at(std::uint32_t k) const { return d2[k / kLanes][k % kLanes]; }
};
Step step_d2(const float* x, const float* y, const float* z, F4 px, F4 py, F4 pz) {
  const F4 ax = load4(x) - px, ay = load4(y) - py, az = load4(z) - pz;
  const F4 bx = load4(x + kLanes) - px, by = load4(y + kLanes) - py, bz = load4(z + kLanes) - pz;
  return {{ax * ax + ay * ay + az * az, bx * bx + by * by + bz * bz}};
}

// The hit with the smallest squared distance, ties to the lowest index (nearest()'s rule).
// Squared distances are >= +0 and never NaN, so their bit patterns order like their values:
// the least (distance bits, index) key, without a branch per hit.
NodeIndex closest_hit(const NodeIndex* nodes, const float* d2, std::uint32_t n) {
  std::uint64_t best = ~std::uint64_t{0};
  for (std::uint32_t k = 0; k < n; ++k) {
    std::uint32_t bits;
    std::memcpy(&bits, &d2[k], sizeof bits);
    const std::uint64_t key = static_cast<std::uint64_t>(bits) << 16 | nodes[k];
    best = key < best ? key : best;
  }
  return static_cast<NodeIndex>(best & 0xFFFFu);
}

// The scan's pass over n slots (whole steps): writes the index of every step with a slot within
// r2 to hits, its squared distances to hit_d2 (kStep per noted step), and returns their count.
// kTrack: also each step's lane minima (of its two vectors) to mins, and the least of them to
// *least; p must be finite then (no NaN distance), so that a lane minimum is within r2 exactly when
// one of its two slots is. Only the loop control branches: whether a step has hits is hard to
// predict.
template <bool kTrack>
std::uint32_t note_steps(const float* x, const float* y, const float* z, std::uint32_t n, F4 px,
                         F4 py, F4 pz, F4 r2, std::uint16_t* hits, float* hit_d2, float* mins,
                         F4* least) {
  std::uint32_t noted = 0;
  F4 lo = splat4(INFINITY);
  for (std::uint32_t step = 0; step < n / kStep; ++step) {
    const Step s = step_d2(x, y, z, px, py, pz);
    x += kStep, y += kStep, z += kStep;
    std::memcpy(hit_d2 + noted * kStep, &s, sizeof s);
    if (kTrack) {
      const F4 m = min4(s.d2[0], s.d2[1]);
      lo = min4(lo, m);  // equal values are the same bits
      std::memcpy(mins, &m, sizeof m);
      mins += kLanes;
      hits[noted] = static_cast<std::uint16_t>(step);
      noted += any_lane(m <= r2) ? 1u : 0u;
    } else {
      hits[noted] = static_cast<std::uint16_t>(step);
      noted += any_lane((s.d2[0] <= r2) | (s.d2[1] <= r2)) ? 1u : 0u;
    }
  }
  if (kTrack) *least = lo;
  return noted;
}

#if defined(REVISIT_GRID_AVX)
// note_steps with one eight-lane vector per step, for CPUs with AVX (checked at init): the
// same float operations per lane and the same lane minima, so the same results bit for bit.
template <bool kTrack>
__attribute__((target("avx"))) std::uint32_t note_steps_avx(const float* x, const float* y,
                                                            const float* z, std::uint32_t n,
                                                            const Vec3f& p, float r2,
                                                            std::uint16_t* hits, float* hit_d2,
                                                            float* mins, F4* least) {
  const __m256 px = _mm256_set1_ps(p.x), py = _mm256_set1_ps(p.y), pz = _mm256_set1_ps(p.z);
  const __m256 vr2 = _mm256_set1_ps(r2);
  std::uint32_t noted = 0;
  __m128 lo = _mm_set1_ps(INFINITY);
  for (std::uint32_t step = 0; step < n / kStep; ++step) {
    // p - x rather than x - p (the same square: negation is exact) lets the load be an operand.
    const __m256 dx = _mm256_sub_ps(px, _mm256_loadu_ps(x));
    const __m256 dy = _mm256_sub_ps(py, _mm256_loadu_ps(y));
    const __m256 dz = _mm256_sub_ps(pz, _mm256_loadu_ps(z));
    x += kStep, y += kStep, z += kStep;
    const __m256 d2 = _mm256_add_ps(_mm256_add_ps(_mm256_mul_ps(dx, dx), _mm256_mul_ps(dy, dy)),
                                    _mm256_mul_ps(dz, dz));
    hits[noted] = static_cast<std::uint16_t>(step);
    _mm256_storeu_ps(hit_d2 + noted * kStep, d2);
    if (kTrack) {
      const __m128 m = _mm_min_ps(_mm256_castps256_ps128(d2), _mm256_extractf128_ps(d2, 1));
      lo = _mm_min_ps(lo, m);
      _mm_storeu_ps(mins, m);
      mins += kLanes;
      noted += _mm_movemask_ps(_mm_cmple_ps(m, _mm256_castps256_ps128(vr2))) != 0 ? 1u : 0u;
    } else {
      noted += _mm256_movemask_ps(_mm256_cmp_ps(d2, vr2, _CMP_LE_OQ)) != 0 ? 1u : 0u;
    }
  }
  if (kTrack) *least = reinterpret_cast<F4>(lo);
  return noted;
}
#endif

}  // namespace

bool NodeGrid::arguments_valid(std::uint32_t bucket_count, float cell_m, const Aabb& bounds) {
  if (bucket_count == 0 || bucket_count > (1u << 20) || (bucket_count & (bucket_count - 1)) != 0 ||
      !(cell_m > 0.0f) || !std::isfinite(cell_m) || !bounds.valid() || !is_finite(bounds.min) ||
      !is_finite(bounds.max)) {
    return false;
  }
  const float limit = (kMaxCellCoord - 1000.0f) * cell_m;
  return std::fabs(bounds.min.x) <= limit && std::fabs(bounds.min.y) <= limit &&
         std::fabs(bounds.min.z) <= limit && std::fabs(bounds.max.x) <= limit &&
         std::fabs(bounds.max.y) <= limit && std::fabs(bounds.max.z) <= limit;
}

std::uint32_t NodeGrid::blocks_needed(std::uint32_t node_capacity, float cell_m,
                                      const Aabb& bounds) {
  if (node_capacity > kMaxNodes) return 0;
  const float inv = 1.0f / cell_m;
  auto extent = [inv](float lo, float hi) {
    return static_cast<std::uint64_t>(cell_coord(hi * inv, kMaxCellCoord) -
                                      cell_coord(lo * inv, kMaxCellCoord) + 1);
  };
  const std::uint64_t cells = extent(bounds.min.x, bounds.max.x) *
                              extent(bounds.min.y, bounds.max.y) *
                              extent(bounds.min.z, bounds.max.z);
  // Every cell holds at most one partly filled block (its first).
  const std::uint64_t occupied = cells < node_capacity ? cells : node_capacity;
  return static_cast<std::uint32_t>((node_capacity + (kBlockSlots - 1) * occupied) / kBlockSlots);
}

std::size_t NodeGrid::required_bytes(std::uint32_t node_capacity, std::uint32_t bucket_count,
                                     float cell_m, const Aabb& bounds) {
  if (!arguments_valid(bucket_count, cell_m, bounds)) return 0;
  const std::size_t n = padded(node_capacity);
  const std::size_t blocks = blocks_needed(node_capacity, cell_m, bounds);
  return static_cast<std::size_t>(bucket_count) * sizeof(std::uint16_t) + blocks * sizeof(Block) +
         3 * n * sizeof(float) + n * sizeof(CellKey) + n * sizeof(std::uint32_t) +
         n / kStep * sizeof(std::uint16_t) + n * sizeof(float) + n / 2 * sizeof(float) +
         sizeof(ScanMemo) + 10 * 64;
}

Status NodeGrid::init(std::uint32_t bucket_count, float cell_m, const Aabb& bounds, NodeTree& tree,
                      MemoryArena& arena) {
  if (!tree.initialised() || tree.capacity() > kMaxNodes ||
      !arguments_valid(bucket_count, cell_m, bounds)) {
    return Status::kInvalidArgument;
  }
  const std::uint32_t n = padded(tree.capacity());
  const std::uint32_t blocks = blocks_needed(tree.capacity(), cell_m, bounds);
  std::uint16_t* heads = arena.take_array<std::uint16_t>(bucket_count);
  Block* pool = arena.take_array<Block>(blocks);
  float* xs = arena.take_array<float>(n);
  float* ys = arena.take_array<float>(n);
  float* zs = arena.take_array<float>(n);
  CellKey* cell = arena.take_array<CellKey>(n);
  std::uint32_t* loc = arena.take_array<std::uint32_t>(n);
  std::uint16_t* hit_steps = arena.take_array<std::uint16_t>(n / kStep);
  float* hit_d2 = arena.take_array<float>(n);
  float* step_min = arena.take_array<float>(n / 2);
  ScanMemo* memo = arena.take_array<ScanMemo>(1);
  if (heads == nullptr || pool == nullptr || xs == nullptr || ys == nullptr || zs == nullptr ||
      cell == nullptr || loc == nullptr || hit_steps == nullptr || hit_d2 == nullptr ||
      step_min == nullptr || memo == nullptr) {
    return Status::kCapacity;
  }
  heads_ = heads, blocks_ = pool, x_ = xs, y_ = ys, z_ = zs, cell_ = cell, loc_ = loc;
  hit_steps_ = hit_steps, hit_d2_ = hit_d2, step_min_ = step_min, memo_ = memo;
  block_capacity_ = blocks;
  bucket_count_ = bucket_count;
  cell_m_ = cell_m;
  inv_cell_ = 1.0f / cell_m;
  tree_ = &tree;
  const Cell lo = cell_of(bounds.min);
  const Cell hi = cell_of(bounds.max);
  lo_ = lo;
  dims_ = {hi.x - lo.x + 1, hi.y - lo.y + 1, hi.z - lo.z + 1};
  const std::uint64_t cells = static_cast<std::uint64_t>(dims_.x) *
                              static_cast<std::uint64_t>(dims_.y) *
                              static_cast<std::uint64_t>(dims_.z);
  dense_ = cells <= bucket_count;
  set_wide_scans(true);
  clear();
  return Status::kOk;
}

void NodeGrid::set_wide_scans(bool on) {
#if defined(REVISIT_GRID_AVX)
  avx_ = on && __builtin_cpu_supports("avx");
#else
  avx_ = false;
  (void)on;
#endif
}

void NodeGrid::clear() {
  for (std::uint32_t b = 0; b < bucket_count_; ++b) heads_[b] = kNoBlock;
  const std::uint32_t n = padded(tree_->capacity());
  for (std::uint32_t i = 0; i < n; ++i) {
    x_[i] = y_[i] = z_[i] = INFINITY;
    loc_[i] = kNotInGrid;
  }
  blocks_in_use_ = 0;
  blocks_touched_ = 0;
  free_blocks_ = kNoBlock;
  memo_->valid = false;
  memo_->limit_radius = NAN;
}

inline NodeGrid::Cell NodeGrid::cell_of(const Vec3f& p) const {
  return {cell_coord(p.x * inv_cell_, kMaxCellCoord), cell_coord(p.y * inv_cell_, kMaxCellCoord),
          cell_coord(p.z * inv_cell_, kMaxCellCoord)};
}

std::int32_t NodeGrid::bucket_of(std::int32_t x, std::int32_t y, std::int32_t z) const {
  if (dense_) {
    const std::int32_t dx = x - lo_.x, dy = y - lo_.y, dz = z - lo_.z;
    if (dx < 0 || dy < 0 || dz < 0 || dx >= dims_.x || dy >= dims_.y || dz >= dims_.z) return -1;
    return (dx * dims_.y + dy) * dims_.z + dz;
  }
  const std::uint32_t h = static_cast<std::uint32_t>(x) * 73856093u ^
                          static_cast<std::uint32_t>(y) * 19349663u ^
                          static_cast<std::uint32_t>(z) * 83492791u;
  return static_cast<std::int32_t>((h ^ (h >> 13) ^ (h >> 21)) & (bucket_count_ - 1));
}

std::uint16_t NodeGrid::first_block(std::int32_t bucket, const CellKey& key,
                                    std::uint16_t* before) const {
  std::uint16_t prev = kNoBlock;
  std::uint16_t b = heads_[bucket];
  while (b != kNoBlock && !(dense_ || blocks_[b].cell == key)) {
    prev = b;
    b = blocks_[b].next;
  }
  if (before != nullptr) *before = prev;
  return b;
}

void NodeGrid::insert(NodeIndex node) {
  if (node >= tree_->capacity() || loc_[node] != kNotInGrid) return;
  memo_->valid = false;
  const Vec3f p = tree_->node(node).position;
  Cell c = cell_of(p);
  // Keep misplaced nodes in the cells of the bounds (nodes are meant to be inside them): that
  // is what bounds the number of cells, hence of blocks, in use.
  c.x = clamp_i(c.x, lo_.x, lo_.x + dims_.x - 1);
  c.y = clamp_i(c.y, lo_.y, lo_.y + dims_.y - 1);
  c.z = clamp_i(c.z, lo_.z, lo_.z + dims_.z - 1);
  const CellKey key{static_cast<std::int16_t>(c.x), static_cast<std::int16_t>(c.y),
                    static_cast<std::int16_t>(c.z)};
  // (A clamped cell lies in the dense extent: its bucket needs no range test.)
  const std::int32_t bucket =
      dense_ ? ((c.x - lo_.x) * dims_.y + (c.y - lo_.y)) * dims_.z + (c.z - lo_.z)
             : bucket_of(c.x, c.y, c.z);
  std::uint16_t b = dense_ ? heads_[bucket] : first_block(bucket, key, nullptr);
  if (b == kNoBlock || blocks_[b].count == kBlockSlots) {
    // A further first block for the cell, at the head of the bucket's chain.
    if (free_blocks_ != kNoBlock) {
      b = free_blocks_;
      free_blocks_ = blocks_[b].next;
    } else if (blocks_touched_ < block_capacity_) {
      b = static_cast<std::uint16_t>(blocks_touched_++);
    } else {
      return;  // cannot happen while the pool bound holds (see the class comment)
    }
    Block& blk = blocks_[b];
    for (std::uint32_t k = 0; k < kBlockSlots; ++k) {
      blk.x[k] = blk.y[k] = blk.z[k] = INFINITY;
      blk.node[k] = kNoNode;
    }
    blk.cell = key;
    blk.count = 0;
    blk.next = heads_[bucket];
    heads_[bucket] = b;
    ++blocks_in_use_;
  }
  Block& blk = blocks_[b];
  const std::uint32_t slot = blk.count++;
  blk.x[slot] = p.x;
  blk.y[slot] = p.y;
  blk.z[slot] = p.z;
  blk.node[slot] = node;
  x_[node] = p.x;
  y_[node] = p.y;
  z_[node] = p.z;
  cell_[node] = key;
  loc_[node] = static_cast<std::uint32_t>(b) * kBlockSlots + slot;
}

void NodeGrid::remove(NodeIndex node) {
  if (node >= tree_->capacity() || loc_[node] == kNotInGrid) return;
  memo_->valid = false;
  const CellKey key = cell_[node];
  const std::int32_t bucket = bucket_of(key);
  std::uint16_t before = kNoBlock;
  const std::uint16_t f = first_block(bucket, key, &before);
  // The cell's last node (last slot of its first block) fills the hole.
  Block& first = blocks_[f];
  const std::uint32_t last = first.count - 1u;
  Block& hole = blocks_[loc_[node] / kBlockSlots];
  const std::uint32_t slot = loc_[node] % kBlockSlots;
  const NodeIndex moved = first.node[last];
  hole.x[slot] = first.x[last];
  hole.y[slot] = first.y[last];
  hole.z[slot] = first.z[last];
  hole.node[slot] = moved;
  loc_[moved] = loc_[node];
  first.x[last] = first.y[last] = first.z[last] = INFINITY;
  first.node[last] = kNoNode;
  first.count = static_cast<std::uint8_t>(last);
  if (last == 0) {  // the first block is empty: unlink it
    if (before == kNoBlock) {
      heads_[bucket] = first.next;
    } else {
      blocks_[before].next = first.next;
    }
    first.next = free_blocks_;
    free_blocks_ = f;
    --blocks_in_use_;
  }
  loc_[node] = kNotInGrid;
  x_[node] = y_[node] = z_[node] = INFINITY;
}

inline std::uint32_t NodeGrid::note_hit_steps(const Vec3f& p, float r2, bool track,
                                              float* least) const {
  const std::uint32_t n = padded(tree_->slot_count());
  F4 lo = splat4(INFINITY);
  std::uint32_t noted = 0;
#if defined(REVISIT_GRID_AVX)
  if (avx_) {
    noted =
        track ? note_steps_avx<true>(x_, y_, z_, n, p, r2, hit_steps_, hit_d2_, step_min_, &lo)
              : note_steps_avx<false>(x_, y_, z_, n, p, r2, hit_steps_, hit_d2_, nullptr, nullptr);
  }
#endif
  if (!avx_) {
    const F4 px = splat4(p.x), py = splat4(p.y), pz = splat4(p.z), v = splat4(r2);
    noted =
        track ? note_steps<true>(x_, y_, z_, n, px, py, pz, v, hit_steps_, hit_d2_, step_min_, &lo)
              : note_steps<false>(x_, y_, z_, n, px, py, pz, v, hit_steps_, hit_d2_, nullptr,
                                  nullptr);
  }
  if (track) {
    float m = INFINITY;
    for (std::uint32_t k = 0; k < kLanes; ++k) m = lo[k] < m ? lo[k] : m;
    *least = m;
    memo_->p = p, memo_->steps = n / kStep, memo_->valid = true;
  }
  return noted;
}

std::uint64_t NodeGrid::scan_limit(float radius_m) const {
  const float span = 2.0f * radius_m * inv_cell_;
  if (!(span >= 0.0f)) return ~std::uint64_t{0};
  auto axis_cells = [span](std::int32_t dims) {
    return static_cast<std::uint64_t>(
        span < static_cast<float>(dims) ? static_cast<std::int32_t>(span) + 1 : dims);
  };
  return axis_cells(dims_.x) * axis_cells(dims_.y) * axis_cells(dims_.z) * kScanNodesPerCell;
}

float NodeGrid::gap2(float v, std::int32_t k) const {
  const float a = static_cast<float>(k) * cell_m_;
  const float g = v < a ? a - v : (v > a + cell_m_ ? v - a - cell_m_ : 0.0f);
  return g * g;
}

std::uint32_t NodeGrid::within(const Vec3f& p, float radius_m, NodeIndex* out, float* out_d2,
                               std::uint32_t capacity, bool* truncated, NodeIndex* nearest) const {
  if (!(radius_m >= 0.0f)) {  // no ball: no hits (a NaN or negative radius)
    if (truncated != nullptr) *truncated = false;
    if (nearest != nullptr) *nearest = this->nearest(p);
    return 0;
  }
  const float r2 = radius_m * radius_m;
  // Scan or walk cells: a cell visit costs about as much as scanning kScanNodesPerCell slots,
  // and a ball spans about 2 * radius / cell + 1 cells per axis (at most those of the
  // bounds). Decided from the radius alone, before any cell is computed.
  // (The limit is kept for the last radius: callers mostly ask with one radius.)
  if (!(radius_m == memo_->limit_radius)) {
    memo_->limit_radius = radius_m;
    memo_->scan_limit = scan_limit(radius_m);
  }
  bool scan_slots = tree_->slot_count() <= memo_->scan_limit;
  Cell lo{0, 0, 0}, hi{-1, -1, -1};
  if (!scan_slots) {
    // Cells outside those of the bounds are empty. (A ball many cells across is scanned too,
    // so that the per-axis gaps fit on the stack.)
    const Cell a = cell_of({p.x - radius_m, p.y - radius_m, p.z - radius_m});
    const Cell b = cell_of({p.x + radius_m, p.y + radius_m, p.z + radius_m});
    const Cell last{lo_.x + dims_.x - 1, lo_.y + dims_.y - 1, lo_.z + dims_.z - 1};
    lo = {a.x > lo_.x ? a.x : lo_.x, a.y > lo_.y ? a.y : lo_.y, a.z > lo_.z ? a.z : lo_.z};
    hi = {b.x < last.x ? b.x : last.x, b.y < last.y ? b.y : last.y, b.z < last.z ? b.z : last.z};
    scan_slots = hi.x - lo.x >= kMaxAxisCells || hi.y - lo.y >= kMaxAxisCells ||
                 hi.z - lo.z >= kMaxAxisCells;
  }
  std::uint32_t count = 0;
  bool more = false;
  const F4 px = splat4(p.x), py = splat4(p.y), pz = splat4(p.z), vr2 = splat4(r2);
  // Appends the slots of one step that are in range (bit k: slot k); false once full.
  auto take = [&](const Step& s, std::uint32_t bits, const NodeIndex* nodes,
                  std::uint32_t first_index) {
    if (out_d2 != nullptr && count + kStep <= capacity) {
      // Room for the whole step: write every slot and advance by its bit (no branch per
      // hit; what lies past the count is not part of the result).
      for (std::uint32_t k = 0; k < kStep; ++k) {
        out[count] = nodes != nullptr ? nodes[k] : static_cast<NodeIndex>(first_index + k);
        out_d2[count] = s.at(k);
        count += (bits >> k) & 1u;
      }
      return true;
    }
    for (; bits != 0; bits &= bits - 1) {
      const std::uint32_t k = lowest_bit(bits);
      if (count == capacity) {
        more = true;
        return false;
      }
      if (out_d2 != nullptr) out_d2[count] = s.at(k);
      out[count++] = nodes != nullptr ? nodes[k] : static_cast<NodeIndex>(first_index + k);
    }
    return true;
  };
  if (scan_slots) {
    // One pass over whole steps that only notes which steps have a slot in range (no branch
    // on it: whether a step has hits is hard to predict), then the noted steps are computed
    // again and their hits appended in slot order, as a pass that appended at once would.
    // When the nearest is asked for, each step's lane minima (of its two vectors) are kept
    // and the least tracked along, so that when no slot is in range the nearest costs only
    // a search for the first step at that distance.
    // (A non-finite p is never near any slot: no nearest then.)
    const bool track = nearest != nullptr && is_finite(p);
    float least = INFINITY;
    const std::uint32_t noted = note_hit_steps(p, r2, track, &least);
    for (std::uint32_t h = 0; h < noted; ++h) {
      const std::uint32_t i = hit_steps_[h] * kStep;
      const float* d2 = hit_d2_ + h * kStep;
      // Hits one by one (a step has one or two): fewer instructions than the whole step.
      std::uint32_t bits = lane_bits(load4(d2) <= vr2, load4(d2 + kLanes) <= vr2);
      for (; bits != 0 && count < capacity; bits &= bits - 1) {
        const std::uint32_t k = lowest_bit(bits);
        if (out_d2 != nullptr) out_d2[count] = d2[k];
        out[count++] = static_cast<NodeIndex>(i + k);
      }
      if (bits != 0) {
        more = true;
        break;
      }
    }
    if (truncated != nullptr) *truncated = more;
    if (nearest != nullptr) {
      if (count != 0 && !more && out_d2 != nullptr) {
        *nearest = closest_hit(out, out_d2, count);
      } else {
        // Every slot was seen, so the least distance is the nearest's.
        *nearest = least < INFINITY ? first_slot_at(p, least) : kNoNode;
      }
    }
    return count;
  }
  // Cells in range of the ball: those whose squared gap to p (per axis, precomputed, shrunk by
  // a hair so that rounding never drops a cell) sums to at most r2, in x, y, z order.
  const float margin = 1.0e-3f * cell_m_;
  auto gaps = [this, margin](float v, std::int32_t first, std::int32_t n, float* out_g2) {
    for (std::int32_t k = 0; k < n; ++k) {
      const float a0 = static_cast<float>(first + k) * cell_m_;
      const float g = v < a0 ? a0 - v : (v > a0 + cell_m_ ? v - a0 - cell_m_ : 0.0f);
      const float s = g > margin ? g - margin : 0.0f;
      out_g2[k] = s * s;
    }
  };
  // Not a scan: each axis spans 0..kMaxAxisCells cells.
  const std::int32_t nx = hi.x - lo.x + 1, ny = hi.y - lo.y + 1, nz = hi.z - lo.z + 1;
  float gx[kMaxAxisCells], gy[kMaxAxisCells], gz[kMaxAxisCells];
  gaps(p.x, lo.x, nx, gx);
  gaps(p.y, lo.y, ny, gy);
  gaps(p.z, lo.z, nz, gz);
  for (std::int32_t i = 0; i < nx && !more; ++i) {
    const std::int32_t x = lo.x + i;
    for (std::int32_t j = 0; j < ny && !more; ++j) {
      const std::int32_t y = lo.y + j;
      const float gxy = gx[i] + gy[j];
      if (gxy > r2) continue;
      // Dense mode: the cells of one (x, y) column are consecutive buckets.
      // (Only computed in dense mode, where it cannot overflow.)
      const std::int32_t column =
          dense_ ? ((x - lo_.x) * dims_.y + (y - lo_.y)) * dims_.z - lo_.z : 0;
      for (std::int32_t k = 0; k < nz && !more; ++k) {
        if (gxy + gz[k] > r2) continue;
        const std::int32_t z = lo.z + k;
        const CellKey key{static_cast<std::int16_t>(x), static_cast<std::int16_t>(y),
                          static_cast<std::int16_t>(z)};
        const std::int32_t bucket = dense_ ? column + z : bucket_of(x, y, z);
        for (std::uint16_t q = heads_[bucket]; q != kNoBlock; q = blocks_[q].next) {
          const Block& blk = blocks_[q];
          if (!dense_ && !(blk.cell == key)) continue;
          const Step st = step_d2(blk.x, blk.y, blk.z, px, py, pz);
          const std::uint32_t bits = lane_bits(st.d2[0] <= vr2, st.d2[1] <= vr2);
          if (!take(st, bits, blk.node, 0)) break;  // about half the blocks have hits: no test
        }
      }
    }
  }
  if (truncated != nullptr) *truncated = more;
  if (nearest != nullptr) {
    *nearest = count != 0 && !more && out_d2 != nullptr ? closest_hit(out, out_d2, count)
                                                        : this->nearest(p);
  }
  return count;
}

NodeIndex NodeGrid::first_slot_at(const Vec3f& p, float d2) const {
  // A step holds a slot at the least distance exactly when one of its lane minima equals it
  // (the minimum of two values is one of them), so the first such step holds the lowest slot.
  const std::uint32_t n = padded(tree_->slot_count());
  const F4 v = splat4(d2);
  for (std::uint32_t i = 0; i < n; i += kStep) {
    if (!any_lane(load4(step_min_ + i / 2) == v)) continue;
    const Step s = step_d2(x_ + i, y_ + i, z_ + i, splat4(p.x), splat4(p.y), splat4(p.z));
    return static_cast<NodeIndex>(i + lowest_bit(lane_bits(s.d2[0] == v, s.d2[1] == v)));
  }
  return kNoNode;
}

bool NodeGrid::others_near(const Vec3f& p, NodeIndex nearest, float d2) const {
  if (!has_scan_of(p) || !(d2 >= 0.0f)) return true;
  // As in first_slot_at: a lane minimum is within d2 exactly when one of its two slots is, and
  // the nearest's own step is computed again to tell it from its neighbours in the step.
  const F4 v = splat4(d2);
  for (std::uint32_t step = 0; step < memo_->steps; ++step) {
    if (!any_lane(load4(step_min_ + step * kLanes) <= v)) continue;
    const std::uint32_t i = step * kStep;
    if (nearest < i || nearest >= i + kStep) return true;
    const Step s = step_d2(x_ + i, y_ + i, z_ + i, splat4(p.x), splat4(p.y), splat4(p.z));
    const std::uint32_t others = lane_bits(s.d2[0] <= v, s.d2[1] <= v) & ~(1u << (nearest - i));
    if (others != 0) return true;
  }
  return false;
}

NodeIndex NodeGrid::nearest_by_scan(const Vec3f& p) const {
  // Per lane the smallest squared distance and the first slot that has it (strict <), in one
  // pass; then the lowest slot among the lanes holding the overall minimum (min is exact in
  // any order, so this is the scalar "first minimum").
  const std::uint32_t n = padded(tree_->slot_count());
  const F4 px = splat4(p.x), py = splat4(p.y), pz = splat4(p.z);
  F4 best[2] = {splat4(INFINITY), splat4(INFINITY)};
  I4 best_i[2] = {I4{-1, -1, -1, -1}, I4{-1, -1, -1, -1}};
  I4 at[2] = {I4{0, 1, 2, 3}, I4{4, 5, 6, 7}};
  const I4 step = I4{kStep, kStep, kStep, kStep};
  for (std::uint32_t i = 0; i < n; i += kStep) {
    const Step s = step_d2(x_ + i, y_ + i, z_ + i, px, py, pz);
    for (std::uint32_t h = 0; h < 2; ++h) {
      const I4 closer = s.d2[h] < best[h];
      best[h] = select4(closer, s.d2[h], best[h]);
      best_i[h] = (closer & at[h]) | (~closer & best_i[h]);
      at[h] += step;
    }
  }
  float best_d2 = INFINITY;
  std::int32_t slot = -1;
  for (std::uint32_t h = 0; h < 2; ++h) {
    for (std::uint32_t k = 0; k < kLanes; ++k) {
      if (best[h][k] < best_d2 || (best[h][k] == best_d2 && best_i[h][k] < slot)) {
        best_d2 = best[h][k];
        slot = best_i[h][k];
      }
    }
  }
  if (!(best_d2 < INFINITY)) return kNoNode;
  return static_cast<NodeIndex>(slot);
}

NodeIndex NodeGrid::nearest(const Vec3f& p) const {
  if (tree_->slot_count() <= kScanNearestSlots) return nearest_by_scan(p);
  NodeIndex best = kNoNode;
  float best_d2 = INFINITY;
  const std::uint32_t budget = tree_->slot_count() / kScanNodesPerCell;
  const Cell c = cell_of(p);
  // Distance from p to its own cell's faces, in cells: the ring search's safe radius grows
  // from the smallest of these by one cell per ring.
  const float fx = p.x * inv_cell_ - static_cast<float>(c.x);
  const float fy = p.y * inv_cell_ - static_cast<float>(c.y);
  const float fz = p.z * inv_cell_ - static_cast<float>(c.z);
  float inner = min2(min2(min2(fx, 1.0f - fx), min2(fy, 1.0f - fy)), min2(fz, 1.0f - fz));
  inner = inner < 0.0f ? 0.0f : inner;
  const F4 px = splat4(p.x), py = splat4(p.y), pz = splat4(p.z);
  std::uint32_t cells_visited = 0;
  for (std::int32_t ring = 0;; ++ring) {
    const std::uint32_t side = static_cast<std::uint32_t>(2 * ring + 1);
    const std::uint32_t ring_cells =
        ring == 0 ? 1u : side * side * side - (side - 2) * (side - 2) * (side - 2);
    // A scan is cheaper from here (or the ring is too wide for the gap tables).
    if (cells_visited + ring_cells > budget || 2 * ring + 1 > kMaxRingSide) break;
    // Squared gaps from p to the cells at each offset, per axis (index: offset + ring).
    float gx[kMaxRingSide], gy[kMaxRingSide], gz[kMaxRingSide];
    for (std::int32_t d = -ring; d <= ring; ++d) {
      gx[d + ring] = gap2(p.x, c.x + d);
      gy[d + ring] = gap2(p.y, c.y + d);
      gz[d + ring] = gap2(p.z, c.z + d);
    }
    for (std::int32_t dx = -ring; dx <= ring; ++dx) {
      const float gap_x = gx[dx + ring];
      if (gap_x > best_d2) continue;
      for (std::int32_t dy = -ring; dy <= ring; ++dy) {
        const float gxy = gap_x + gy[dy + ring];
        if (gxy > best_d2) continue;
        const bool on_shell = dx == -ring || dx == ring || dy == -ring || dy == ring;
        const std::int32_t step = on_shell ? 1 : 2 * ring;
        for (std::int32_t dz = -ring; dz <= ring; dz += step) {
          if (gxy + gz[dz + ring] > best_d2) continue;  // cannot hold a closer node
          const std::int32_t bucket = bucket_of(c.x + dx, c.y + dy, c.z + dz);
          if (bucket < 0) continue;
          const CellKey key{static_cast<std::int16_t>(c.x + dx),
                            static_cast<std::int16_t>(c.y + dy),
                            static_cast<std::int16_t>(c.z + dz)};
          for (std::uint16_t k = heads_[bucket]; k != kNoBlock; k = blocks_[k].next) {
            const Block& blk = blocks_[k];
            if (!dense_ && !(blk.cell == key)) continue;
            const Step s = step_d2(blk.x, blk.y, blk.z, px, py, pz);
            const F4 vb = splat4(best_d2);
            // Empty slots (+inf, kNoNode) never win: not closer, and no lower index on a tie.
            for (std::uint32_t bits = lane_bits(s.d2[0] <= vb, s.d2[1] <= vb); bits != 0;
                 bits &= bits - 1) {
              const std::uint32_t j = lowest_bit(bits);
              const float d2 = s.at(j);
              if (d2 < best_d2 || (d2 == best_d2 && blk.node[j] < best)) {
                best_d2 = d2;
                best = blk.node[j];
              }
            }
          }
        }
      }
    }
    cells_visited += ring_cells;
    // Every node outside rings 0..ring is at least this far from p (shrunk a little so that
    // rounding never ends the search early).
    const float safe = (static_cast<float>(ring) + inner) * cell_m_ * 0.999f;
    if (best != kNoNode && best_d2 < safe * safe) return best;
  }
  return nearest_by_scan(p);  // exact, with the same tie rule
}

}  // namespace revisit::plan
