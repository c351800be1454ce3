// revisit experiments: the thesis's exploration experiments (§4.2): three environments x
// {no objects, static objects + dynamic gain off, dynamic objects + gain off, dynamic + gain on},
// plus dynamic objects with Revisit's gated gain and with its revisit-first sessions, one report
// with every heat map and the
// metrics side by side, checked against issue 6's targets.
#include <sys/stat.h>

#include <cmath>
#include <cstdio>
#include <fstream>
#include <map>

#include "core/map/voxel.hpp"
#include "ports/linux/cli/command.hpp"
#include "ports/linux/cli/progress.hpp"
#include "ports/linux/explore/mission.hpp"
#include "ports/linux/explore/report.hpp"
#include "ports/linux/sim/builtin_worlds.hpp"

namespace revisit::cli {
namespace {

// A mission cannot run more sessions than the map can number.
constexpr int kMaxSessions = static_cast<int>(map::kMaxSessionNumber);

struct Run {
  std::string id;     // folder name
  std::string world;  // built-in world
  std::string setup;  // "no objects", ...
  bool static_objects = false;
  std::string gain = "off";  // --dynamic-gain: off, on (thesis), gated or revisit
};

std::vector<Run> thesis_runs(const std::vector<std::string>& envs) {
  std::vector<Run> runs;
  for (const std::string& env : envs) {
    runs.push_back({env + "-none", env, "no objects", false, "off"});
    runs.push_back(
        {env + "-static-off", env + "-dynamic", "static objects, gain off", true, "off"});
    runs.push_back(
        {env + "-dynamic-off", env + "-dynamic", "dynamic objects, gain off", false, "off"});
    runs.push_back(
        {env + "-dynamic-on", env + "-dynamic", "dynamic objects, gain on", false, "on"});
    runs.push_back(
        {env + "-dynamic-gated", env + "-dynamic", "dynamic objects, gated gain", false, "gated"});
    runs.push_back({env + "-dynamic-revisit", env + "-dynamic",
                    "dynamic objects, thesis gain with revisit-first sessions", false, "revisit"});
  }
  return runs;
}

void declare(FlagSet& flags) {
  flags.add_int("sessions", 100, "sessions per run (thesis: 100-150)", 1, kMaxSessions);
  flags.add_string("envs", "empty-room,four-rooms,apartment", "comma-separated environments");
  flags.add_int("seed", 1, "seed of every run", 0, INT64_MAX);
  flags.add_double("sensor-noise", 0.0, "per-point range noise, sigma / voxel size", 0.0, 100.0);
  flags.add_double("loc-noise", 0.0, "per-scan localisation noise, sigma / voxel size", 0.0, 100.0);
  flags.add_string("config", "",
                   "parameter file for every run (see ports/linux/config/thesis.cfg)");
  flags.add_output_dir("out", "out/experiments", "one sub-folder per run plus report.md");
}

std::string pct(double v) {
  char b[32];
  std::snprintf(b, sizeof b, "%.0f%%", 100.0 * v);
  return b;
}
std::string fixed(double v, int digits = 2) {
  if (!std::isfinite(v)) return "-";
  char b[32];
  std::snprintf(b, sizeof b, "%.*f", digits, v);
  return b;
}

// A few numbers read back from a run's metrics.json (for --reuse and the summary).
struct RunNumbers {
  bool ok = false;
  unsigned collisions = 0;
  double return_home = 0, latency_median = NAN, replan_median = 0, replan_p99 = 0, replan_max = 0,
         staleness = 0, brier_fo = 0, brier_of = 0;
  std::size_t latency_count = 0;
  std::map<std::string, double> regions;
  std::map<std::string, double> region_voxel_rates;
  std::string dynamic_region;
};

RunNumbers numbers_of(const explore_port::MissionResult& r) {
  RunNumbers n;
  n.ok = true;
  n.collisions = r.collisions;
  n.return_home = r.return_home_rate;
  std::vector<double> lat(r.latencies.begin(), r.latencies.end());
  const explore_port::Summary l = explore_port::summarise(lat);
  n.latency_count = l.count;
  if (l.count) n.latency_median = l.median;
  const explore_port::Summary p = explore_port::summarise(r.replan_ms);
  n.replan_median = p.median;
  n.replan_p99 = p.p99;
  n.replan_max = p.max;
  n.staleness = r.staleness_mean;
  n.brier_fo = r.brier_fo;
  n.brier_of = r.brier_of;
  n.regions = r.regions;
  n.region_voxel_rates = r.region_voxel_rates;
  n.dynamic_region = r.dynamic_region;
  return n;
}

int run(CommandContext& context) {
  const FlagSet& flags = context.flags;
  std::vector<std::string> envs;
  {
    std::string s = flags.get_string("envs");
    std::size_t start = 0;
    while (start <= s.size()) {
      const std::size_t comma = s.find(',', start);
      const std::string e =
          s.substr(start, comma == std::string::npos ? std::string::npos : comma - start);
      if (!e.empty()) {
        if (sim::find_builtin_world(e) == nullptr ||
            sim::find_builtin_world(e + "-dynamic") == nullptr) {
          return usage_error(context, "envs",
                             "no built-in world pair '" + e + "' / '" + e + "-dynamic'");
        }
        envs.push_back(e);
      }
      if (comma == std::string::npos) break;
      start = comma + 1;
    }
  }
  const std::string out = flags.get_string("out");
  const std::vector<Run> runs = thesis_runs(envs);
  std::map<std::string, RunNumbers> results;
  Progress progress("experiments", runs.size(), "runs");
  std::size_t done = 0;

  // The report: pictures side by side, metrics, and the targets of issue 6. Rewritten after
  // every run, so that an interrupted campaign still leaves a report of what ran.
  auto write_report = [&]() {
    std::ofstream f(out + "/report.md");
    f << "# Exploration experiments (thesis §4.2)\n\n";
    f << "Reproduce: `revisit experiments --sessions " << flags.get_int("sessions") << " --envs "
      << flags.get_string("envs") << " --seed " << flags.get_int("seed") << " --out " << out
      << "`. Each run's own report, metrics.json and per-session CSV are in its folder.\n\n";
    bool all_safe = true;
    for (const std::string& env : envs) {
      f << "## " << env << "\n\n";
      f << "| no objects | static objects, gain off | dynamic objects, gain off | dynamic objects, "
           "gain on (thesis) | dynamic objects, gated gain (Revisit) | dynamic objects, "
           "revisit-first "
           "(Revisit) |\n|---|---|---|---|---|---|\n|";
      const std::string ids[6] = {env + "-none",          env + "-static-off",
                                  env + "-dynamic-off",   env + "-dynamic-on",
                                  env + "-dynamic-gated", env + "-dynamic-revisit"};
      for (const std::string& id : ids) f << " ![" << id << "](" << id << "/visitation.png) |";
      f << "\n\n| metric | no objects | static, off | dynamic, off | dynamic, on | dynamic, gated "
           "| dynamic, revisit-first |\n|---|---|---|---|---|---|---|\n";
      auto row = [&](const std::string& name, auto value) {
        f << "| " << name << " |";
        for (const std::string& id : ids) {
          f << " " << (results.count(id) ? value(results.at(id)) : std::string("not run")) << " |";
        }
        f << "\n";
      };
      row("collisions", [](const RunNumbers& n) { return std::to_string(n.collisions); });
      row("return home", [](const RunNumbers& n) { return pct(n.return_home); });
      std::vector<std::string> region_names;
      std::string dyn_region;
      for (const std::string& id : ids) {
        if (!results.count(id)) continue;
        if (region_names.empty()) {
          for (const auto& [name, rate] : results.at(id).regions) region_names.push_back(name);
        }
        if (!results.at(id).dynamic_region.empty()) dyn_region = results.at(id).dynamic_region;
      }
      for (const std::string& g : region_names) {
        row("region " + g + (g == dyn_region ? " (dynamic objects)" : ""),
            [&](const RunNumbers& n) { return fixed(n.regions.count(g) ? n.regions.at(g) : NAN); });
      }
      for (const std::string& g : region_names) {
        row("mean voxel visitation " + g, [&](const RunNumbers& n) {
          return fixed(n.region_voxel_rates.count(g) ? n.region_voxel_rates.at(g) : NAN);
        });
      }
      row("detection latency, median sessions, fractional (changes)", [](const RunNumbers& n) {
        return n.latency_count
                   ? fixed(n.latency_median, 1) + " (" + std::to_string(n.latency_count) + ")"
                   : std::string("-");
      });
      row("staleness mean", [](const RunNumbers& n) { return fixed(n.staleness, 4); });
      row("Brier p_fo / p_of",
          [](const RunNumbers& n) { return fixed(n.brier_fo, 3) + " / " + fixed(n.brier_of, 3); });
      row("replan ms median / p99 / max", [](const RunNumbers& n) {
        return fixed(n.replan_median) + " / " + fixed(n.replan_p99) + " / " + fixed(n.replan_max);
      });
      f << "\n";
      for (const std::string& id : ids) {
        if (!results.count(id)) continue;
        all_safe = all_safe && results.at(id).collisions == 0 && results.at(id).return_home == 1.0;
      }
    }

    // Targets.
    f << "## Targets (issue 6)\n\n| target | measured | met |\n|---|---|---|\n";
    auto target = [&](const std::string& what, const std::string& measured, bool met) {
      f << "| " << what << " | " << measured << " | " << (met ? "yes" : "**no**") << " |\n";
    };
    {
      unsigned collisions = 0;
      double worst_home = 1.0;
      for (const auto& [id, n] : results) {
        collisions += n.collisions;
        worst_home = std::min(worst_home, n.return_home);
      }
      target("0 collisions, 100% return home in every run",
             std::to_string(collisions) + " collisions, worst return home " + pct(worst_home),
             all_safe);
    }
    if (results.count("empty-room-none")) {
      const RunNumbers& n = results["empty-room-none"];
      double mean = 0;
      for (const auto& [g, r] : n.regions) mean += r;
      mean /= std::max<std::size_t>(1, n.regions.size());
      bool met = mean > 0;
      std::string m;
      for (const auto& [g, r] : n.regions) {
        met = met && std::fabs(r - mean) <= 0.25 * mean;
        m += g + " " + fixed(r) + " ";
      }
      target("empty room, no objects: every region within ±25% of the mean",
             m + "(mean " + fixed(mean) + ")", met);
    }
    if (results.count("four-rooms-none")) {
      const RunNumbers& n = results["four-rooms-none"];
      bool met = true;
      std::string m;
      for (const auto& [g, r] : n.regions) {
        if (g == "centre") continue;
        met = met && r >= 0.20 && r <= 0.30;
        m += g + " " + fixed(r) + " ";
      }
      target("four rooms, no objects: each room visited in 20–30% of sessions", m, met);
    }
    for (const std::string& env : envs) {
      for (const char* gain : {"on", "gated", "revisit"}) {
        const std::string on_id = env + "-dynamic-" + gain;
        if (!results.count(env + "-dynamic-off") || !results.count(on_id)) continue;
        const RunNumbers& off = results.at(env + "-dynamic-off");
        const RunNumbers& on = results.at(on_id);
        const std::string g = off.dynamic_region;
        if (g.empty()) continue;
        const std::string mode = gain;
        const std::string what = env + ", " +
                                 (mode == "on"      ? "thesis gain"
                                  : mode == "gated" ? "gated gain"
                                                    : "revisit-first");
        const double r_off = off.regions.count(g) ? off.regions.at(g) : 0.0;
        const double r_on = on.regions.count(g) ? on.regions.at(g) : 0.0;
        target(what + ": dynamic region (" + g + ") visitation ≥ 1.5× with the gain on",
               fixed(r_on) + " on vs " + fixed(r_off) + " off (" +
                   (r_off > 0 ? fixed(r_on / r_off) + "×" : std::string("off = 0")) + ")",
               r_off > 0 ? r_on >= 1.5 * r_off : r_on > 0);
        bool others = true;
        std::string m;
        for (const auto& [name, rate] : off.regions) {
          if (name == g) continue;
          const double r2 = on.regions.count(name) ? on.regions.at(name) : 0.0;
          others = others && r2 >= 0.5 * rate;
          m += name + " " + fixed(r2) + "/" + fixed(rate) + " ";
        }
        target(what + ": no other region below 50% of its gain-off rate (on/off)", m, others);
        const bool have = off.latency_count && on.latency_count;
        target(
            what + ": median detection latency on ≤ 0.6× off",
            have ? fixed(on.latency_median, 2) + " vs " + fixed(off.latency_median, 2) + " sessions"
                 : std::string("no changes measured"),
            have && on.latency_median <= 0.6 * off.latency_median);
      }
    }
    f << "\nThe replan-time target (≤ 20 ms median at the thesis configuration) is measured by "
         "`revisit-bench-explore`; the replan times above include growing the tree on the live "
         "map of each run.\n";
  };
  for (const Run& run : runs) {
    const std::string dir = out + "/" + run.id;
    ::mkdir(dir.c_str(), 0755);
    explore_port::MissionConfig cfg = explore_port::default_mission_config();
    std::string error;
    if (!flags.get_string("config").empty() &&
        !explore_port::load_config_file(flags.get_string("config"), cfg, &error)) {
      return usage_error(context, "config", error);
    }
    cfg.world = run.world;
    cfg.sessions = static_cast<int>(flags.get_int("sessions"));
    cfg.seed = static_cast<std::uint64_t>(flags.get_int("seed"));
    cfg.static_objects = run.static_objects;
    cfg.explorer.gain.dynamic_on = run.gain != "off";
    if (run.gain == "gated") explore_port::use_gated_dynamic_gain(&cfg.explorer.gain);
    if (run.gain == "revisit") explore_port::use_revisit_first(&cfg.explorer);
    cfg.sensor_noise_ratio = flags.get_double("sensor-noise");
    cfg.localisation_noise_ratio = flags.get_double("loc-noise");
    sim::WorldParseResult world = sim::load_world(run.world);
    if (!world.ok) return failure(context, "cannot load world " + run.world);
    explore_port::RunLabel label;
    label.title = run.world + ", " + run.setup;
    label.flags =
        "revisit explore --world " + run.world + " --sessions " + std::to_string(cfg.sessions) +
        " --objects " + (run.static_objects ? "static" : "dynamic") + " --dynamic-gain " +
        run.gain + " --seed " + std::to_string(cfg.seed) + " --sensor-noise " +
        format_double(cfg.sensor_noise_ratio) + " --loc-noise " +
        format_double(cfg.localisation_noise_ratio) +
        (flags.get_string("config").empty() ? "" : " --config " + flags.get_string("config")) +
        " --out " + dir;
    explore_port::MissionResult result;
    const bool ok = explore_port::run_mission(cfg, world.world, &result, nullptr, &error);
    if (!ok) std::fprintf(stderr, "\nrevisit experiments: %s: %s\n", run.id.c_str(), error.c_str());
    std::string warnings;
    explore_port::write_mission_outputs(dir, result, label, explore_port::describe_config(cfg),
                                        &warnings);
    if (!warnings.empty()) std::fprintf(stderr, "\nrevisit experiments: %s", warnings.c_str());
    results[run.id] = numbers_of(result);
    results[run.id].ok = ok;
    write_report();
    progress.update(++done);
  }
  progress.finish();
  write_report();
  context.outputs.wrote(out + "/report.md", "every heat map and metric side by side, targets");
  return kExitOk;
}

}  // namespace

const Command& command_experiments() {
  static const Command command{"experiments",
                               "the thesis's exploration experiments (4.2): 3 environments x 4 "
                               "setups, Revisit's gated gain and revisit-first, one report",
                               declare, run};
  return command;
}

}  // namespace revisit::cli
