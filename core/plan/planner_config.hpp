#pragma once
#include <cstdint>

#include "core/plan/plan_types.hpp"

namespace revisit::plan {

// Parameters of RrtStar, fixed at init. Lengths in metres.
struct PlannerConfig {
  std::uint32_t capacity = 4096;  // tree nodes, in [2, kMaxNodes]
  // Planning bounds: every node lies inside this box.
  Aabb bounds{{-10.0f, -10.0f, 0.0f}, {10.0f, 10.0f, 3.0f}};

  // Exploration samples are uniform in this region around the current root, clipped to bounds.
  enum class SamplingShape : unsigned char { kBox, kSphere };
  SamplingShape sampling_shape = SamplingShape::kBox;
  Vec3f sampling_half_extents_m{5.0f, 5.0f, 1.5f};  // kBox
  float sampling_radius_m = 5.0f;                   // kSphere
  std::uint32_t sphere_sample_attempts = 16;        // rejection tries, then the box sample

  float extension_range_m = 1.5f;     // steer: an added node is at most this far from its nearest
  float connection_radius_m = 1.5f;   // fixed radius for choose-parent and rewiring
  std::uint32_t max_neighbours = 64;  // cap on neighbours examined per iteration (bounded work)
  std::uint32_t grid_buckets = 4096;  // neighbour-grid hash buckets, a power of two
  std::uint32_t grid_cells_per_radius = 1;  // grid cell = connection radius / this, in [1, 8]
  bool grid_wide_scans = true;        // eight-lane scans where the CPU has them (same results)
  float min_rewire_gain_m = 1.0e-5f;  // rewire only when it shortens a path by more than this
  float min_step_m = 1.0e-4f;         // a sample closer than this to its nearest is dropped
};

// Counters; nothing the planner drops goes uncounted.
struct PlannerStats {
  std::uint64_t iterations = 0;
  std::uint64_t nodes_added = 0;
  std::uint64_t steer_blocked = 0;      // nearest -> steered edge in collision
  std::uint64_t samples_too_close = 0;  // sample within min_step_m of the tree
  std::uint64_t edges_checked = 0;      // calls to the EdgeChecker
  std::uint64_t rewires = 0;
  std::uint64_t neighbours_truncated = 0;  // iterations that hit max_neighbours
  std::uint64_t leaves_pruned = 0;         // RRT*-FN removals on a full arena
  std::uint64_t capacity_failures = 0;     // full arena and no prunable leaf
  std::uint64_t reroot_cuts = 0;           // kept branches cut by re-validation
};

// A goal-biased search for a path to `goal` (the way home).
struct GoalQuery {
  Vec3f goal;
  float tolerance_m = 0.3f;  // a node this close to the goal reaches it
  float goal_bias = 0.05f;   // probability of sampling the goal itself
  std::uint32_t max_iterations = 2000;
  bool stop_at_first = true;  // false: use all iterations to shorten the path
  // Samples are uniform in the bounding box of root and goal grown by this, clipped to bounds.
  float sampling_margin_m = 2.0f;
};

}  // namespace revisit::plan
