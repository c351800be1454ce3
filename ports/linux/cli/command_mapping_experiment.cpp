// revisit mapping-experiment: the thesis's mapping experiment (§4.1, Table 4.2, Fig. 4.3-4.5):
// how well the map learns p_fo / p_of of a wall that appears with probability P under noise.
#include <cmath>
#include <cstdio>
#include <cstdlib>
#include <filesystem>
#include <fstream>
#include <sstream>
#include <string>
#include <vector>

#include "core/map/voxel.hpp"
#include "ports/linux/cli/command.hpp"
#include "ports/linux/cli/progress.hpp"
#include "ports/linux/sim/builtin_worlds.hpp"
#include "ports/linux/sim/mapping_experiment.hpp"

namespace revisit::cli {
namespace {

// A mission cannot run more sessions than the map can number.
constexpr int kMaxSessions = static_cast<int>(map::kMaxSessionNumber);

namespace fs = std::filesystem;
using sim::kLayerCount;
using sim::mapping_layer_name;

const double kPresences[4] = {0.15, 0.50, 0.85, 1.00};
const double kNoises[2] = {0.5, 1.0};
const char* const kPresets[2] = {"fast", "default"};

// Thesis Table 4.2, errors in percent: [noise 0.5 / 1][wall / 1F][fast / default][p_fo / p_of]
// [presence 15 / 50 / 85 / 100 %].
const double kThesis[2][2][2][2][4] = {
    {{{{2.6, 6.5, 15, 14}, {2.1, 7.6, 12, 15}}, {{9.5, 23, 41, 37}, {0.49, 4, 5.2, 5.7}}},
     {{{5.1, 15, 25, 30}, {45, 34, 24, 19}}, {{0.047, 0.18, 0.33, 0.46}, {3.3, 9.3, 11, 13}}}},
    {{{{6.5, 17, 35, 37}, {4.8, 19, 30, 37}}, {{15, 39, 73, 74}, {8.6, 17, 34, 43}}},
     {{{6.9, 20, 34, 41}, {45, 29, 18, 10}}, {{0.024, 0.094, 2.0, 2.6}, {14, 17, 15, 11}}}}};

struct Cell {
  std::string preset;
  double presence = 0.5;
  double noise = 0.5;
  sim::MappingExperimentResult result;
  std::string id() const {
    char buf[64];
    std::snprintf(buf, sizeof buf, "%s-p%03d-n%.2f", preset.c_str(),
                  static_cast<int>(std::lround(presence * 100)), noise);
    return buf;
  }
};

int index_of(const double* values, int n, double v) {
  for (int i = 0; i < n; ++i) {
    if (std::fabs(values[i] - v) < 1e-9) return i;
  }
  return -1;
}

// Thesis value (fraction) for a cell, or NaN where the thesis has none.
double thesis_error(const Cell& c, int layer, bool p_fo) {
  const int n = index_of(kNoises, 2, c.noise);
  const int p = index_of(kPresences, 4, c.presence);
  const int l = layer == sim::kLayerWall ? 0 : layer == sim::kLayer1F ? 1 : -1;
  const int m = c.preset == "fast" ? 0 : 1;
  if (n < 0 || p < 0 || l < 0) return std::nan("");
  return kThesis[n][l][m][p_fo ? 0 : 1][p] / 100.0;
}

std::string pct(double v) {
  if (std::isnan(v)) return "–";
  char buf[32];
  const double x = v * 100.0;
  std::snprintf(buf, sizeof buf, x < 1.0 ? "%.2g%%" : "%.2g%%", x);
  if (x >= 10.0) std::snprintf(buf, sizeof buf, "%.0f%%", x);
  return buf;
}

std::string json_number(double v) {
  if (std::isnan(v)) return "null";
  char buf[32];
  std::snprintf(buf, sizeof buf, "%.6g", v);
  return buf;
}

void declare(FlagSet& flags) {
  flags.add_enum("preset", "default", {"default", "fast"},
                 "map update preset (thesis Table 4.1); ignored with --table");
  flags.add_double("noise", 0.5,
                   "sensor noise: sigma of the range error / voxel size; ignored with --table", 0.0,
                   10.0);
  flags.add_double("presence", 0.5,
                   "probability that the wall is present in a session (0..1); ignored with --table",
                   0.0, 1.0);
  flags.add_bool(
      "table", false,
      "run every cell of thesis Table 4.2: presets x presence 15/50/85/100% x noise 0.5/1");
  flags.add_int("sessions", 200, "sessions per run", 1, kMaxSessions);
  flags.add_int("eval-from", 150, "first evaluated session (1-based); the last is --sessions", 1,
                kMaxSessions);
  flags.add_int("scans-per-session", 4, "depth scans taken in every session", 1, 1000);
  flags.add_int("width", 64, "camera width in pixels (115 deg horizontal field of view)", 8, 4096);
  flags.add_int("height", 24, "camera height in pixels (60 deg vertical field of view)", 4, 4096);
  flags.add_double("loc-noise", 0.0,
                   "localisation noise: sigma of the per-scan position offset / voxel size", 0.0,
                   10.0);
  flags.add_double("surface-offset", 0.5,
                   "shift the scene away from the sensor by this many voxels (0 = the wall's "
                   "faces lie on voxel faces, 0.5 = its front face mid-voxel)",
                   -0.99, 0.99);
  flags.add_int("seed", 1, "random seed (wall presence and noise)", 0, INT64_MAX);
  flags.add_bool("plots", true, "draw PNG plots with /usr/bin/python3 + matplotlib");
  flags.add_output_dir("out", "mapping-experiment", "output folder");
}

bool write_series(const Cell& c, const fs::path& path) {
  std::ofstream out(path);
  out << "session,wall_present";
  for (int l = 0; l < kLayerCount; ++l) {
    const std::string n = mapping_layer_name(l);
    out << "," << n << "_p_fo," << n << "_p_of," << n << "_occupied";
  }
  out << "\n";
  for (std::size_t s = 0; s < c.result.sessions.size(); ++s) {
    const sim::MappingSession& r = c.result.sessions[s];
    out << s + 1 << "," << (r.wall_present ? 1 : 0);
    for (int l = 0; l < kLayerCount; ++l) {
      out << "," << json_number(r.p_fo[l]) << "," << json_number(r.p_of[l]) << ","
          << json_number(r.occupied_share[l]);
    }
    out << "\n";
  }
  return static_cast<bool>(out);
}

std::string errors_json(const std::vector<Cell>& cells, const sim::MappingExperimentConfig& base,
                        const FlagSet& flags) {
  std::ostringstream j;
  j << "{\n  \"experiment\": \"thesis 4.1 mapping, Table 4.2\",\n";
  j << "  \"config\": {\"sessions\": " << base.sessions << ", \"eval_sessions\": ["
    << base.eval_first_session << ", " << base.eval_last_session
    << "], \"scans_per_session\": " << base.scans_per_session << ", \"width_px\": " << base.width_px
    << ", \"height_px\": " << base.height_px << ", \"voxel_size_m\": " << base.voxel_size_m
    << ", \"loc_noise_ratio\": " << json_number(base.localisation_noise_ratio)
    << ", \"surface_offset_voxels\": " << json_number(base.surface_offset_voxels)
    << ", \"seed\": " << flags.get_int("seed") << "},\n";
  j << "  \"error_definition\": \"mean over the evaluated sessions of |mean estimate over the "
       "layer's 100 voxels - ground truth|\",\n";
  j << "  \"cells\": [\n";
  for (std::size_t i = 0; i < cells.size(); ++i) {
    const Cell& c = cells[i];
    const sim::MappingExperimentResult& r = c.result;
    j << "    {\"id\": \"" << c.id() << "\", \"preset\": \"" << c.preset
      << "\", \"presence\": " << json_number(c.presence) << ", \"noise\": " << json_number(c.noise)
      << ", \"series\": \"series/" << c.id() << ".csv\""
      << ", \"sessions_with_wall\": " << r.sessions_with_wall
      << ", \"rays_per_scan\": " << r.rays_per_scan
      << ", \"dropped_updates\": " << r.dropped_updates << ",\n     \"layers\": {";
    for (int l = 0; l < kLayerCount; ++l) {
      j << (l ? ", " : "") << "\"" << mapping_layer_name(l)
        << "\": {\"error_p_fo\": " << json_number(r.error_p_fo[l])
        << ", \"error_p_of\": " << json_number(r.error_p_of[l])
        << ", \"truth_p_fo\": " << json_number(r.truth_p_fo[l])
        << ", \"truth_p_of\": " << json_number(r.truth_p_of[l])
        << ", \"thesis_error_p_fo\": " << json_number(thesis_error(c, l, true))
        << ", \"thesis_error_p_of\": " << json_number(thesis_error(c, l, false)) << "}";
    }
    j << "}}" << (i + 1 < cells.size() ? "," : "") << "\n";
  }
  j << "  ]\n}\n";
  return j.str();
}

// One Markdown table (rows: preset x parameter, columns: presence) for a noise level and layer.
void table_for(std::ostringstream& md, const std::vector<Cell>& cells, double noise, int layer) {
  md << "| map | parameter |";
  for (double p : kPresences) md << " " << std::lround(p * 100) << "% ours | thesis |";
  md << "\n|---|---|";
  for (int i = 0; i < 4; ++i) md << "---:|---:|";
  md << "\n";
  for (const char* preset : kPresets) {
    for (int fo = 1; fo >= 0; --fo) {
      md << "| " << preset << " | " << (fo ? "free→occ" : "occ→free") << " |";
      for (double p : kPresences) {
        const Cell* cell = nullptr;
        for (const Cell& c : cells) {
          if (c.preset == preset && std::fabs(c.presence - p) < 1e-9 &&
              std::fabs(c.noise - noise) < 1e-9) {
            cell = &c;
          }
        }
        if (cell == nullptr) {
          md << " | |";
          continue;
        }
        const double ours = fo ? cell->result.error_p_fo[layer] : cell->result.error_p_of[layer];
        md << " **" << pct(ours) << "** | " << pct(thesis_error(*cell, layer, fo != 0)) << " |";
      }
      md << "\n";
    }
  }
}

std::string table_md(const std::vector<Cell>& cells, const sim::MappingExperimentConfig& base,
                     const std::string& command_line) {
  std::ostringstream md;
  md << "# Mapping experiment: estimation errors of the dynamic map parameters\n\n";
  md << "Reproduces thesis Table 4.2 (§4.1.2). Command: `" << command_line << "`\n\n";
  md << "Set-up: scene `mapping-wall` (a 1×10×10-voxel wall 2 m in front of the sensor, a "
        "background wall 1 m behind it), voxels "
     << base.voxel_size_m << " m, a " << base.width_px << "×" << base.height_px
     << " px 115°×60° depth camera with 7 m range at the origin, " << base.scans_per_session
     << " scans per session, " << base.sessions << " sessions; the scene is shifted "
     << base.surface_offset_voxels
     << " voxel away from the sensor (0: the wall's front face on a voxel face, 0.5: mid-voxel). "
        "Sensor noise: each point's range "
        "along its ray gets N(0, (R·voxel)²), R = noise ratio. Localisation noise ratio "
     << base.localisation_noise_ratio << ". Error = mean over sessions " << base.eval_first_session
     << "–" << base.eval_last_session
     << " of |mean estimate over the layer's voxels − ground truth|. Ground truth: wall p_fo = P, "
        "p_of = 1 − P; layers in front (never occupied) p_fo = 0 and p_of = 0.5 (never measured: "
        "the prior, as the thesis's dashed lines).\n\n";
  md << "Each cell: **ours** | thesis.\n\n";
  const char* const layer_title[2] = {"voxels in the dynamic object (wall)",
                                      "voxels one layer in front (1F)"};
  const int layers[2] = {sim::kLayerWall, sim::kLayer1F};
  const char letter[4] = {'a', 'b', 'c', 'd'};
  int t = 0;
  for (double noise : kNoises) {
    for (int k = 0; k < 2; ++k) {
      md << "## (" << letter[t++] << ") noise ratio " << noise << ", " << layer_title[k] << "\n\n";
      table_for(md, cells, noise, layers[k]);
      md << "\n";
    }
  }
  return md.str();
}

std::string command_line_of(const FlagSet& flags) {
  std::string s = "revisit mapping-experiment";
  if (flags.get_bool("table")) {
    s += " --table";
  } else {
    s += " --preset " + flags.get_string("preset") + " --noise " +
         format_double(flags.get_double("noise")) + " --presence " +
         format_double(flags.get_double("presence"));
  }
  for (const char* f : {"sessions", "eval-from", "scans-per-session", "width", "height", "seed"}) {
    if (flags.is_set(f)) s += std::string(" --") + f + " " + std::to_string(flags.get_int(f));
  }
  for (const char* f : {"loc-noise", "surface-offset"}) {
    if (flags.is_set(f)) s += std::string(" --") + f + " " + format_double(flags.get_double(f));
  }
  s += " --out " + flags.get_string("out");
  return s;
}

int run(CommandContext& context) {
  const FlagSet& flags = context.flags;
  if (flags.get_int("eval-from") > flags.get_int("sessions")) {
    return usage_error(context, "eval-from", "must not be larger than --sessions");
  }
  const sim::WorldParseResult scene = sim::load_world("mapping-wall");
  if (!scene.ok) return failure(context, scene.errors[0].text());

  sim::MappingExperimentConfig base;
  base.sessions = static_cast<std::uint32_t>(flags.get_int("sessions"));
  base.eval_first_session = static_cast<std::uint32_t>(flags.get_int("eval-from"));
  base.eval_last_session = base.sessions;
  base.scans_per_session = static_cast<std::uint32_t>(flags.get_int("scans-per-session"));
  base.width_px = static_cast<std::uint32_t>(flags.get_int("width"));
  base.height_px = static_cast<std::uint32_t>(flags.get_int("height"));
  base.localisation_noise_ratio = flags.get_double("loc-noise");
  base.surface_offset_voxels = flags.get_double("surface-offset");
  base.seed = static_cast<std::uint64_t>(flags.get_int("seed"));

  std::vector<Cell> cells;
  if (flags.get_bool("table")) {
    for (double noise : kNoises) {
      for (const char* preset : kPresets) {
        for (double p : kPresences) cells.push_back(Cell{preset, p, noise, {}});
      }
    }
  } else {
    cells.push_back(Cell{
        flags.get_string("preset"), flags.get_double("presence"), flags.get_double("noise"), {}});
  }

  const fs::path out = flags.get_string("out");
  std::error_code ec;
  fs::create_directories(out / "series", ec);
  if (ec) return failure(context, (out / "series").string() + ": " + ec.message());

  Progress progress("mapping-experiment", base.sessions * cells.size(), "sessions");
  std::uint64_t done_before = 0;
  for (Cell& c : cells) {
    sim::MappingExperimentConfig config = base;
    config.params = c.preset == "fast" ? map::OccupancyParams::fast_preset()
                                       : map::OccupancyParams::default_preset();
    config.presence = c.presence;
    config.sensor_noise_ratio = c.noise;
    std::string error;
    if (!sim::run_mapping_experiment(scene.world, config, &c.result, &error,
                                     [&](std::uint32_t s) { progress.update(done_before + s); })) {
      return failure(context, c.id() + ": " + error);
    }
    done_before += base.sessions;
    if (c.result.dropped_updates != 0) {
      return failure(context, c.id() + ": the map dropped updates (capacity)");
    }
    if (!write_series(c, out / "series" / (c.id() + ".csv"))) {
      return failure(context, "cannot write " + (out / "series" / (c.id() + ".csv")).string());
    }
  }
  progress.finish();
  context.outputs.wrote((out / "series").string() + "/",
                        std::to_string(cells.size()) + " CSV files: estimates per session");

  const std::string command_line = command_line_of(flags);
  {
    std::ofstream j(out / "errors.json");
    j << errors_json(cells, base, flags);
    if (!j) return failure(context, "cannot write " + (out / "errors.json").string());
    context.outputs.wrote((out / "errors.json").string(),
                          "errors per cell and layer, with the thesis's");
  }
  {
    std::ofstream md(out / "table.md");
    md << table_md(cells, base, command_line);
    const fs::path notes = fs::path(__FILE__).parent_path() / "mapping_experiment_notes.md";
    std::ifstream in(notes);
    if (in) md << in.rdbuf();
    if (!md) return failure(context, "cannot write " + (out / "table.md").string());
    context.outputs.wrote((out / "table.md").string(), "Table 4.2, ours beside the thesis's");
  }

  // Print the wall / 1F errors so a run is readable without opening files.
  for (const Cell& c : cells) {
    std::printf("%-20s wall p_fo %6s p_of %6s | 1F p_fo %6s p_of %6s\n", c.id().c_str(),
                pct(c.result.error_p_fo[0]).c_str(), pct(c.result.error_p_of[0]).c_str(),
                pct(c.result.error_p_fo[1]).c_str(), pct(c.result.error_p_of[1]).c_str());
  }

  if (flags.get_bool("plots")) {
    const fs::path script = fs::path(__FILE__).parent_path() / "plot_mapping_experiment.py";
    if (!fs::exists(script)) return failure(context, "plot script missing: " + script.string());
    const std::string cmd = "/usr/bin/python3 '" + script.string() + "' '" + out.string() + "'";
    const int rc = std::system(cmd.c_str());
    if (rc != 0) return failure(context, "plotting failed: " + cmd);
    context.outputs.wrote(
        (out / "plots").string() + "/",
        "PNG per cell + fig4_3/fig4_4/fig4_5 (estimates per session, truth dashed)");
  }
  return kExitOk;
}

}  // namespace

const Command& command_mapping_experiment() {
  static const Command command{
      "mapping-experiment",
      "thesis §4.1: learn p_fo/p_of of a wall that comes and goes (Table 4.2)", declare, run};
  return command;
}

}  // namespace revisit::cli
