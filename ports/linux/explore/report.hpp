#pragma once
#include <string>
#include <vector>

#include "ports/linux/explore/mission.hpp"

namespace revisit::explore_port {

struct Summary {
  double median = 0, p90 = 0, p99 = 0, max = 0;
  std::size_t count = 0;
};
// Nearest-rank percentiles (0 for an empty set).
Summary summarise(std::vector<double> values);

// What a run was asked to do, for the report.
struct RunLabel {
  std::string title;  // e.g. "four-rooms-dynamic, dynamic objects, gain on"
  std::string flags;  // the command line that reproduces it
};

// DIR/metrics.json (see the issue for the keys), DIR/slice.json (heat-map data),
// DIR/sessions.csv, DIR/report.md, and the PNGs through the plotting script.
// Returns the files written (path, what). `config_text` is describe_config().
std::vector<std::pair<std::string, std::string>> write_mission_outputs(
    const std::string& dir, const MissionResult& r, const RunLabel& label,
    const std::string& config_text, std::string* warnings);

std::string metrics_json(const MissionResult& r, const RunLabel& label);
// Runs the plotting script on DIR (visitation.png, p_fo.png, p_of.png); false if it failed.
bool plot_slices(const std::string& dir, const std::string& title, std::string* message);
std::string plot_script_path();

}  // namespace revisit::explore_port
