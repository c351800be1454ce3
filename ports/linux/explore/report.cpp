#include "ports/linux/explore/report.hpp"

#include <sys/stat.h>

#include <algorithm>
#include <cmath>
#include <cstdio>
#include <fstream>
#include <sstream>

namespace revisit::explore_port {
namespace {

std::string num(double v) {
  if (!std::isfinite(v)) return "null";
  char buf[64];
  std::snprintf(buf, sizeof buf, "%.6g", v);
  return buf;
}

// A number for a person to read in report.md: a fixed number of decimals (the JSON and CSV keep
// num()'s six significant digits).
std::string fixed(double v, int decimals) {
  if (!std::isfinite(v)) return "-";
  char buf[64];
  std::snprintf(buf, sizeof buf, "%.*f", decimals, v);
  return buf;
}

std::string quote(const std::string& s) {
  std::string out = "\"";
  for (char c : s) {
    if (c == '"' || c == '\\') out += '\\';
    out += c;
  }
  return out + "\"";
}

std::string array(const std::vector<double>& v) {
  std::string out = "[";
  for (std::size_t i = 0; i < v.size(); ++i) {
    if (i) out += ",";
    out += num(v[i]);
  }
  return out + "]";
}

std::string shell_quote(const std::string& s) {
  std::string out = "'";
  for (char c : s) {
    if (c == '\'')
      out += "'\\''";
    else
      out += c;
  }
  return out + "'";
}

}  // namespace

Summary summarise(std::vector<double> v) {
  Summary s;
  s.count = v.size();
  if (v.empty()) return s;
  std::sort(v.begin(), v.end());
  auto rank = [&](double q) {
    std::size_t k = static_cast<std::size_t>(std::ceil(q * double(v.size())));
    if (k < 1) k = 1;
    return v[std::min(k, v.size()) - 1];
  };
  s.median = rank(0.5);
  s.p90 = rank(0.9);
  s.p99 = rank(0.99);
  s.max = v.back();
  return s;
}

std::string metrics_json(const MissionResult& r, const RunLabel& label) {
  std::ostringstream o;
  o << "{\n";
  o << "  \"title\": " << quote(label.title) << ",\n";
  o << "  \"command\": " << quote(label.flags) << ",\n";
  o << "  \"world\": " << quote(r.world) << ",\n";
  o << "  \"sessions\": " << r.sessions << ",\n";
  o << "  \"collisions\": " << r.collisions << ",\n";
  o << "  \"return_home_rate\": " << num(r.return_home_rate) << ",\n";
  o << "  \"regions\": {";
  bool first = true;
  for (const auto& [name, rate] : r.regions) {
    o << (first ? "" : ", ") << quote(name) << ": " << num(rate);
    first = false;
  }
  o << "},\n";
  o << "  \"regions_voxel_rate\": {";
  first = true;
  for (const auto& [name, rate] : r.region_voxel_rates) {
    o << (first ? "" : ", ") << quote(name) << ": " << num(rate);
    first = false;
  }
  o << "},\n";
  o << "  \"dynamic_region\": " << (r.dynamic_region.empty() ? "null" : quote(r.dynamic_region))
    << ",\n";
  std::vector<double> lat(r.latencies.begin(), r.latencies.end());
  const Summary l = summarise(lat);
  o << "  \"detection_latency_sessions\": {\"median\": " << (l.count ? num(l.median) : "null")
    << ", \"p90\": " << (l.count ? num(l.p90) : "null") << ", \"count\": " << l.count
    << ", \"unresolved\": " << r.unresolved_changes << "},\n";
  o << "  \"detection_latency_by_box\": {";
  bool first_box = true;
  for (const auto& [name, values] : r.latencies_by_box) {
    const Summary b = summarise(values);
    o << (first_box ? "" : ", ") << quote(name)
      << ": {\"median\": " << (b.count ? num(b.median) : "null") << ", \"count\": " << b.count
      << "}";
    first_box = false;
  }
  o << "},\n";
  std::vector<double> whole(r.latencies_whole.begin(), r.latencies_whole.end());
  const Summary lw = summarise(whole);
  o << "  \"detection_latency_whole_sessions\": {\"median\": "
    << (lw.count ? num(lw.median) : "null") << ", \"p90\": " << (lw.count ? num(lw.p90) : "null")
    << ", \"count\": " << lw.count << "},\n";
  o << "  \"staleness_mean\": " << num(r.staleness_mean) << ",\n";
  o << "  \"brier_p_fo\": " << num(r.brier_fo) << ",\n";
  o << "  \"brier_p_of\": " << num(r.brier_of) << ",\n";
  o << "  \"brier_counts\": {\"p_fo\": " << r.brier_fo_count << ", \"p_of\": " << r.brier_of_count
    << "},\n";
  const Summary p = summarise(r.replan_ms);
  o << "  \"replan_ms\": {\"median\": " << num(p.median) << ", \"p99\": " << num(p.p99)
    << ", \"max\": " << num(p.max) << ", \"count\": " << p.count << "},\n";
  o << "  \"gain_voxel_steps_per_evaluation\": " << num(r.gain_voxel_steps_per_eval) << ",\n";
  o << "  \"gain_term_grid\": {\"built\": " << r.term_grids_built
    << ", \"too_small\": " << r.term_grid_too_small << "},\n";
  o << "  \"wall_time_s\": " << num(r.wall_time_s) << ",\n";
  o << "  \"per_session\": [\n";
  for (std::size_t i = 0; i < r.records.size(); ++i) {
    const SessionRecord& s = r.records[i];
    o << "    {\"session\": " << s.session << ", \"duration_s\": " << num(s.duration_s)
      << ", \"explore_s\": " << num(s.explore_s) << ", \"distance_m\": " << num(s.distance_m)
      << ", \"replans\": " << s.replans << ", \"scans\": " << s.scans
      << ", \"collisions\": " << s.collisions << ", \"targets_reached\": " << s.targets_reached
      << ", \"targets_abandoned\": " << s.targets_abandoned
      << ", \"blacklisted\": " << s.blacklisted << ", \"home_searches\": " << s.home_searches
      << ", \"returned_home\": " << (s.returned_home ? "true" : "false")
      << ", \"used_trail\": " << (s.used_trail ? "true" : "false")
      << ", \"legs_blocked\": " << s.legs_blocked
      << ", \"revisit_planned\": " << (s.revisit_planned ? "true" : "false")
      << ", \"revisit_reached\": " << (s.revisit_reached ? "true" : "false")
      << ", \"revisit_expected_changes\": " << num(s.revisit_expected_changes)
      << ", \"parked_facing_changes\": " << (s.parked_facing_changes ? "true" : "false")
      << ", \"ended_no_gain\": " << (s.ended_no_gain ? "true" : "false")
      << ", \"known_voxels\": " << s.known_voxels << ", \"explored_m3\": " << num(s.explored_m3)
      << ", \"observed_voxels\": " << s.observed_voxels
      << ", \"staleness_at_start\": " << num(s.staleness) << ", \"regions_visited\": [";
    for (std::size_t k = 0; k < s.regions_visited.size(); ++k) {
      o << (k ? ", " : "") << quote(s.regions_visited[k]);
    }
    o << "], \"state\": " << quote(s.state) << "}" << (i + 1 < r.records.size() ? "," : "") << "\n";
  }
  o << "  ]\n}\n";
  return o.str();
}

std::string plot_script_path() {
  const char* env = std::getenv("REVISIT_PLOT_EXPLORE");
  if (env != nullptr && *env != '\0') return env;
  return REVISIT_EXPLORE_PLOT_SCRIPT;
}

bool plot_slices(const std::string& dir, const std::string& title, std::string* message) {
  const std::string script = plot_script_path();
  struct stat st;
  if (stat(script.c_str(), &st) != 0) {
    *message = "plotting script not found: " + script;
    return false;
  }
  const std::string cmd = "/usr/bin/python3 " + shell_quote(script) + " " + shell_quote(dir) + " " +
                          shell_quote(title) + " 2>&1";
  FILE* pipe = popen(cmd.c_str(), "r");
  if (pipe == nullptr) {
    *message = "cannot run /usr/bin/python3";
    return false;
  }
  std::string out;
  char buf[256];
  while (std::fgets(buf, sizeof buf, pipe) != nullptr) out += buf;
  const int rc = pclose(pipe);
  if (rc != 0) {
    *message = "plotting failed: " + out;
    return false;
  }
  return true;
}

std::vector<std::pair<std::string, std::string>> write_mission_outputs(
    const std::string& dir, const MissionResult& r, const RunLabel& label,
    const std::string& config_text, std::string* warnings) {
  std::vector<std::pair<std::string, std::string>> wrote;
  {
    std::ofstream f(dir + "/metrics.json");
    f << metrics_json(r, label);
    wrote.push_back({dir + "/metrics.json", "metrics, overall and per session"});
  }
  {
    const MissionMetrics::Slice& s = r.slice;
    std::ofstream f(dir + "/slice.json");
    std::vector<double> solid(s.solid.begin(), s.solid.end());
    f << "{\"nx\": " << s.nx << ", \"ny\": " << s.ny << ", \"x0\": " << num(s.x0)
      << ", \"y0\": " << num(s.y0) << ", \"res\": " << num(s.res) << ", \"z\": " << num(s.z)
      << ", \"sessions\": " << r.sessions << ",\n \"visitation\": " << array(s.visitation)
      << ",\n \"solid\": " << array(solid) << ",\n \"p_fo\": " << array(s.p_fo)
      << ",\n \"p_of\": " << array(s.p_of) << "}\n";
    wrote.push_back({dir + "/slice.json", "heat-map slice data"});
  }
  {
    std::ofstream f(dir + "/sessions.csv");
    f << "session,duration_s,explore_s,distance_m,replans,collisions,returned_home,ended_no_gain,"
         "used_trail,legs_blocked,revisit_planned,revisit_reached,revisit_expected_changes,known_"
         "voxels,observed_voxels,staleness_at_start,regions_visited\n";
    for (const SessionRecord& s : r.records) {
      std::string regions;
      for (const std::string& g : s.regions_visited) regions += (regions.empty() ? "" : " ") + g;
      f << s.session << "," << num(s.duration_s) << "," << num(s.explore_s) << ","
        << num(s.distance_m) << "," << s.replans << "," << s.collisions << ","
        << (s.returned_home ? 1 : 0) << "," << (s.ended_no_gain ? 1 : 0) << ","
        << (s.used_trail ? 1 : 0) << "," << s.legs_blocked << "," << (s.revisit_planned ? 1 : 0)
        << "," << (s.revisit_reached ? 1 : 0) << "," << num(s.revisit_expected_changes) << ","
        << s.known_voxels << "," << s.observed_voxels << "," << num(s.staleness) << "," << regions
        << "\n";
    }
    wrote.push_back({dir + "/sessions.csv", "one line per session"});
  }
  std::string message;
  const bool plotted = plot_slices(dir, label.title, &message);
  if (plotted) {
    wrote.push_back({dir + "/visitation.png", "visitation heat map (11 bins + never)"});
    wrote.push_back({dir + "/p_fo.png", "learned P(free -> occupied)"});
    wrote.push_back({dir + "/p_of.png", "learned P(occupied -> free)"});
  } else if (warnings != nullptr) {
    *warnings += message + "\n";
  }
  {
    std::ofstream f(dir + "/report.md");
    const Summary p = summarise(r.replan_ms);
    std::vector<double> lat(r.latencies.begin(), r.latencies.end());
    const Summary l = summarise(lat);
    std::vector<double> whole(r.latencies_whole.begin(), r.latencies_whole.end());
    const Summary lw = summarise(whole);
    f << "# Exploration: " << label.title << "\n\n";
    f << "Reproduce: `" << label.flags << "`\n\n";
    f << "| | |\n|---|---|\n";
    f << "| sessions | " << r.sessions << " |\n";
    f << "| collisions | " << r.collisions << " |\n";
    f << "| return home | " << fixed(100.0 * r.return_home_rate, 1) << "% |\n";
    const SessionMeans means = session_means(r.records);
    f << "| session, mean | " << fixed(means.duration_s, 1) << " s (" << fixed(means.explore_s, 1)
      << " s exploring), " << fixed(means.distance_m, 1) << " m flown |\n";
    f << "| change-detection latency (sessions: whole sessions before the one that re-observed "
         "the box, plus the share of that session flown until it did) | median "
      << (l.count ? fixed(l.median, 2) : "-") << ", p90 " << (l.count ? fixed(l.p90, 2) : "-")
      << " over " << l.count << " changes (" << r.unresolved_changes << " not yet re-observed) |\n";
    f << "| the same in whole sessions (1 = re-observed in the first session after the change) | "
         "median "
      << (lw.count ? fixed(lw.median, 2) : "-") << ", p90 " << (lw.count ? fixed(lw.p90, 2) : "-")
      << " |\n";
    if (!r.latencies_by_box.empty()) {
      f << "| the same by box (median sessions, changes) |";
      for (const auto& [name, values] : r.latencies_by_box) {
        const Summary b = summarise(values);
        f << " " << name << " " << (b.count ? fixed(b.median, 2) : "-") << " (" << b.count << ")";
      }
      f << " |\n";
    }
    f << "| staleness (share of known voxels wrong at session start, mean) | "
      << fixed(r.staleness_mean, 3) << " |\n";
    f << "| Brier score p_fo / p_of | " << fixed(r.brier_fo, 3) << " / " << fixed(r.brier_of, 3)
      << " |\n";
    f << "| replan time (ms, thread CPU time) | median " << fixed(p.median, 1) << ", p99 "
      << fixed(p.p99, 1) << ", max " << fixed(p.max, 1) << " over " << p.count << " replans";
    if (r.term_grid_too_small > 0) {
      f << " (" << r.term_grid_too_small
        << " of them read the map's blocks: the world is larger than gain.term_grid_voxels)";
    }
    f << " |\n";
    f << "| wall time | " << fixed(r.wall_time_s, 1) << " s |\n\n";
    f << "## Regions (share of sessions in which at least half of the region was observed)\n\n";
    f << "| region | visitation rate | mean voxel visitation |\n|---|---|---|\n";
    for (const auto& [name, rate] : r.regions) {
      const auto v = r.region_voxel_rates.find(name);
      f << "| " << name << (name == r.dynamic_region ? " (dynamic objects)" : "") << " | "
        << fixed(rate, 2) << " | " << (v == r.region_voxel_rates.end() ? "" : fixed(v->second, 2))
        << " |\n";
    }
    f << "\nMean voxel visitation: the share of sessions in which each voxel of the region was "
         "observed, averaged over the region (the heat map's colour, averaged).\n";
    f << "\n";
    if (plotted) {
      f << "## Visitation (horizontal slice at z = " << fixed(r.slice.z, 2) << " m)\n\n";
      f << "![visitation](visitation.png)\n\n";
      f << "## Learned transition probabilities\n\n![p_fo](p_fo.png) ![p_of](p_of.png)\n\n";
    } else {
      f << "(pictures not drawn: " << message << ")\n\n";
    }
    f << "## Per session\n\nSee `sessions.csv` and `metrics.json` (`per_session`).\n\n";
    f << "## Configuration\n\n```\n" << config_text << "```\n";
    wrote.push_back({dir + "/report.md", "report"});
  }
  return wrote;
}

}  // namespace revisit::explore_port
