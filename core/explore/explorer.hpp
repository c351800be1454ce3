#pragma once
#include <cstddef>
#include <cstdint>

#include "core/common/memory_arena.hpp"
#include "core/common/rng.hpp"
#include "core/common/status.hpp"
#include "core/explore/gain.hpp"
#include "core/explore/revisit_view.hpp"
#include "core/explore/voxel_source.hpp"
#include "core/plan/rrt_star.hpp"

namespace revisit::explore {

// Parameters of the receding-horizon next-best-view planner (thesis §2.3.1, §3.2.2-3.2.3).
struct ExplorerConfig {
  plan::PlannerConfig planner;  // RRT*: capacity, bounds, sampling region, extension range
  GainConfig gain;
  std::uint32_t nodes_per_replan = 450;            // tree size every replan grows to
  std::uint32_t max_iterations_per_replan = 4000;  // bound on RRT* iterations for that
  float lambda = 0.5f;                             // cost c(d) = exp(-λ d) per edge
  float min_score = 1.0e-3f;  // best score at or below this: nothing worth flying to
  // Goals that could not be reached: nodes within the radius of one get no gain (this session).
  std::uint32_t blacklist_capacity = 64;
  float blacklist_radius_m = 0.5f;
  // The way home (and to a revisit view): goal-biased RRT* from a fresh tree at the position.
  plan::GoalQuery home_query;
  // The view of the likeliest changes, flown to first in each session (off in the thesis).
  RevisitConfig revisit;
};

// What one replan decided.
struct ReplanResult {
  plan::NodeIndex target = plan::kNoNode;  // first node of the best branch: fly here next
  plan::NodeIndex best = plan::kNoNode;    // node with the best score
  plan::Vec3f target_position;
  float target_yaw_rad = 0.0f;
  float best_score = 0.0f;
  float best_gain = 0.0f;
  std::uint32_t nodes = 0;            // tree size after growing
  std::uint32_t gains_evaluated = 0;  // GainEvaluator calls in this replan
  std::uint32_t kept_nodes = 0;       // nodes of the previous best branch that were kept
};

struct ExplorerStats {
  std::uint64_t replans = 0;
  std::uint64_t no_gain = 0;      // replans whose best score was not positive
  std::uint64_t rerooted = 0;     // replans that kept the previous best branch
  std::uint64_t fresh_trees = 0;  // replans from a fresh single-node tree
  std::uint64_t gains_evaluated = 0;
  std::uint64_t blacklisted = 0;
  std::uint64_t blacklist_full = 0;  // blacklist() refused: capacity reached
  std::uint64_t home_searches = 0;
  std::uint64_t home_not_found = 0;
  std::uint64_t revisit_searches = 0;
  std::uint64_t revisit_views = 0;  // searches that found a view worth the detour
};

// Next-best-view exploration on an RRT*: every replan grows the tree around the robot to the
// node budget, gives each node the gain of its best yaw (GainEvaluator) and the score
// s(node) = s(parent) + g(node)·exp(−λ·|edge|) (root: 0), and picks the best-scoring node.
// The robot flies to the first node of that branch; the next replan re-roots the tree there,
// keeps the rest of the branch (re-checked against the map, gains re-evaluated on the updated
// map: every node's gain is recomputed on every replan, so no gain outlives a map change or a
// session boundary) and re-grows the tree. All memory comes from the arena at init.
class Explorer {
 public:
  static std::size_t required_bytes(const ExplorerConfig& config, float resolution_m);
  // The checker and map must outlive the explorer. kInvalidArgument for a bad config
  // (nodes_per_replan > capacity, ...), kCapacity for a short arena.
  Status init(const ExplorerConfig& config, float resolution_m, MemoryArena& arena,
              plan::EdgeChecker* checker, const VoxelSource* map);

  // Forgets the tree and the blacklist (nothing carries over a session boundary).
  void begin_session();
  // Grows and scores the tree at `position` and picks the next target. kOk with a target;
  // kNotFound when no node has a positive score (result still filled: nodes, best_score);
  // kOutOfBounds if the position is outside the planning bounds.
  Status replan(const plan::Vec3f& position, float yaw_rad, Rng& rng, ReplanResult* out);
  // The last target was reached: the next replan keeps the best branch from it.
  void arrived();
  // The last target was not reached: the next replan starts a fresh tree.
  void abandon();
  // Whether the straight flight from `from` to `to` is free in the map as it is now (the edge
  // checker the tree is grown with): a leg planned on an older map is checked again with it.
  bool leg_free(const plan::Vec3f& from, const plan::Vec3f& to) {
    return checker_->edge_free(from, to);
  }
  // Gives no gain to nodes near `position` until the next session. kCapacity when full.
  Status blacklist(const plan::Vec3f& position);
  std::uint32_t blacklist_size() const { return blacklist_count_; }

  // A collision-free path from `position` to `home` (goal-biased search on a fresh tree):
  // waypoints after the start, the last one `home` itself when the final edge to it is free
  // (else the node within tolerance). kNotFound if none was found within the iteration bound,
  // kCapacity if it does not fit in `capacity`.
  Status plan_home(const plan::Vec3f& position, const plan::Vec3f& home, Rng& rng,
                   plan::Vec3f* waypoints, std::uint32_t capacity, std::uint32_t* count);
  // The same search to any goal (a revisit view), without counting it as a way home.
  Status plan_path(const plan::Vec3f& position, const plan::Vec3f& goal, Rng& rng,
                   plan::Vec3f* waypoints, std::uint32_t capacity, std::uint32_t* count);

  // The view from which the most voxels are expected to have changed since last seen
  // (RevisitViewFinder on the map as it is; with then_to, one on the way there). kNotFound when
  // revisiting is off or nothing is worth it; kOutOfBounds for a position outside the bounds.
  Status find_revisit_view(const plan::Vec3f& position, Rng& rng, RevisitView* out,
                           const plan::Vec3f* then_to = nullptr);
  // The heading to park at `home` with at a session's end (RevisitViewFinder::park_yaw).
  Status revisit_park_yaw(const plan::Vec3f& home, float* yaw_rad);
  bool revisit_enabled() const { return config_.revisit.enabled; }

  const plan::RrtStar& planner() const { return planner_; }
  const GainEvaluator& gain() const { return gain_; }
  const ExplorerConfig& config() const { return config_; }
  const ExplorerStats& stats() const { return stats_; }

 private:
  bool blacklisted(const plan::Vec3f& p) const;
  std::uint32_t sort_nodes_by_cell(const plan::NodeTree& tree);
  void score_tree(ReplanResult* out);

  ExplorerConfig config_{};
  plan::EdgeChecker* checker_ = nullptr;
  const VoxelSource* map_ = nullptr;
  plan::RrtStar planner_;
  GainEvaluator gain_;
  RevisitViewFinder revisit_;
  plan::NodeIndex* order_ = nullptr;     // breadth-first order scratch, capacity entries
  plan::NodeIndex* branch_ = nullptr;    // branch scratch, capacity entries
  std::uint64_t* gain_order_ = nullptr;  // gain evaluation order, capacity entries
  plan::Vec3f* blacklist_ = nullptr;
  std::uint32_t blacklist_count_ = 0;
  plan::NodeIndex target_ = plan::kNoNode;
  plan::NodeIndex best_ = plan::kNoNode;
  bool keep_branch_ = false;
  ExplorerStats stats_{};
};

}  // namespace revisit::explore
