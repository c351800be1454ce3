#include "core/plan/node_grid.hpp"

#include <cmath>
#include <cstring>

namespace revisit::plan {
namespace {

// Clamped so that conversions stay defined for any input; init() refuses bounds where the
// clamp could matter.
std::int32_t cell_coord(float v, float limit) {
  const float f = std::floor(v);
  if (!(f > -limit)) return -static_cast<std::int32_t>(limit);
  if (f > limit) return static_cast<std::int32_t>(limit);
  return static_cast<std::int32_t>(f);
}

float min2(float a, float b) { return a < b ? a : b; }

// Four-lane vectors (GNU vector extensions: SSE on x86-64, NEON on aarch64, lowered to scalar
// code on the Cortex-M7) for the scans over the position arrays. The float operations per lane
// are exactly the scalar ones (no contraction, see the compile options), so scans give the
// same bits as d2_of().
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
// padded to whole steps; the padding holds +inf like an empty slot.
constexpr std::uint32_t kStep = 2 * kLanes;
std::uint32_t padded(std::uint32_t n) { return (n + kStep - 1) / kStep * kStep; }

F4 select4(I4 mask, F4 a, F4 b) {
  return reinterpret_cast<F4>((mask & reinterpret_cast<I4>(a)) | (~mask & reinterpret_cast<I4>(b)));
}

}  // namespace

std::size_t NodeGrid::required_bytes(std::uint32_t node_capacity, std::uint32_t bucket_count) {
  const std::size_t n = padded(node_capacity);
  return static_cast<std::size_t>(bucket_count) * sizeof(NodeIndex) + 3 * n * sizeof(float) +
         2 * n * sizeof(NodeIndex) + n * sizeof(CellKey) + 8 * 16;
}

Status NodeGrid::init(std::uint32_t bucket_count, float cell_m, const Aabb& bounds, NodeTree& tree,
                      MemoryArena& arena) {
  if (bucket_count == 0 || bucket_count > (1u << 20) || (bucket_count & (bucket_count - 1)) != 0 ||
      !(cell_m > 0.0f) || !std::isfinite(cell_m) || !tree.initialised() || !bounds.valid() ||
      !is_finite(bounds.min) || !is_finite(bounds.max)) {
    return Status::kInvalidArgument;
  }
  const float limit = (kMaxCellCoord - 1000.0f) * cell_m;
  if (std::fabs(bounds.min.x) > limit || std::fabs(bounds.min.y) > limit ||
      std::fabs(bounds.min.z) > limit || std::fabs(bounds.max.x) > limit ||
      std::fabs(bounds.max.y) > limit || std::fabs(bounds.max.z) > limit) {
    return Status::kInvalidArgument;
  }
  const std::uint32_t n = padded(tree.capacity());
  NodeIndex* heads = arena.take_array<NodeIndex>(bucket_count);
  float* xs = arena.take_array<float>(n);
  float* ys = arena.take_array<float>(n);
  float* zs = arena.take_array<float>(n);
  NodeIndex* next = arena.take_array<NodeIndex>(n);
  NodeIndex* prev = arena.take_array<NodeIndex>(n);
  CellKey* cell = arena.take_array<CellKey>(n);
  if (heads == nullptr || xs == nullptr || ys == nullptr || zs == nullptr || next == nullptr ||
      prev == nullptr || cell == nullptr) {
    return Status::kCapacity;
  }
  heads_ = heads, x_ = xs, y_ = ys, z_ = zs;
  next_ = next, prev_ = prev, cell_ = cell;
  bucket_count_ = bucket_count;
  cell_m_ = cell_m;
  inv_cell_ = 1.0f / cell_m;
  tree_ = &tree;
  dense_ = false;
  const Cell lo = cell_of(bounds.min);
  const Cell hi = cell_of(bounds.max);
  const std::uint64_t cells = static_cast<std::uint64_t>(hi.x - lo.x + 1) *
                              static_cast<std::uint64_t>(hi.y - lo.y + 1) *
                              static_cast<std::uint64_t>(hi.z - lo.z + 1);
  if (cells <= bucket_count) {
    dense_ = true;
    lo_ = lo;
    dims_ = {hi.x - lo.x + 1, hi.y - lo.y + 1, hi.z - lo.z + 1};
  }
  clear();
  return Status::kOk;
}

void NodeGrid::clear() {
  for (std::uint32_t b = 0; b < bucket_count_; ++b) heads_[b] = kNoNode;
  for (std::uint32_t i = 0; i < padded(tree_->capacity()); ++i) x_[i] = y_[i] = z_[i] = INFINITY;
}

NodeGrid::Cell NodeGrid::cell_of(const Vec3f& p) const {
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

void NodeGrid::insert(NodeIndex node) {
  const Vec3f p = tree_->node(node).position;
  Cell c = cell_of(p);
  if (dense_) {  // keep misplaced nodes in the extent (nodes are meant to be inside the bounds)
    c.x = c.x < lo_.x ? lo_.x : (c.x >= lo_.x + dims_.x ? lo_.x + dims_.x - 1 : c.x);
    c.y = c.y < lo_.y ? lo_.y : (c.y >= lo_.y + dims_.y ? lo_.y + dims_.y - 1 : c.y);
    c.z = c.z < lo_.z ? lo_.z : (c.z >= lo_.z + dims_.z ? lo_.z + dims_.z - 1 : c.z);
  }
  x_[node] = p.x;
  y_[node] = p.y;
  z_[node] = p.z;
  cell_[node] = {static_cast<std::int16_t>(c.x), static_cast<std::int16_t>(c.y),
                 static_cast<std::int16_t>(c.z)};
  const std::int32_t b = bucket_of(c.x, c.y, c.z);
  prev_[node] = kNoNode;
  next_[node] = heads_[b];
  if (heads_[b] != kNoNode) prev_[heads_[b]] = node;
  heads_[b] = node;
}

void NodeGrid::remove(NodeIndex node) {
  if (prev_[node] != kNoNode) {
    next_[prev_[node]] = next_[node];
  } else {
    const std::int32_t b = bucket_of(cell_[node].x, cell_[node].y, cell_[node].z);
    if (b >= 0 && heads_[b] == node) heads_[b] = next_[node];
  }
  if (next_[node] != kNoNode) prev_[next_[node]] = prev_[node];
  next_[node] = kNoNode;
  prev_[node] = kNoNode;
  x_[node] = y_[node] = z_[node] = INFINITY;
}

float NodeGrid::gap2(float v, std::int32_t k) const {
  const float a = static_cast<float>(k) * cell_m_;
  const float g = v < a ? a - v : (v > a + cell_m_ ? v - a - cell_m_ : 0.0f);
  return g * g;
}

std::uint32_t NodeGrid::within(const Vec3f& p, float radius_m, NodeIndex* out, float* out_d2,
                               std::uint32_t capacity, bool* truncated) const {
  const float r2 = radius_m * radius_m;
  Cell lo = cell_of({p.x - radius_m, p.y - radius_m, p.z - radius_m});
  Cell hi = cell_of({p.x + radius_m, p.y + radius_m, p.z + radius_m});
  if (dense_) {  // cells outside the extent are empty
    lo = {lo.x > lo_.x ? lo.x : lo_.x, lo.y > lo_.y ? lo.y : lo_.y, lo.z > lo_.z ? lo.z : lo_.z};
    const Cell last{lo_.x + dims_.x - 1, lo_.y + dims_.y - 1, lo_.z + dims_.z - 1};
    hi = {hi.x < last.x ? hi.x : last.x, hi.y < last.y ? hi.y : last.y,
          hi.z < last.z ? hi.z : last.z};
  }
  std::uint32_t count = 0;
  bool more = false;
  const std::uint64_t cells = static_cast<std::uint64_t>(hi.x >= lo.x ? hi.x - lo.x + 1 : 0) *
                              static_cast<std::uint64_t>(hi.y >= lo.y ? hi.y - lo.y + 1 : 0) *
                              static_cast<std::uint64_t>(hi.z >= lo.z ? hi.z - lo.z + 1 : 0);
  // A cell visit costs about as much as scanning kScanNodesPerCell slots.
  if (tree_->slot_count() <= cells * kScanNodesPerCell) {
    // One pass over whole vectors; a vector with no slot in range (the common case) costs
    // one compare and one test.
    const std::uint32_t n = padded(tree_->slot_count());
    const F4 px = splat4(p.x), py = splat4(p.y), pz = splat4(p.z), vr2 = splat4(r2);
    for (std::uint32_t i = 0; i < n && !more; i += kStep) {
      const std::uint32_t j = i + kLanes;
      const F4 ax = load4(x_ + i) - px, ay = load4(y_ + i) - py, az = load4(z_ + i) - pz;
      const F4 bx = load4(x_ + j) - px, by = load4(y_ + j) - py, bz = load4(z_ + j) - pz;
      F4 d2[2] = {ax * ax + ay * ay + az * az, bx * bx + by * by + bz * bz};
      const I4 in[2] = {d2[0] <= vr2, d2[1] <= vr2};
      const I4 any = in[0] | in[1];
      if ((any[0] | any[1] | any[2] | any[3]) == 0) continue;
      for (std::uint32_t k = 0; k < kStep; ++k) {
        if (in[k / kLanes][k % kLanes] == 0) continue;
        if (count == capacity) {
          more = true;
          break;
        }
        if (out_d2 != nullptr) out_d2[count] = d2[k / kLanes][k % kLanes];
        out[count++] = static_cast<NodeIndex>(i + k);
      }
    }
    if (truncated != nullptr) *truncated = more;
    return count;
  }
  // Cells in range of the ball: per x column the y range, per (x, y) the z range, from what
  // is left of the radius (widened by a hair so that rounding never drops a cell).
  auto span = [this](float centre, float reach, std::int32_t lo_k, std::int32_t hi_k,
                     std::int32_t* first, std::int32_t* last) {
    const float widen = 1.0e-3f * cell_m_;
    const std::int32_t f = cell_coord((centre - reach - widen) * inv_cell_, kMaxCellCoord);
    const std::int32_t l = cell_coord((centre + reach + widen) * inv_cell_, kMaxCellCoord);
    *first = f > lo_k ? f : lo_k;
    *last = l < hi_k ? l : hi_k;
  };
  for (std::int32_t x = lo.x; x <= hi.x && !more; ++x) {
    const float gx = gap2(p.x, x);
    if (gx > r2) continue;
    std::int32_t y0, y1;
    span(p.y, std::sqrt(r2 - gx), lo.y, hi.y, &y0, &y1);
    for (std::int32_t y = y0; y <= y1 && !more; ++y) {
      const float gxy = gx + gap2(p.y, y);
      if (gxy > r2) continue;
      std::int32_t z0, z1;
      span(p.z, std::sqrt(r2 - gxy), lo.z, hi.z, &z0, &z1);
      // Dense mode: the cells of one (x, y) column are consecutive buckets (lo and hi were
      // clamped to the extent above).
      const std::int32_t column = ((x - lo_.x) * dims_.y + (y - lo_.y)) * dims_.z - lo_.z;
      for (std::int32_t z = z0; z <= z1 && !more; ++z) {
        const std::int32_t b = dense_ ? column + z : bucket_of(x, y, z);
        for (NodeIndex i = heads_[b]; i != kNoNode; i = next_[i]) {
          const float d2 = d2_of(i, p);
          if (d2 > r2 || !in_cell(i, x, y, z)) continue;
          if (count == capacity) {
            more = true;
            break;
          }
          if (out_d2 != nullptr) out_d2[count] = d2;
          out[count++] = i;
        }
      }
    }
  }
  if (truncated != nullptr) *truncated = more;
  return count;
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
    for (std::uint32_t h = 0; h < 2; ++h) {
      const std::uint32_t j = i + h * kLanes;
      const F4 dx = load4(x_ + j) - px, dy = load4(y_ + j) - py, dz = load4(z_ + j) - pz;
      const F4 d2 = dx * dx + dy * dy + dz * dz;
      const I4 closer = d2 < best[h];
      best[h] = select4(closer, d2, best[h]);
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
  std::uint32_t cells_visited = 0;
  for (std::int32_t ring = 0;; ++ring) {
    const std::uint32_t side = static_cast<std::uint32_t>(2 * ring + 1);
    const std::uint32_t ring_cells =
        ring == 0 ? 1u : side * side * side - (side - 2) * (side - 2) * (side - 2);
    if (cells_visited + ring_cells > budget) break;  // a scan is cheaper from here
    for (std::int32_t dx = -ring; dx <= ring; ++dx) {
      const float gx = gap2(p.x, c.x + dx);
      if (gx > best_d2) continue;
      for (std::int32_t dy = -ring; dy <= ring; ++dy) {
        const float gxy = gx + gap2(p.y, c.y + dy);
        if (gxy > best_d2) continue;
        const bool on_shell = dx == -ring || dx == ring || dy == -ring || dy == ring;
        const std::int32_t step = on_shell ? 1 : 2 * ring;
        for (std::int32_t dz = -ring; dz <= ring; dz += step) {
          if (gxy + gap2(p.z, c.z + dz) > best_d2) continue;  // cannot hold a closer node
          const std::int32_t b = bucket_of(c.x + dx, c.y + dy, c.z + dz);
          if (b < 0) continue;
          for (NodeIndex i = heads_[b]; i != kNoNode; i = next_[i]) {
            const float d2 = d2_of(i, p);
            if ((d2 < best_d2 || (d2 == best_d2 && i < best)) &&
                in_cell(i, c.x + dx, c.y + dy, c.z + dz)) {
              best_d2 = d2;
              best = i;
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
