// revisit experiments: the thesis's exploration experiments (§4.2): three environments x
// {no objects, static objects + dynamic gain off, dynamic objects + gain off, dynamic + gain on},
// plus dynamic objects with Revisit's gated gain and with its revisit-first sessions (--setups
// chooses among them), one report with every heat map and the metrics side by side, checked
// against issue 6's targets; with --seeds the whole campaign once per seed and the targets per
// seed.
#include <sys/stat.h>

#include <algorithm>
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

// The setups of each environment, by the name --setups takes (the folder is ENV-NAME).
struct Setup {
  const char* name;
  const char* label;    // the run's title
  const char* picture;  // heading over its heat map in the report
  const char* column;   // heading of its metrics column
  bool dynamic_world;
  bool static_objects;
  const char* gain;
};
constexpr Setup kSetups[] = {
    {"none", "no objects", "no objects", "no objects", false, false, "off"},
    {"static-off", "static objects, gain off", "static objects, gain off", "static, off", true,
     true, "off"},
    {"dynamic-off", "dynamic objects, gain off", "dynamic objects, gain off", "dynamic, off", true,
     false, "off"},
    {"dynamic-on", "dynamic objects, gain on", "dynamic objects, gain on (thesis)", "dynamic, on",
     true, false, "on"},
    {"dynamic-gated", "dynamic objects, gated gain", "dynamic objects, gated gain (Revisit)",
     "dynamic, gated", true, false, "gated"},
    {"dynamic-revisit", "dynamic objects, thesis gain with revisit-first sessions",
     "dynamic objects, revisit-first (Revisit)", "dynamic, revisit-first", true, false, "revisit"},
};

const Setup* find_setup(const std::string& name) {
  for (const Setup& s : kSetups) {
    if (name == s.name) return &s;
  }
  return nullptr;
}

std::vector<Run> thesis_runs(const std::vector<std::string>& envs,
                             const std::vector<std::string>& setups) {
  std::vector<Run> runs;
  for (const std::string& env : envs) {
    for (const Setup& s : kSetups) {
      if (std::find(setups.begin(), setups.end(), s.name) == setups.end()) continue;
      runs.push_back({env + "-" + s.name, s.dynamic_world ? env + "-dynamic" : env, s.label,
                      s.static_objects, s.gain});
    }
  }
  return runs;
}

// The non-empty items of a comma-separated list.
std::vector<std::string> split_list(const std::string& s) {
  std::vector<std::string> items;
  std::size_t start = 0;
  while (start <= s.size()) {
    const std::size_t comma = s.find(',', start);
    std::string item =
        s.substr(start, comma == std::string::npos ? std::string::npos : comma - start);
    if (!item.empty()) items.push_back(std::move(item));
    if (comma == std::string::npos) break;
    start = comma + 1;
  }
  return items;
}

