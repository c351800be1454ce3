// revisit experiments: the thesis's exploration experiments (§4.2): three environments x
// {no objects, static objects + dynamic gain off, dynamic objects + gain off, dynamic + gain on},
// plus dynamic objects with Revisit's gated gain and with its revisits (--setups
// chooses among them), one report with every heat map and the metrics side by side, checked
// against issue 6's targets; with --seeds the whole campaign once per seed and the targets per
// seed.
#include <sys/stat.h>

#include <algorithm>
#include <cstdio>
#include <map>

#include "core/map/voxel.hpp"
#include "ports/linux/cli/command.hpp"
#include "ports/linux/cli/progress.hpp"
#include "ports/linux/explore/experiments_report.hpp"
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

std::vector<Run> thesis_runs(const std::vector<std::string>& envs,
                             const std::vector<std::string>& setups) {
  std::vector<Run> runs;
  for (const std::string& env : envs) {
    for (const explore_port::ExperimentSetup& s : explore_port::experiment_setups()) {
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

// One campaign: every selected setup of every environment at one seed.
struct Campaign {
  explore_port::CampaignReport report;  // environments, setups, the command that reruns it
  std::vector<Run> runs;
  std::uint64_t seed = 1;
  std::string out;  // its runs' folders and report.md
};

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
std::map<std::string, explore_port::RunNumbers> run_campaign(
    const FlagSet& flags, const Campaign& c, const explore_port::MissionConfig& base,
    Progress& progress, std::size_t* done) {
  std::map<std::string, explore_port::RunNumbers> results;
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
    if (run.gain == "revisit") explore_port::use_revisits(&cfg.explorer);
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
    results[run.id] = explore_port::numbers_of(result);
    explore_port::write_campaign_report(c.out, c.report, results);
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
  for (std::size_t i = 0; i < envs.size(); ++i) {
    if (std::find(envs.begin(), envs.begin() + static_cast<std::ptrdiff_t>(i), envs[i]) !=
        envs.begin() + static_cast<std::ptrdiff_t>(i)) {
      return usage_error(context, "envs", envs[i] + " is given twice");
    }
  }
  const std::vector<std::string> setups = split_list(flags.get_string("setups"));
  for (const std::string& name : setups) {
    if (explore_port::find_experiment_setup(name) == nullptr) {
      std::string known;
      for (const explore_port::ExperimentSetup& s : explore_port::experiment_setups()) {
        known += std::string(known.empty() ? "" : ", ") + s.name;
      }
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
  std::vector<std::vector<explore_port::TargetCheck>> checks;
  for (std::uint64_t seed : seeds) {
    Campaign c;
    c.report.envs = envs;
    c.report.setups = setups;
    c.runs = runs;
    c.seed = seed;
    c.out = per_seed ? out + "/seed-" + std::to_string(seed) : out;
    c.report.reproduce = reproduce_line(flags, "--seed " + std::to_string(seed), c.out);
    checks.push_back(
        explore_port::check_targets(envs, run_campaign(flags, c, base, progress, &done)));
    if (per_seed) {
      explore_port::write_seed_summary(
          out, reproduce_line(flags, "--seeds " + flags.get_string("seeds"), out), seeds, checks);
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
                               "setups, Revisit's gated gain and revisits, one report",
                               declare, run};
  return command;
}

}  // namespace revisit::cli
