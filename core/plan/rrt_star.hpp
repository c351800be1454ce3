#pragma once
#include <cstddef>
#include <cstdint>

#include "core/common/memory_arena.hpp"
#include "core/common/rng.hpp"
#include "core/common/status.hpp"
#include "core/plan/edge_checker.hpp"
#include "core/plan/node_grid.hpp"
#include "core/plan/node_tree.hpp"
#include "core/plan/planner_config.hpp"

namespace revisit::plan {

// RRT* with a fixed connection radius over a fixed-capacity arena (see NodeTree) and a
// uniform neighbour grid (NodeGrid). One iteration: sample (caller's Rng), steer from the
// nearest node by at most the extension range, check nearest -> new, choose the cheapest
// collision-free parent among the neighbours within the radius (lazily, in order of cost),
// insert, then rewire neighbours through the added node and propagate cost changes down their
// subtrees. On a full arena a random leaf that is neither the root, the chosen parent nor the
// protected node is pruned first (RRT*-FN), so the protected branch always survives.
// Work per iteration is bounded by max_neighbours edge checks plus O(capacity) tree and grid
// work. Same config, checker answers and Rng seed give the same tree.
class RrtStar {
 public:
  static std::size_t required_bytes(const PlannerConfig& config);
  static bool config_valid(const PlannerConfig& config);

  // Takes all memory from the arena. kInvalidArgument for a bad config or null checker,
  // kCapacity when the arena is too small.
  Status init(const PlannerConfig& config, MemoryArena& arena, EdgeChecker* checker);
  // New tree with a single root; kOutOfBounds if the root is outside the planning bounds.
  Status reset(const Vec3f& root_position, float yaw_rad = 0.0f);
  // Swaps the collision checker (e.g. after the map changed); null is refused.
  Status set_checker(EdgeChecker* checker);

  // One RRT* iteration sampling around the root. *added (if given) receives the added node or
  // kNoNode. kOk also when the sample was rejected; kCapacity when the arena is full and no leaf
  // can be pruned.
  Status iterate(Rng& rng, NodeIndex* added = nullptr);
  // Runs `iterations` iterations (stops early on kCapacity).
  Status grow(Rng& rng, std::uint32_t iterations);
  // Iterates until the tree has target_nodes nodes or max_iterations were spent.
  Status grow_to(Rng& rng, std::uint32_t target_nodes, std::uint32_t max_iterations);

  // Receding horizon: keeps the chain new_root -> ... -> branch_end (new_root an ancestor of
  // branch_end), drops every other node, makes new_root the root (cost 0) and re-checks the
  // kept edges against the current checker, cutting the chain at the first blocked edge.
  // *kept_end receives the last node kept. The protected node becomes *kept_end.
  Status reroot(NodeIndex new_root, NodeIndex branch_end, NodeIndex* kept_end = nullptr);

  // Goal-biased search from the current tree (grows it, keeps what exists). kOk with the
  // cheapest node within tolerance of the goal in *reached, or kNotFound after max_iterations.
  // The goal is sampled (with probability goal_bias) only until some node reaches it.
  Status find_path(const GoalQuery& query, Rng& rng, NodeIndex* reached);
  // The same search one iteration at a time (so a caller can spread it over control cycles):
  // begin, then up to max_iterations steps (step says kNotFound once they are spent, or when
  // stop_at_first and the goal was reached), then finish for the result (O(slots)).
  Status begin_goal_search(const GoalQuery& query);
  Status goal_search_step(Rng& rng, NodeIndex* added = nullptr);
  Status finish_goal_search(NodeIndex* reached);
  // Cheapest live node within tolerance_m of goal, or kNoNode (O(slots)).
  NodeIndex best_node_near(const Vec3f& goal, float tolerance_m) const;

  // Branch root -> node into out (root first); returns the count, 0 if it does not fit.
  std::uint32_t branch(NodeIndex node, NodeIndex* out, std::uint32_t capacity) const {
    return tree_.branch(node, out, capacity);
  }

  // The node whose branch pruning never touches (the explorer's best node). kNoNode: none.
  Status set_protected(NodeIndex node);
  NodeIndex protected_node() const { return protected_; }

  // Explorer-owned per-node data; the planner never reads it.
  Status set_gain(NodeIndex node, float gain);
  Status set_score(NodeIndex node, float score);
  Status set_yaw(NodeIndex node, float yaw_rad);

  const NodeTree& tree() const { return tree_; }
  const NodeGrid& grid() const { return grid_; }
  const PlannerConfig& config() const { return config_; }
  const PlannerStats& stats() const { return stats_; }
  void reset_stats() { stats_ = PlannerStats{}; }

 private:
  enum : std::uint8_t { kUnchecked = 0, kValid = 1, kBlocked = 2, kGone = 3 };

  Status iterate_in(const Aabb& box, const Vec3f* goal, float goal_bias, Rng& rng,
                    NodeIndex* added);
  Vec3f sample(const Aabb& box, Rng& rng) const;
  Aabb root_sampling_box() const;
  bool edge_free(const Vec3f& a, const Vec3f& b);
  // Frees a random prunable leaf; false if none exists.
  bool prune_leaf(Rng& rng, NodeIndex keep);
  void rebuild_grid();

  PlannerConfig config_;
  EdgeChecker* checker_ = nullptr;
  NodeTree tree_;
  NodeGrid grid_;
  // Per-iteration scratch, max_neighbours + 1 entries each.
  NodeIndex* nb_ = nullptr;
  float* nb_cost_ = nullptr;  // cost through the neighbour
  float* nb_dist_ = nullptr;  // neighbour <-> added node
  std::uint8_t* nb_state_ = nullptr;
  std::uint16_t* order_ = nullptr;
  NodeIndex protected_ = kNoNode;
  PlannerStats stats_;
  // Goal search in progress.
  GoalQuery goal_query_;
  Aabb goal_box_;
  NodeIndex goal_best_ = kNoNode;
  std::uint32_t goal_steps_ = 0;
  bool goal_active_ = false;
};

}  // namespace revisit::plan
