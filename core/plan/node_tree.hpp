#pragma once
#include <cstddef>
#include <cstdint>

#include "core/common/memory_arena.hpp"
#include "core/common/status.hpp"
#include "core/plan/plan_types.hpp"

namespace revisit::plan {

// One tree node. The planner owns position, parent/child links and costs; gain, score and yaw
// are the explorer's to write (the planner clears them on insertion and never reads them).
struct Node {
  Vec3f position;
  float yaw_rad = 0.0f;
  float cost_m = 0.0f;  // path length root -> node, always parent.cost_m + edge_m
  float edge_m = 0.0f;  // length of the edge from the parent (0 at the root)
  float gain = 0.0f;    // explorer's cached information gain (valid if kGainCached)
  float score = 0.0f;   // explorer's cached score
  NodeIndex parent = kNoNode;
  NodeIndex first_child = kNoNode;
  NodeIndex next_sibling = kNoNode;  // also the free-list link of a free slot
  NodeIndex prev_sibling = kNoNode;
  std::uint8_t flags = 0;

  static constexpr std::uint8_t kInUse = 1u << 0;
  static constexpr std::uint8_t kGainCached = 1u << 1;  // set by the explorer
  static constexpr std::uint8_t kMark = 1u << 2;        // scratch bit for tree operations
};

// A rooted tree of nodes in a fixed-capacity arena taken at init. Indices are stable while a
// node lives; freed slots are reused (LIFO). Every operation is bounded by the capacity and
// never allocates. Invariant: for every non-root node, cost_m == parent.cost_m + edge_m and
// edge_m == distance(parent.position, position), computed with the same float operations.
class NodeTree {
 public:
  static std::size_t required_bytes(std::uint32_t capacity);
  // capacity in [1, kMaxNodes].
  Status init(std::uint32_t capacity, MemoryArena& arena);

  void clear();
  // Clears the tree and makes a single root. kNotInitialised before init().
  Status reset(const Vec3f& root_position, float yaw_rad);
  // A fresh leaf under `parent`; kNoNode when the arena is full or parent is not a live node.
  NodeIndex add_leaf(NodeIndex parent, const Vec3f& position);
  // Frees a live, childless, non-root node. kInvalidArgument otherwise (tree unchanged).
  Status remove_leaf(NodeIndex node);
  // Moves `node` (with its subtree) under `new_parent` and updates the subtree's costs.
  // kInvalidArgument if that would make a cycle or an index is not live (tree unchanged).
  Status reparent(NodeIndex node, NodeIndex new_parent);
  // reparent() without the O(depth) cycle test, for callers that know new_parent is not in
  // node's subtree (RRT* rewiring: a descendant never has a lower cost than its ancestor).
  void reparent_acyclic(NodeIndex node, NodeIndex new_parent);
  // Recomputes cost_m over the subtree of `node` from its parent's cost (iterative, no stack).
  void propagate_costs(NodeIndex node);

  // Keeps only the chain new_root -> ... -> branch_end (new_root must be branch_end or one of
  // its ancestors), frees every other node, makes new_root the root with cost 0 and recomputes
  // the costs along the chain. Indices of kept nodes do not change.
  Status keep_branch(NodeIndex new_root, NodeIndex branch_end);
  // Frees `node`'s subtree including `node` (not the root).
  Status remove_subtree(NodeIndex node);

  // Writes the branch root -> node into out (root first); returns its length, or 0 if node is
  // not live or the branch is longer than `capacity`.
  std::uint32_t branch(NodeIndex node, NodeIndex* out, std::uint32_t capacity) const;
  // True if `ancestor` is on the branch root -> node (a node is its own ancestor).
  bool is_ancestor(NodeIndex ancestor, NodeIndex node) const;
  std::uint32_t depth(NodeIndex node) const;

  // Pre-order walk from the root (every parent before its children, e.g. for score
  // recursion): for (i = root(); i != kNoNode; i = preorder_next(i)). O(1) amortised, no stack.
  NodeIndex preorder_next(NodeIndex node) const;

  // Iteration: for (i = 0; i < slot_count(); ++i) if (live(i)) ... ; children through
  // node(i).first_child / next_sibling.
  bool live(NodeIndex i) const { return i < high_water_ && (nodes_[i].flags & Node::kInUse) != 0; }
  const Node& node(NodeIndex i) const { return nodes_[i]; }
  Node& node(NodeIndex i) { return nodes_[i]; }
  Node* nodes() { return nodes_; }
  const Node* nodes() const { return nodes_; }
  NodeIndex root() const { return root_; }
  std::uint32_t size() const { return size_; }
  std::uint32_t capacity() const { return capacity_; }
  std::uint32_t slot_count() const { return high_water_; }
  bool full() const { return size_ == capacity_; }
  bool initialised() const { return nodes_ != nullptr; }

 private:
  void unlink_from_parent(NodeIndex node);
  void link_under(NodeIndex node, NodeIndex parent);
  void free_slot(NodeIndex node);
  NodeIndex take_slot();

  Node* nodes_ = nullptr;
  std::uint32_t capacity_ = 0;
  std::uint32_t high_water_ = 0;
  std::uint32_t size_ = 0;
  NodeIndex free_head_ = kNoNode;
  NodeIndex root_ = kNoNode;
};

}  // namespace revisit::plan
