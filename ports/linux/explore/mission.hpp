#pragma once
#include <functional>
#include <map>
#include <string>
#include <vector>

#include "ports/linux/explore/metrics.hpp"
#include "ports/linux/explore/mission_config.hpp"
#include "ports/linux/sim/world.hpp"

namespace revisit::explore_port {

struct SessionRecord {
  int session = 0;
  double duration_s = 0, explore_s = 0, distance_m = 0;
  unsigned replans = 0, scans = 0, collisions = 0, targets_reached = 0, targets_abandoned = 0,
           blacklisted = 0, home_searches = 0, spins = 0,
           legs_blocked = 0;  // flights stopped because a scan showed the leg blocked
  bool returned_home = false, used_trail = false, ended_no_gain = false, timed_out = false;
  // The revisit view and parking facing the likeliest changes (--dynamic-gain revisit).
  bool revisit_planned = false, revisit_reached = false, parked_facing_changes = false;
  double revisit_expected_changes = 0;
  std::uint64_t known_voxels = 0;     // map voxels known at the end of the session
  std::uint64_t observed_voxels = 0;  // grid voxels observed in the session
  double explored_m3 = 0;             // known volume at the end of the session
  double staleness = 0;               // at the session's start
  std::vector<std::string> regions_visited;
  std::string state;  // final state of the session controller
};

struct MissionResult {
  std::string world;
  int sessions = 0;
  std::vector<SessionRecord> records;
  std::vector<double> replan_ms;
  unsigned collisions = 0;
  double return_home_rate = 0;
  std::map<std::string, double> regions;
  std::map<std::string, double> region_voxel_rates;
  std::string dynamic_region;
  std::vector<double> latencies;     // sessions, fractional (MissionMetrics::latencies)
  std::vector<int> latencies_whole;  // whole sessions, 1 = the first session after the change
  std::map<std::string, std::vector<double>> latencies_by_box;  // `latencies` by dynamic box
  int unresolved_changes = 0;
  double staleness_mean = 0, brier_fo = 0, brier_of = 0;
  std::uint64_t brier_fo_count = 0, brier_of_count = 0;
  MissionMetrics::Slice slice;
  double wall_time_s = 0;
  double gain_voxel_steps_per_eval = 0;
  // Replans whose gains read the term grid, and those whose world was too large for it.
  std::uint64_t term_grids_built = 0;
  std::uint64_t term_grid_too_small = 0;
};

// Means over a mission's sessions (all 0 for none).
struct SessionMeans {
  double duration_s = 0, explore_s = 0, distance_m = 0;
};
SessionMeans session_means(const std::vector<SessionRecord>& records);

// Runs cfg.sessions simulated sessions in `world` and measures them. progress(done) after each
// session. false with a message when something cannot be set up (bad config, memory).
bool run_mission(MissionConfig& cfg, sim::World world, MissionResult* result,
                 const std::function<void(int)>& progress, std::string* error);

}  // namespace revisit::explore_port