void declare(FlagSet& flags) {
  flags.add_int("sessions", 100, "sessions per run (thesis: 100-150)", 1, kMaxSessions);
  flags.add_string("envs", "empty-room,four-rooms,apartment", "comma-separated environments");
  flags.add_string("setups", "none,static-off,dynamic-off,dynamic-on,dynamic-gated,dynamic-revisit",
                   "comma-separated setups of each environment");
  flags.add_int("seed", 1, "seed of every run", 0, INT64_MAX);
  flags.add_string("seeds", "",
                   "comma-separated seeds: the whole campaign once per seed (in seed-N/), and a "
                   "report of the targets per seed; overrides --seed");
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

// The numbers of a run that the report compares.
struct RunNumbers {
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

// One campaign: every selected setup of every environment at one seed.
struct Campaign {
  std::vector<std::string> envs;
  std::vector<std::string> setups;
  std::vector<Run> runs;
  std::uint64_t seed = 1;
  std::string out;        // its runs' folders and report.md
  std::string reproduce;  // the command that reruns it
};

struct TargetCheck {
  std::string what;
  std::string measured;
  bool met = false;
};

// Issue 6's targets, for the runs that were made (a target whose runs are missing is left out).
std::vector<TargetCheck> check_targets(const std::vector<std::string>& envs,
                                       const std::map<std::string, RunNumbers>& results) {
  std::vector<TargetCheck> checks;
  auto target = [&](const std::string& what, const std::string& measured, bool met) {
    checks.push_back({what, measured, met});
  };
  if (!results.empty()) {
    unsigned collisions = 0;
    double worst_home = 1.0;
    for (const auto& [id, n] : results) {
      collisions += n.collisions;
      worst_home = std::min(worst_home, n.return_home);
    }
    target("0 collisions, 100% return home in every run",
           std::to_string(collisions) + " collisions, worst return home " + pct(worst_home),
           collisions == 0 && worst_home == 1.0);
  }
  if (results.count("empty-room-none")) {
    const RunNumbers& n = results.at("empty-room-none");
    double mean = 0;
    for (const auto& [g, r] : n.regions) mean += r;
    mean /= static_cast<double>(std::max<std::size_t>(1, n.regions.size()));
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
    const RunNumbers& n = results.at("four-rooms-none");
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
      target(what + ": median detection latency on ≤ 0.6× off",
             have
                 ? fixed(on.latency_median, 2) + " vs " + fixed(off.latency_median, 2) + " sessions"
                 : std::string("no changes measured"),
             have && on.latency_median <= 0.6 * off.latency_median);
    }
  }
  return checks;
}

// The report: pictures side by side, metrics, and the targets of issue 6.
void write_report(const Campaign& c, const std::map<std::string, RunNumbers>& results) {
  std::ofstream f(c.out + "/report.md");
  f << "# Exploration experiments (thesis §4.2)\n\n";
  f << "Reproduce: `" << c.reproduce
    << "`. Each run's own report, metrics.json and per-session CSV are in its folder.\n\n";
  std::vector<const Setup*> setups;
  for (const Setup& s : kSetups) {
    if (std::find(c.setups.begin(), c.setups.end(), s.name) != c.setups.end()) setups.push_back(&s);
  }
  for (const std::string& env : c.envs) {
    f << "## " << env << "\n\n|";
    for (const Setup* s : setups) f << " " << s->picture << " |";
    f << "\n|";
    for (std::size_t i = 0; i < setups.size(); ++i) f << "---|";
    f << "\n|";
    std::vector<std::string> ids;
    for (const Setup* s : setups) ids.push_back(env + "-" + s->name);
    for (const std::string& id : ids) f << " ![" << id << "](" << id << "/visitation.png) |";
    f << "\n\n| metric |";
    for (const Setup* s : setups) f << " " << s->column << " |";
    f << "\n|---|";
    for (std::size_t i = 0; i < setups.size(); ++i) f << "---|";
    f << "\n";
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
  }
  f << "## Targets (issue 6)\n\n| target | measured | met |\n|---|---|---|\n";
  for (const TargetCheck& t : check_targets(c.envs, results)) {
    f << "| " << t.what << " | " << t.measured << " | " << (t.met ? "yes" : "**no**") << " |\n";
  }
  f << "\nThe replan-time target (≤ 20 ms median at the thesis configuration) is measured by "
       "`revisit-bench-explore`; the replan times above include growing the tree on the live "
       "map of each run.\n";
}

// With several seeds: each target per seed, and in how many seeds it was met.
void write_seed_summary(const std::string& out, const std::string& reproduce,
                        const std::vector<std::uint64_t>& seeds,
                        const std::vector<std::vector<TargetCheck>>& checks) {
  std::vector<std::string> whats;
  for (const auto& per_seed : checks) {
    for (const TargetCheck& t : per_seed) {
      if (std::find(whats.begin(), whats.end(), t.what) == whats.end()) whats.push_back(t.what);
    }
  }
  std::ofstream f(out + "/report.md");
  f << "# Exploration experiments over " << seeds.size() << " seeds\n\n";
  f << "Reproduce: `" << reproduce << "`. Each seed's campaign, with its heat maps and metrics, is "
    << "in its folder:";
  for (std::uint64_t seed : seeds) {
    f << " [seed " << seed << "](seed-" << seed << "/report.md)";
  }
  f << ".\n\n## Targets (issue 6) per seed\n\n| target |";
  for (std::uint64_t seed : seeds) f << " seed " << seed << " |";
  f << " met in |\n|---|";
  for (std::size_t i = 0; i < seeds.size(); ++i) f << "---|";
  f << "---|\n";
  for (const std::string& what : whats) {
    f << "| " << what << " |";
    std::size_t met = 0, measured = 0;
    for (const auto& per_seed : checks) {
      const auto t = std::find_if(per_seed.begin(), per_seed.end(),
                                  [&](const TargetCheck& c) { return c.what == what; });
      if (t == per_seed.end()) {
        f << " not run |";
        continue;
      }
      ++measured;
      met += t->met ? 1u : 0u;
      f << " " << (t->met ? "yes" : "**no**") << ": " << t->measured << " |";
    }
    f << " " << met << " of " << measured << " |\n";
  }
}

// `revisit experiments ...` with this campaign's settings.
std::string reproduce_line(const FlagSet& flags, const std::string& seeds_flag,
                           const std::string& out) {
  std::string line = "revisit experiments --sessions " + std::to_string(flags.get_int("sessions")) +
                     " --envs " + flags.get_string("envs") + " --setups " +
                     flags.get_string("setups") + " " + seeds_flag;
  if (flags.get_double("sensor-noise") != 0.0) {
    line += " --sensor-noise " + format_double(flags.get_double("sensor-noise"));
  }
  if (flags.get_double("loc-noise") != 0.0) {
    line += " --loc-noise " + format_double(flags.get_double("loc-noise"));
  }
  if (!flags.get_string("config").empty()) line += " --config " + flags.get_string("config");
  return line + " --out " + out;
}

// Runs one campaign, rewriting its report after every run (an interrupted campaign still leaves
// a report of what ran).
std::map<std::string, RunNumbers> run_campaign(const FlagSet& flags, const Campaign& c,
                                               const explore_port::MissionConfig& base,
                                               Progress& progress, std::size_t* done) {
  std::map<std::string, RunNumbers> results;
  ::mkdir(c.out.c_str(), 0755);
  for (const Run& run : c.runs) {
    const std::string dir = c.out + "/" + run.id;
    ::mkdir(dir.c_str(), 0755);
    explore_port::MissionConfig cfg = base;
    cfg.world = run.world;
    cfg.seed = c.seed;
    cfg.static_objects = run.static_objects;
    cfg.explorer.gain.dynamic_on = run.gain != "off";
    if (run.gain == "gated") explore_port::use_gated_dynamic_gain(&cfg.explorer.gain);
    if (run.gain == "revisit") explore_port::use_revisit_first(&cfg.explorer);
    std::string error;
    sim::WorldParseResult world = sim::load_world(run.world);
    explore_port::MissionResult result;
    bool ok = world.ok;
    if (!world.ok) {
      error = "cannot load world " + run.world;
    } else {
      ok = explore_port::run_mission(cfg, world.world, &result, nullptr, &error);
    }
    if (!ok) std::fprintf(stderr, "\nrevisit experiments: %s: %s\n", run.id.c_str(), error.c_str());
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
    std::string warnings;
    explore_port::write_mission_outputs(dir, result, label, explore_port::describe_config(cfg),
                                        &warnings);
    if (!warnings.empty()) std::fprintf(stderr, "\nrevisit experiments: %s", warnings.c_str());
    results[run.id] = numbers_of(result);
    write_report(c, results);
    progress.update(++*done);
  }
  return results;
}

int run(CommandContext& context) {
  const FlagSet& flags = context.flags;
  std::vector<std::string> envs = split_list(flags.get_string("envs"));
  for (const std::string& e : envs) {
    if (sim::find_builtin_world(e) == nullptr ||
        sim::find_builtin_world(e + "-dynamic") == nullptr) {
      return usage_error(context, "envs",
                         "no built-in world pair '" + e + "' / '" + e + "-dynamic'");
    }
  }
  if (envs.empty()) return usage_error(context, "envs", "no environment given");
  const std::vector<std::string> setups = split_list(flags.get_string("setups"));
  for (const std::string& name : setups) {
    if (find_setup(name) == nullptr) {
      std::string known;
      for (const Setup& s : kSetups) known += std::string(known.empty() ? "" : ", ") + s.name;
      return usage_error(context, "setups",
                         "unknown setup '" + printable_text(name, 40) + "' (one of " + known + ")");
    }
  }
  if (setups.empty()) return usage_error(context, "setups", "no setup given");
  std::vector<std::uint64_t> seeds;
  for (const std::string& text : split_list(flags.get_string("seeds"))) {
    std::int64_t seed = 0;
    if (!parse_int(text, &seed) || seed < 0) {
      return usage_error(context, "seeds",
                         "'" + printable_text(text, 40) + "' is not a whole number >= 0");
    }
    if (std::find(seeds.begin(), seeds.end(), static_cast<std::uint64_t>(seed)) != seeds.end()) {
      return usage_error(context, "seeds", "seed " + text + " is given twice");
    }
    seeds.push_back(static_cast<std::uint64_t>(seed));
  }
  const bool per_seed = !seeds.empty();
  if (!per_seed) seeds.push_back(static_cast<std::uint64_t>(flags.get_int("seed")));

  explore_port::MissionConfig base = explore_port::default_mission_config();
  std::string error;
  if (!flags.get_string("config").empty() &&
      !explore_port::load_config_file(flags.get_string("config"), base, &error)) {
    return usage_error(context, "config", error);
  }
  base.sessions = static_cast<int>(flags.get_int("sessions"));
  base.sensor_noise_ratio = flags.get_double("sensor-noise");
  base.localisation_noise_ratio = flags.get_double("loc-noise");

  const std::string out = flags.get_string("out");
  const std::vector<Run> runs = thesis_runs(envs, setups);
  Progress progress("experiments", runs.size() * seeds.size(), "runs");
  std::size_t done = 0;
  std::vector<std::vector<TargetCheck>> checks;
  for (std::uint64_t seed : seeds) {
    Campaign c;
    c.envs = envs;
    c.setups = setups;
    c.runs = runs;
    c.seed = seed;
    c.out = per_seed ? out + "/seed-" + std::to_string(seed) : out;
    c.reproduce = reproduce_line(flags, "--seed " + std::to_string(seed), c.out);
    checks.push_back(check_targets(envs, run_campaign(flags, c, base, progress, &done)));
    if (per_seed) {
      write_seed_summary(out, reproduce_line(flags, "--seeds " + flags.get_string("seeds"), out),
                         seeds, checks);
    }
  }
  progress.finish();
  if (per_seed) {
    for (std::uint64_t seed : seeds) {
      const std::string dir = out + "/seed-" + std::to_string(seed);
      context.outputs.wrote(dir + "/report.md", "seed " + std::to_string(seed) + "'s campaign");
    }
    context.outputs.wrote(out + "/report.md", "the targets per seed");
  } else {
    context.outputs.wrote(out + "/report.md", "every heat map and metric side by side, targets");
  }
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
