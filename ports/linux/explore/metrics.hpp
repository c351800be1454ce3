#pragma once
#include <cstdint>
#include <map>
#include <string>
#include <vector>

#include "core/map/dynamic_map.hpp"
#include "ports/linux/sim/world.hpp"

namespace revisit::explore_port {

// Ground truth on the map's voxel grid over the world's bounding box, and the per-voxel and
// per-region bookkeeping behind the mission metrics. A voxel is truly occupied when its centre
// lies in a present box; voxels that a static box only partly covers are "ambiguous" and left
// out of every comparison.
class MissionMetrics {
 public:
  MissionMetrics(const sim::World& world, float resolution_m, double region_share,
                 double box_share);

  // After the world was redrawn, before the session: staleness and calibration of the map
  // against the world as it is now; registers which dynamic boxes changed.
  void session_start(const map::DynamicMap& map, const sim::World& world, int session);
  // During the session, after scans: notes when each changed box is first re-observed
  // (elapsed_s since the session began), for the change-detection latency.
  void session_progress(const map::DynamicMap& map, int session, double elapsed_s);
  // After end_session(): visitation of voxels, regions and boxes in `session`, which lasted
  // duration_s.
  void session_end(const map::DynamicMap& map, int session, double duration_s);

  struct SessionNumbers {
    double staleness = 0.0;  // share of compared known voxels that are wrong now
    std::uint64_t stale_compared = 0;
    std::uint64_t observed = 0;  // grid voxels observed in the session
    std::vector<std::string> regions_visited;
  };
  const std::vector<SessionNumbers>& per_session() const { return sessions_; }

  // Overall numbers.
  std::map<std::string, double> region_rates() const;  // share of sessions visited
  // Mean over a region's voxels of the share of sessions in which each was observed (what the
  // thesis's heat maps colour, averaged over the region).
  std::map<std::string, double> region_voxel_rates() const;
  std::string dynamic_region() const { return dynamic_region_; }  // "" if no dynamic box
  // Change-detection latency in sessions: whole sessions between the change and the session
  // that re-observed the box, plus the share of that session flown until it did (0.25: a
  // quarter into the first session after the change).
  const std::vector<double>& latencies() const { return latencies_; }
  // The same in whole sessions (1 = re-observed in the first session after the change).
  const std::vector<int>& latencies_whole() const { return latencies_whole_; }
  // The fractional latencies again, by dynamic box (every box, also one that never changed).
  const std::map<std::string, std::vector<double>>& latencies_by_box() const {
    return latencies_by_box_;
  }
  int unresolved_changes() const;
  double staleness_mean() const;
  double brier_fo() const { return brier_fo_n_ ? brier_fo_sum_ / double(brier_fo_n_) : 0.0; }
  double brier_of() const { return brier_of_n_ ? brier_of_sum_ / double(brier_of_n_) : 0.0; }
  std::uint64_t brier_fo_count() const { return brier_fo_n_; }
  std::uint64_t brier_of_count() const { return brier_of_n_; }

  // Horizontal slice at height z: visitation share per voxel (-1 = never observed, NaN = solid
  // or ambiguous), static walls, dynamic boxes' footprints, and the map's p_fo / p_of (NaN where
  // not applicable: p_fo for voxels last free, p_of for voxels last occupied).
  struct Slice {
    int nx = 0, ny = 0;
    double x0 = 0, y0 = 0, res = 0.1, z = 1.0;
    std::vector<double> visitation, p_fo, p_of;
    std::vector<int> solid;  // 1 static box, 2 dynamic box (any presence), 0 free
  };
  Slice slice(const map::DynamicMap& map, double z, int sessions) const;

 private:
  bool index_of(const map::VoxelKey& k, std::size_t* idx) const;
  map::VoxelKey key_of_index(std::size_t idx) const;

  float res_;
  double region_share_, box_share_;
  int nx_ = 0, ny_ = 0, nz_ = 0;
  map::VoxelKey k0_;
  std::vector<std::uint8_t> static_;   // 0 free, 1 static occupied, 2 ambiguous
  std::vector<std::uint8_t> truth_;    // current: 0 free, 1 occupied, 2 ambiguous
  std::vector<std::uint16_t> visits_;  // sessions in which each voxel was observed
  struct Box {
    std::string name;
    std::vector<std::size_t> inside;  // voxels whose centre is inside
    std::vector<std::size_t> shell;   // of those, within one voxel of the surface
    bool present_before = false;
    bool seen_once = false;
    std::vector<int> pending;     // sessions of unobserved changes
    double observed_at_s = -1.0;  // when it was re-observed in this session (-1: not yet)
  };
  bool box_observed(const Box& b, const std::vector<std::uint8_t>& seen) const;
  std::vector<std::size_t> dynamic_box_index_;
  std::vector<Box> boxes_;
  struct Region {
    std::string name;
    std::vector<std::size_t> voxels;
    int visited = 0;
  };
  std::vector<Region> regions_;
  std::string dynamic_region_;
  std::vector<SessionNumbers> sessions_;
  std::vector<double> latencies_;
  std::vector<int> latencies_whole_;
  std::map<std::string, std::vector<double>> latencies_by_box_;
  double brier_fo_sum_ = 0.0, brier_of_sum_ = 0.0;
  std::uint64_t brier_fo_n_ = 0, brier_of_n_ = 0;
  int sessions_ended_ = 0;
};

}  // namespace revisit::explore_port
