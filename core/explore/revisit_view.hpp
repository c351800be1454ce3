#pragma once
#include <cstddef>
#include <cstdint>

#include "core/common/memory_arena.hpp"
#include "core/common/rng.hpp"
#include "core/common/status.hpp"
#include "core/explore/gain.hpp"
#include "core/explore/voxel_source.hpp"
#include "core/plan/edge_checker.hpp"
#include "core/plan/plan_types.hpp"

namespace revisit::explore {

// Parameters of the view a session flies to on its way home or first (Revisit's addition to the
// thesis planner; off in the thesis configuration). Angles in radians.
struct RevisitConfig {
  bool enabled = false;
  // Only voxels seen to change at least this often (n_fo + n_of), with a transition probability
  // (p_fo if free, p_of if occupied) of at least min_transition_p, are worth a detour: the prior
  // gives every rarely seen voxel p ~ 1/2, and surfaces seen at grazing angles flip now and then.
  std::uint32_t min_changes = 2;
  float min_transition_p = 0.3f;
  std::uint32_t max_blocks = 256;      // changing blocks kept (the heaviest), fixed at init
  std::uint32_t candidates = 96;       // view positions tried per search (besides the start)
  float min_view_m = 1.0f;             // candidates lie this far ...
  float max_view_m = 4.0f;             // ... to this far from a changing block's centroid
  float max_distance_m = 12.0f;        // views farther than this from the start are not tried
  float lambda = 0.05f;                // a view's score is discounted by exp(-lambda * distance)
  float min_expected_changes = 15.0f;  // a view expecting fewer changed voxels: no detour
  // A view is flown to only when the voxels it sees changed since last seen with at least this
  // mean probability. A thing that changes with p = 1/2 per session is at 0.5 one session after
  // it was seen and at 0.75 after two: just above 0.5 it is revisited every other session, and
  // more often while its estimates run above 1/2, which leaves time for the rest (tuned on the
  // built-in worlds: see core/explore/README.md).
  float min_mean_change_p = 0.52f;
  std::uint32_t yaw_bins = 36;      // headings a view is scored in (the window: the gain's hfov)
  bool park_facing_changes = true;  // end each session at home facing the likeliest changes
  // When to fly to the view: after exploring, on the way home (true), or before exploring.
  // On the way home it costs no exploring time, so every other place is explored as without
  // revisits; the view is then chosen by the flight it adds to the way home, at most
  // way_home_max_detour_m, and needs no min_mean_change_p (see core/explore/README.md).
  bool on_way_home = true;
  float way_home_max_detour_m = 10.0f;
};

// The chosen view.
struct RevisitView {
  plan::Vec3f position;
  float yaw_rad = 0.0f;
  float expected_changes = 0.0f;  // sum over the blocks it sees of their expected changed voxels
  float changing_voxels = 0.0f;   // the voxels that sum is over
  std::uint32_t blocks_seen = 0;
  std::uint32_t changing_blocks = 0;  // blocks with any weight in the bounds
};

// Finds, at a session's start, the view from which the most voxels are expected to have changed
// since they were last seen. A voxel seen to change (n_fo + n_of >= min_changes) and last seen
// Δ sessions ago, with p = p_fo if the map holds it free and p_of if occupied, has changed since
// with probability 1 - (1 - p)^Δ; a block's weight is the sum over its voxels (voxels seen in
// the open session, or with a face neighbour never observed, weigh nothing). Candidates are the
// start and points drawn around blocks chosen by weight; each must be free for the body (the
// edge checker). A candidate scores the weight of the blocks it sees (within max_view_m and the
// vertical FOV, line of sight through no occupied voxel outside the block) in the best window of
// yaw bins the horizontal FOV covers, discounted by the distance to fly.
// Bounded work: bounds' blocks x 512 to weigh, candidates x max_blocks sight lines to score.
// All memory from the arena at init; find() never allocates.
class RevisitViewFinder {
 public:
  static std::size_t required_bytes(const RevisitConfig& config);
  // The camera (FOV, range) is the gain's. kInvalidArgument for a bad config (no blocks or
  // candidates, a window of no bins, ...); kCapacity for a short arena.
  Status init(const RevisitConfig& config, const GainConfig& camera, float resolution_m,
              const plan::Aabb& bounds, MemoryArena& arena);

  // With then_to, the view is one on the way from start to *then_to (the way home), scored by
  // the flight it adds. kOk with the best view; kNotFound when no candidate expects
  // min_expected_changes (and, without then_to, at a mean of min_mean_change_p);
  // kOutOfBounds for a start that is not finite or outside the bounds.
  Status find(const VoxelSource& map, plan::EdgeChecker& checker, const plan::Vec3f& start,
              Rng& rng, RevisitView* out, const plan::Vec3f* then_to = nullptr);

  // The heading at `position` (home, at the end of a session) that sees the most voxels
  // expected to change by the next session, counting what this session saw as seen one session
  // earlier: parked facing it, the next session's first scan looks at the likeliest changes.
  // kNotFound when that view expects fewer than min_expected_changes.
  Status park_yaw(const VoxelSource& map, const plan::Vec3f& position, float* yaw_rad,
                  float* expected_changes);

  // The probability that a voxel changed since it was last seen (0 for voxels not worth it).
  float change_weight(const map::Voxel& v, std::uint32_t open_session,
                      std::uint32_t current_session) const;
  const RevisitConfig& config() const { return config_; }

 private:
  struct Block {
    plan::Vec3f centroid;
    float weight;
    float voxels;  // voxels with weight
    map::VoxelKey key;
  };
  void weigh_blocks(const VoxelSource& map);
  void keep_block(const Block& b);
  bool sight_line_clear(const VoxelSource& map, const plan::Vec3f& from, const Block& to) const;
  // Expected changed voxels seen from c at the best yaw; *voxels: the changing voxels seen.
  float score(const VoxelSource& map, const plan::Vec3f& c, float range_m, float* yaw_rad,
              float* voxels, std::uint32_t* seen);

  RevisitConfig config_{};
  bool next_session_ = false;  // weigh for the next session (park_yaw), not this one
  float res_m_ = 0.1f;
  float half_vfov_rad_ = 0.5f;
  float camera_range_m_ = 7.0f;
  float view_range_m_ = 4.0f;
  plan::Aabb bounds_{};
  Block* blocks_ = nullptr;
  std::uint32_t block_count_ = 0;
  std::uint32_t changing_blocks_ = 0;
  float* bins_ = nullptr;                // yaw_bins weights, scratch of score()
  float* bin_voxels_ = nullptr;          // yaw_bins changing voxels, scratch of score()
  std::uint32_t* bin_blocks_ = nullptr;  // yaw_bins block counts, scratch of score()
  std::uint32_t window_bins_ = 0;
};

}  // namespace revisit::explore
