#pragma once
#include <cstddef>
#include <cstdint>

#include "core/common/memory_arena.hpp"
#include "core/common/status.hpp"
#include "core/plan/node_tree.hpp"

namespace revisit::plan {

// Fixed-capacity uniform grid over tree nodes for radius and nearest queries. Space is cut into
// cubic cells of `cell_m`; a cell's integer coordinates are hashed into a fixed table of
// buckets (a power of two, never resized), and each bucket chains its nodes through
// Node::grid_next/grid_prev, so insert and remove are O(1). Cells that share a bucket only make
// a query scan a few extra nodes; results are exact.
class NodeGrid {
 public:
  static std::size_t required_bytes(std::uint32_t bucket_count);
  // bucket_count: a power of two in [1, 2^20]; cell_m > 0 and finite.
  Status init(std::uint32_t bucket_count, float cell_m, NodeTree& tree, MemoryArena& arena);

  void clear();
  void insert(NodeIndex node);
  void remove(NodeIndex node);

  // Live nodes within radius_m of p (distance <= radius_m), written to out in bucket order.
  // Examines at most `capacity` hits; *truncated (if given) tells whether more were in range.
  // radius_m must be <= cell_m (then at most 8 cells are visited).
  std::uint32_t within(const Vec3f& p, float radius_m, NodeIndex* out, std::uint32_t capacity,
                       bool* truncated = nullptr) const;
  // The live node nearest to p (ties: lowest index), kNoNode for an empty tree. Searches rings
  // of cells outward while that is cheaper than a scan over all nodes, then scans: bounded by
  // O(tree slots) either way.
  NodeIndex nearest(const Vec3f& p) const;

  float cell_m() const { return cell_m_; }

 private:
  struct Cell {
    std::int32_t x, y, z;
  };
  Cell cell_of(const Vec3f& p) const;
  std::uint32_t bucket_of(const Cell& c) const;
  void scan_bucket(std::uint32_t bucket, const Vec3f& p, NodeIndex* best, float* best_d2) const;

  NodeTree* tree_ = nullptr;
  NodeIndex* heads_ = nullptr;
  std::uint32_t bucket_count_ = 0;
  float cell_m_ = 1.0f;
  float inv_cell_ = 1.0f;
};

}  // namespace revisit::plan
