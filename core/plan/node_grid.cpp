#include "core/plan/node_grid.hpp"

#include <cmath>

namespace revisit::plan {
namespace {

// Cell coordinates far outside any map are clamped, which keeps the int conversion defined.
std::int32_t cell_coord(float v) {
  const float f = std::floor(v);
  if (!(f > -1.0e9f)) return -1000000000;
  if (f > 1.0e9f) return 1000000000;
  return static_cast<std::int32_t>(f);
}

}  // namespace

std::size_t NodeGrid::required_bytes(std::uint32_t bucket_count) {
  return static_cast<std::size_t>(bucket_count) * sizeof(NodeIndex) + alignof(NodeIndex);
}

Status NodeGrid::init(std::uint32_t bucket_count, float cell_m, NodeTree& tree,
                      MemoryArena& arena) {
  if (bucket_count == 0 || bucket_count > (1u << 20) || (bucket_count & (bucket_count - 1)) != 0 ||
      !(cell_m > 0.0f) || !std::isfinite(cell_m)) {
    return Status::kInvalidArgument;
  }
  NodeIndex* heads = arena.take_array<NodeIndex>(bucket_count);
  if (heads == nullptr) return Status::kCapacity;
  heads_ = heads;
  bucket_count_ = bucket_count;
  cell_m_ = cell_m;
  inv_cell_ = 1.0f / cell_m;
  tree_ = &tree;
  clear();
  return Status::kOk;
}

void NodeGrid::clear() {
  for (std::uint32_t b = 0; b < bucket_count_; ++b) heads_[b] = kNoNode;
}

NodeGrid::Cell NodeGrid::cell_of(const Vec3f& p) const {
  return {cell_coord(p.x * inv_cell_), cell_coord(p.y * inv_cell_), cell_coord(p.z * inv_cell_)};
}

std::uint32_t NodeGrid::bucket_of(const Cell& c) const {
  const std::uint32_t h = static_cast<std::uint32_t>(c.x) * 73856093u ^
                          static_cast<std::uint32_t>(c.y) * 19349663u ^
                          static_cast<std::uint32_t>(c.z) * 83492791u;
  return (h ^ (h >> 15)) & (bucket_count_ - 1);
}

void NodeGrid::insert(NodeIndex node) {
  Node* nodes = tree_->nodes();
  const std::uint32_t b = bucket_of(cell_of(nodes[node].position));
  nodes[node].grid_prev = kNoNode;
  nodes[node].grid_next = heads_[b];
  if (heads_[b] != kNoNode) nodes[heads_[b]].grid_prev = node;
  heads_[b] = node;
}

void NodeGrid::remove(NodeIndex node) {
  Node* nodes = tree_->nodes();
  Node& n = nodes[node];
  if (n.grid_prev != kNoNode) {
    nodes[n.grid_prev].grid_next = n.grid_next;
  } else {
    const std::uint32_t b = bucket_of(cell_of(n.position));
    if (heads_[b] == node) heads_[b] = n.grid_next;
  }
  if (n.grid_next != kNoNode) nodes[n.grid_next].grid_prev = n.grid_prev;
  n.grid_next = kNoNode;
  n.grid_prev = kNoNode;
}

std::uint32_t NodeGrid::within(const Vec3f& p, float radius_m, NodeIndex* out,
                               std::uint32_t capacity, bool* truncated) const {
  const Node* nodes = tree_->nodes();
  const float r2 = radius_m * radius_m;
  const Cell lo = cell_of({p.x - radius_m, p.y - radius_m, p.z - radius_m});
  const Cell hi = cell_of({p.x + radius_m, p.y + radius_m, p.z + radius_m});
  std::uint32_t seen[27];
  std::uint32_t seen_count = 0;
  std::uint32_t count = 0;
  bool more = false;
  for (std::int32_t x = lo.x; x <= hi.x && x <= lo.x + 2; ++x) {
    for (std::int32_t y = lo.y; y <= hi.y && y <= lo.y + 2; ++y) {
      for (std::int32_t z = lo.z; z <= hi.z && z <= lo.z + 2; ++z) {
        const std::uint32_t b = bucket_of({x, y, z});
        bool dup = false;
        for (std::uint32_t k = 0; k < seen_count; ++k) dup = dup || seen[k] == b;
        if (dup) continue;
        seen[seen_count++] = b;
        for (NodeIndex i = heads_[b]; i != kNoNode; i = nodes[i].grid_next) {
          if (squared_norm(nodes[i].position - p) > r2) continue;
          if (count == capacity) {
            more = true;
            break;
          }
          out[count++] = i;
        }
      }
    }
  }
  if (truncated != nullptr) *truncated = more;
  return count;
}

void NodeGrid::scan_bucket(std::uint32_t bucket, const Vec3f& p, NodeIndex* best,
                           float* best_d2) const {
  const Node* nodes = tree_->nodes();
  for (NodeIndex i = heads_[bucket]; i != kNoNode; i = nodes[i].grid_next) {
    const float d2 = squared_norm(nodes[i].position - p);
    if (d2 < *best_d2 || (d2 == *best_d2 && i < *best)) {
      *best_d2 = d2;
      *best = i;
    }
  }
}

NodeIndex NodeGrid::nearest(const Vec3f& p) const {
  NodeIndex best = kNoNode;
  float best_d2 = INFINITY;
  const std::uint32_t budget = tree_->size();
  const Cell c = cell_of(p);
  std::uint32_t cells_visited = 0;
  for (std::int32_t ring = 0;; ++ring) {
    // Every node outside rings 0..ring is farther than ring * cell_m from p.
    const std::uint32_t side = static_cast<std::uint32_t>(2 * ring + 1);
    const std::uint32_t ring_cells =
        ring == 0 ? 1u : side * side * side - (side - 2) * (side - 2) * (side - 2);
    if (cells_visited + ring_cells > budget) break;  // a scan is cheaper from here
    for (std::int32_t dx = -ring; dx <= ring; ++dx) {
      for (std::int32_t dy = -ring; dy <= ring; ++dy) {
        const bool x_or_y_on_shell = dx == -ring || dx == ring || dy == -ring || dy == ring;
        const std::int32_t step = x_or_y_on_shell ? 1 : 2 * ring;
        for (std::int32_t dz = -ring; dz <= ring; dz += (step == 0 ? 1 : step)) {
          scan_bucket(bucket_of({c.x + dx, c.y + dy, c.z + dz}), p, &best, &best_d2);
        }
      }
    }
    cells_visited += ring_cells;
    const float reach = static_cast<float>(ring) * cell_m_;
    if (best != kNoNode && best_d2 <= reach * reach) return best;
  }
  // Full scan over the slots: exact, with the same tie rule.
  const Node* nodes = tree_->nodes();
  best = kNoNode;
  best_d2 = INFINITY;
  for (std::uint32_t s = 0; s < tree_->slot_count(); ++s) {
    const NodeIndex i = static_cast<NodeIndex>(s);
    if (!tree_->live(i)) continue;
    const float d2 = squared_norm(nodes[i].position - p);
    if (d2 < best_d2) {
      best_d2 = d2;
      best = i;
    }
  }
  return best;
}

}  // namespace revisit::plan
