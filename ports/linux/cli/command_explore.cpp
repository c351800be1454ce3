// revisit explore: simulated long-term exploration missions (thesis §4.2) with metrics and
// heat maps. Without flags: a one-minute demo in four-rooms with dynamic boxes.
#include <cstdio>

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

void declare(FlagSet& flags) {
  flags.add_string("world", "four-rooms-dynamic",
                   "built-in world (empty-room, four-rooms, apartment, each also -dynamic) or a "
                   "world file");
  flags.add_int("sessions", 24, "number of sessions", 1, kMaxSessions);
  flags.add_enum("dynamic-gain", "revisit", {"revisit", "on", "off", "gated"},
                 "how the planner uses what the map learnt of changes: revisit (Revisit's: the "
                 "thesis gain, and each session flies to the view of the likeliest changes on "
                 "its way home), the thesis's dynamic gain term on or off, or gated (the term "
                 "only where the map saw changes, once per block and session, w_beta 200)");
  flags.add_enum("objects", "dynamic", {"dynamic", "static"},
                 "dynamic boxes redrawn every session, or always present");
  flags.add_double("sensor-noise", 0.0, "per-point range noise, sigma / voxel size", 0.0, 100.0);
  flags.add_double("loc-noise", 0.0, "per-scan localisation noise, sigma / voxel size", 0.0, 100.0);
  flags.add_int("seed", 1, "seed of the world's redraws, the planner and the noise", 0, INT64_MAX);
  flags.add_string("config", "",
                   "parameter file (name = value lines; see ports/linux/config/thesis.cfg)");
  flags.add_output_dir("out", "out/explore", "folder for metrics.json, report.md and the PNGs");
}

int run(CommandContext& context) {
  const FlagSet& flags = context.flags;
  explore_port::MissionConfig cfg = explore_port::default_mission_config();
  std::string error;
  if (!flags.get_string("config").empty() &&
      !explore_port::load_config_file(flags.get_string("config"), cfg, &error)) {
    return usage_error(context, "config", error);
  }
  cfg.world = flags.get_string("world");
  cfg.sessions = static_cast<int>(flags.get_int("sessions"));
  cfg.seed = static_cast<std::uint64_t>(flags.get_int("seed"));
  cfg.static_objects = flags.get_string("objects") == "static";
  cfg.sensor_noise_ratio = flags.get_double("sensor-noise");
  cfg.localisation_noise_ratio = flags.get_double("loc-noise");
  const std::string dynamic_gain = flags.get_string("dynamic-gain");
  if (flags.is_set("dynamic-gain") || flags.get_string("config").empty()) {
    cfg.explorer.gain.dynamic_on = dynamic_gain != "off";
    if (dynamic_gain == "gated") explore_port::use_gated_dynamic_gain(&cfg.explorer.gain);
    if (dynamic_gain == "revisit") explore_port::use_revisits(&cfg.explorer);
  }
  const std::string gain_mode = cfg.explorer.revisit.enabled    ? "revisit"
                                : !cfg.explorer.gain.dynamic_on ? "off"
                                : dynamic_gain == "gated"       ? "gated"
                                                                : "on";
  sim::WorldParseResult world = sim::load_world(cfg.world);
  if (!world.ok) {
    for (const sim::WorldError& e : world.errors) std::fprintf(stderr, "%s\n", e.text().c_str());
    return usage_error(context, "world", "cannot load '" + cfg.world + "'");
  }
  const std::string dir = flags.get_string("out");
  explore_port::RunLabel label;
  label.title = world.world.name + ", " +
                (world.world.dynamic_count() == 0 ? "no objects"
                 : cfg.static_objects             ? "static objects"
                                                  : "dynamic objects") +
                ", dynamic gain " + gain_mode;
  label.flags =
      "revisit explore --world " + cfg.world + " --sessions " + std::to_string(cfg.sessions) +
      " --objects " + flags.get_string("objects") + " --dynamic-gain " + gain_mode +
      " --sensor-noise " + format_double(cfg.sensor_noise_ratio) + " --loc-noise " +
      format_double(cfg.localisation_noise_ratio) + " --seed " + std::to_string(cfg.seed) +
      (flags.get_string("config").empty() ? "" : " --config " + flags.get_string("config")) +
      " --out " + dir;

  explore_port::MissionResult result;
  Progress progress("explore " + world.world.name, static_cast<std::uint64_t>(cfg.sessions),
                    "sessions");
  const bool ok = explore_port::run_mission(
      cfg, world.world, &result,
      [&](int done) { progress.update(static_cast<std::uint64_t>(done)); }, &error);
  progress.finish();
  if (!ok && result.records.empty()) return failure(context, error);
  if (!ok) std::fprintf(stderr, "revisit explore: %s (writing what was measured)\n", error.c_str());
  std::string warnings;
  for (const auto& [path, what] : explore_port::write_mission_outputs(
           dir, result, label, explore_port::describe_config(cfg), &warnings)) {
    context.outputs.wrote(path, what);
  }
  if (!warnings.empty()) std::fprintf(stderr, "revisit explore: %s", warnings.c_str());
  const explore_port::Summary p = explore_port::summarise(result.replan_ms);
  std::fprintf(stderr,
               "%d sessions: %u collisions, %.0f%% returned home, replan median %.2f ms "
               "(max %.2f), %.1f s\n",
               result.sessions, result.collisions, 100.0 * result.return_home_rate, p.median, p.max,
               result.wall_time_s);
  // The visitation per region and the detection latency: what the report's tables lead with.
  std::string regions;
  for (const auto& [name, rate] : result.regions) {
    char cell[96];
    std::snprintf(cell, sizeof cell, "%s%s %.2f%s", regions.empty() ? "" : ", ", name.c_str(), rate,
                  name == result.dynamic_region ? " (dynamic)" : "");
    regions += cell;
  }
  if (!regions.empty()) std::fprintf(stderr, "regions visited: %s\n", regions.c_str());
  if (!result.latencies.empty()) {
    const explore_port::Summary l = explore_port::summarise(result.latencies);
    std::fprintf(stderr, "change-detection latency: median %.2f sessions over %zu changes\n",
                 l.median, result.latencies.size());
  }
  return ok ? kExitOk : kExitFailure;
}

}  // namespace

const Command& command_explore() {
  static const Command command{"explore",
                               "simulated long-term exploration missions with heat maps and "
                               "metrics (thesis 4.2)",
                               declare, run};
  return command;
}

}  // namespace revisit::cli
