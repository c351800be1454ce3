#pragma once
// The cross-platform exploration scenario (issue 7): the same source runs on the host, under
// qemu-aarch64 and on the Cortex-M7 firmware, and must print identical "session"/"replan" lines.
// A small built-in room (with two objects that come and go between sessions) is seen by a
// simulated depth camera ray-cast on the target; each session inserts scans, replans with RRT*
// and a simple unknown-space gain, and moves to the chosen pose; the map's digest and the
// chosen poses are printed.
#include <cstddef>
#include <cstdint>

#include "core/common/status.hpp"
#include "core/explore/explorer.hpp"
#include "core/map/dynamic_map.hpp"
#include "core/plan/planner_config.hpp"

namespace revisit::scenario {

// Receives each output line (no trailing newline). Host: stdout; firmware: semihosting.
class LineSink {
 public:
  virtual void line(const char* text) = 0;

 protected:
  ~LineSink() = default;
};

// Optional cost counter (firmware: SysTick instructions under QEMU -icount). When given, the
// scenario prints "cost ..." lines, which are not part of the cross-platform comparison.
class CostMeter {
 public:
  virtual std::uint64_t instructions() = 0;

 protected:
  ~CostMeter() = default;
};

struct ScenarioConfig {
  std::uint32_t sessions = 4;
  std::uint32_t views_per_session = 3;
  std::uint32_t camera_width = 32;   // rays per scan row
  std::uint32_t camera_height = 24;  // rows
  float max_range_m = 4.0f;
  std::uint32_t tree_nodes = 150;       // RRT* nodes grown per replan
  std::uint32_t tree_iterations = 600;  // iteration cap per replan
  std::uint64_t seed = 20260214;        // planner and world randomness
  // Replans with core/explore's Explorer (thesis gain, receding horizon); false: a fresh RRT*
  // per replan and the scenario's own unknown-space gain (planner only).
  bool use_explorer = true;
};

// Capacities of the map and planner the scenario uses (static memory on the firmware).
map::MapConfig scenario_map_config();
plan::PlannerConfig scenario_planner_config();
explore::ExplorerConfig scenario_explorer_config(const ScenarioConfig& config);
// Bytes run() needs: map + planner or explorer, with alignment slack.
std::size_t scenario_arena_bytes(const ScenarioConfig& config);

// Runs the whole scenario in `memory` (no allocation). kOk if every step succeeded.
Status run(const ScenarioConfig& config, void* memory, std::size_t bytes, LineSink& out,
           CostMeter* meter = nullptr);

}  // namespace revisit::scenario
