#pragma once
#include <cstddef>
#include <cstdint>

#include "core/common/memory_arena.hpp"
#include "core/common/status.hpp"
#include "core/plan/node_tree.hpp"

namespace revisit::plan {

// Fixed-capacity uniform grid over tree nodes for radius and nearest queries. Space is cut into
// cubic cells of `cell_m` (a fraction of the connection radius). When the cells covering the
// given bounds fit in `bucket_count`, each cell is its own bucket (dense mode); otherwise cell
// coordinates are hashed into the fixed table (never resized) and each node's cell is kept so
// that nodes of other cells sharing a bucket are skipped. Buckets chain nodes through compact
// per-node arrays (position copy, links, cell) owned by the grid, so queries walk a few
// cache-friendly arrays instead of the tree's nodes. Insert and remove are O(1); results are
// exact. Nodes must lie inside the bounds given at init. Small trees are scanned instead (a
// vectorised pass over the position arrays beats visiting mostly empty cells).
class NodeGrid {
 public:
  static constexpr float kMaxCellCoord = 32000.0f;

  static std::size_t required_bytes(std::uint32_t node_capacity, std::uint32_t bucket_count);
  // bucket_count: a power of two in [1, 2^20]; cell_m > 0; the bounds' cell coordinates must
  // fit in int16 (|coordinate| / cell_m < 32000).
  Status init(std::uint32_t bucket_count, float cell_m, const Aabb& bounds, NodeTree& tree,
              MemoryArena& arena);

  void clear();
  void insert(NodeIndex node);
  void remove(NodeIndex node);

  // Live nodes within radius_m of p (distance <= radius_m), in cell order, with their squared
  // distances in out_d2 (if given). Keeps at most `capacity`; *truncated (if given) tells
  // whether more were in range. Visits the cells that intersect the ball.
  std::uint32_t within(const Vec3f& p, float radius_m, NodeIndex* out, float* out_d2,
                       std::uint32_t capacity, bool* truncated = nullptr) const;
  // The live node nearest to p (ties: lowest index), kNoNode for an empty tree. Searches rings
  // of cells outward, skipping cells farther than the best so far, while that is cheaper than
  // a scan over all nodes, then scans: bounded by O(tree slots) either way.
  NodeIndex nearest(const Vec3f& p) const;

  float cell_m() const { return cell_m_; }
  bool dense() const { return dense_; }

 private:
  struct Cell {
    std::int32_t x, y, z;
  };
  Cell cell_of(const Vec3f& p) const;
  // Bucket of a cell, or -1 for a cell outside the dense extent (it holds no nodes).
  std::int32_t bucket_of(std::int32_t x, std::int32_t y, std::int32_t z) const;
  bool in_cell(NodeIndex i, std::int32_t x, std::int32_t y, std::int32_t z) const {
    return dense_ || (cell_[i].x == x && cell_[i].y == y && cell_[i].z == z);
  }
  float gap2(float v, std::int32_t k) const;
  float d2_of(NodeIndex i, const Vec3f& p) const {
    const float dx = x_[i] - p.x, dy = y_[i] - p.y, dz = z_[i] - p.z;
    return dx * dx + dy * dy + dz * dz;
  }
  NodeIndex nearest_by_scan(const Vec3f& p) const;

  // Cost model for choosing between cells and a scan (measured on x86-64; only speed depends
  // on them, never results): one cell visit ~ this many slot distances.
  static constexpr std::uint32_t kScanNodesPerCell = 16;
  static constexpr std::uint32_t kScanNearestSlots = 512;

  struct CellKey {
    std::int16_t x, y, z;
  };
  NodeTree* tree_ = nullptr;
  NodeIndex* heads_ = nullptr;
  // Per node slot (padded to whole vectors), positions as separate arrays so that scans
  // vectorise; +inf for a slot not in the grid, so that scans need no liveness test.
  float* x_ = nullptr;
  float* y_ = nullptr;
  float* z_ = nullptr;
  NodeIndex* next_ = nullptr;
  NodeIndex* prev_ = nullptr;
  CellKey* cell_ = nullptr;
  std::uint32_t bucket_count_ = 0;
  float cell_m_ = 1.0f;
  float inv_cell_ = 1.0f;
  bool dense_ = false;
  Cell lo_{0, 0, 0};    // dense extent: first cell
  Cell dims_{0, 0, 0};  // dense extent: cells per axis
};

}  // namespace revisit::plan
