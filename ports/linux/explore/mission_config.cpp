#include "ports/linux/explore/mission_config.hpp"

#include <cmath>
#include <fstream>
#include <sstream>

#include "ports/linux/cli/flags.hpp"

namespace revisit::explore_port {
namespace {
constexpr float kDeg = 3.14159265358979f / 180.0f;
constexpr float kRadToDeg = 180.0f / 3.14159265358979f;

constexpr ParamRange within(double lo, double hi) { return {lo, hi, false}; }  // lo <= v <= hi
constexpr ParamRange above(double lo, double hi) { return {lo, hi, true}; }    // lo < v <= hi
constexpr ParamRange kAnyBool{};
// Whole numbers without an exponent ("100000", not "1e+05"); others in shortest form.
std::string num_whole(double v) {
  if (v == std::floor(v) && std::fabs(v) < 1.0e15) return std::to_string(static_cast<long long>(v));
  return cli::format_double(v);
}
}  // namespace

std::string ParamRange::text() const {
  return (min_exclusive ? "(" : "[") + num_whole(min) + ", " + num_whole(max) + "]";
}

MissionConfig default_mission_config() {
  MissionConfig c;
  c.map.resolution_m = 0.1f;
  c.map.block_capacity = 8192;

  explore::ExplorerConfig& e = c.explorer;
  e.nodes_per_replan = 450;
  e.max_iterations_per_replan = 4000;
  e.lambda = 0.5f;
  e.planner.capacity = 2048;
  e.planner.extension_range_m = 3.0f;
  e.planner.connection_radius_m = 3.0f;
  e.planner.sampling_half_extents_m = {8.0f, 8.0f, 0.5f};
  e.planner.max_neighbours = 32;
  e.planner.grid_buckets = 4096;
  e.home_query.tolerance_m = 0.25f;
  e.home_query.goal_bias = 0.2f;
  e.home_query.max_iterations = 3000;
  e.home_query.stop_at_first = false;
  e.home_query.sampling_margin_m = 3.0f;
  e.gain.hfov_rad = 115.0f * kDeg;
  e.gain.vfov_rad = 60.0f * kDeg;
  e.gain.range_m = 7.0f;
  e.gain.yaw_bins = 47;  // 7.66 deg bins: a window of 15 bins is 114.9 deg
  e.gain.ray_rows = 7;
  e.gain.rays_per_bin = 1;
  e.gain.sigmoid_a = 0.5f;
  e.gain.sigmoid_b = 6.0f;
  e.gain.inflation_steps = 4;
  e.gain.term_grid_voxels = 1600000;  // 12.8 MB: the built-in worlds' bounds at 0.1 m
  e.revisit.max_distance_m = 6.0f;    // 24 s at the simulated drone's 0.25 m/s

  explore::SessionConfig& s = c.session;
  s.budget_s = 20.0f;
  s.scan_period_s = 0.25f;
  s.target_timeout_s = 10.0f;
  s.home_tolerance_m = 0.3f;

  c.camera.hfov_deg = 115.0;
  c.camera.vfov_deg = 60.0;
  c.camera.max_range_m = 7.0;
  c.camera.width_px = 80;
  c.camera.height_px = 30;
  c.drone.max_speed_mps = 0.25;
  c.drone.max_yaw_rate_rps = 0.5;
  c.drone.body_radius_m = 0.25;
  return c;
}

void use_revisits(explore::ExplorerConfig* explorer) { explorer->revisit.enabled = true; }

void use_gated_dynamic_gain(explore::GainConfig* gain) {
  gain->dynamic_on = true;
  gain->w_dynamic = kGatedDynamicWeight;
  gain->dynamic_min_changes = 1;
  gain->dynamic_once_per_block = true;
}

std::vector<ConfigParam> config_params(MissionConfig& c) {
  using T = ConfigParam::Type;
  explore::ExplorerConfig& e = c.explorer;
  return {
      {"map.resolution_m", "voxel edge length, metres", T::kFloat, &c.map.resolution_m,
       within(0.01, 2)},
      {"map.block_capacity", "8x8x8 voxel blocks in the map's fixed pool (3 KiB each)", T::kUint,
       &c.map.block_capacity, within(1, 1048576)},
      {"planner.nodes_per_replan", "tree size each replan grows to (thesis: 450)", T::kUint,
       &e.nodes_per_replan, within(1, 100000)},
      {"planner.max_iterations_per_replan", "bound on RRT* iterations per replan", T::kUint,
       &e.max_iterations_per_replan, within(1, 10000000)},
      {"planner.capacity", "node arena size (>= nodes_per_replan; the way home uses the rest)",
       T::kUint, &e.planner.capacity, within(2, 1000000)},
      {"planner.extension_range_m", "RRT* steering distance (thesis: 3 m)", T::kFloat,
       &e.planner.extension_range_m, above(0, 100)},
      {"planner.connection_radius_m", "RRT* choose-parent / rewire radius", T::kFloat,
       &e.planner.connection_radius_m, above(0, 100)},
      {"planner.max_neighbours", "neighbours examined per RRT* iteration", T::kUint,
       &e.planner.max_neighbours, within(1, 1024)},
      {"planner.sampling_half_x_m", "sampling box half size around the robot, x", T::kFloat,
       &e.planner.sampling_half_extents_m.x, within(0, 1000)},
      {"planner.sampling_half_y_m", "sampling box half size around the robot, y", T::kFloat,
       &e.planner.sampling_half_extents_m.y, within(0, 1000)},
      {"planner.sampling_half_z_m", "sampling box half size around the robot, z", T::kFloat,
       &e.planner.sampling_half_extents_m.z, within(0, 1000)},
      {"planner.lambda", "cost weight: score adds gain * exp(-lambda * edge length) (thesis: 0.5)",
       T::kFloat, &e.lambda, within(0, 100)},
      {"planner.min_score", "best score at or below this means no gain: return home", T::kFloat,
       &e.min_score, within(0, 1e9)},
      {"planner.blacklist_radius_m", "nodes this close to a blacklisted target get no gain",
       T::kFloat, &e.blacklist_radius_m, within(0, 100)},
      {"planner.home_tolerance_m", "way home: a node this close to home reaches it", T::kFloat,
       &e.home_query.tolerance_m, above(0, 100)},
      {"planner.home_goal_bias", "way home: probability of sampling home itself", T::kFloat,
       &e.home_query.goal_bias, within(0, 1)},
      {"planner.home_max_iterations", "way home: RRT* iterations per search", T::kUint,
       &e.home_query.max_iterations, within(1, 10000000)},
      {"planner.home_sampling_margin_m", "way home: sampling box = robot..home grown by this",
       T::kFloat, &e.home_query.sampling_margin_m, within(0, 1000)},
      {"planner.body_radius_m", "radius of the robot's collision cylinder for planning", T::kFloat,
       &c.body_radius_m, above(0, 10)},
      {"planner.body_half_height_m", "half height of that cylinder", T::kFloat,
       &c.body_half_height_m, above(0, 10)},
      {"planner.z_min_m", "lowest planning height", T::kFloat, &c.plan_z_min_m,
       within(-1000, 1000)},
      {"planner.z_max_m", "highest planning height", T::kFloat, &c.plan_z_max_m,
       within(-1000, 1000)},
      {"planner.margin_m", "planning bounds stay this far inside the world's bounds", T::kFloat,
       &c.plan_margin_m, within(0, 100)},
      {"gain.range_m", "gain range: voxels farther than this are not counted (thesis: 7 m)",
       T::kFloat, &e.gain.range_m, above(0, 100)},
      {"gain.hfov_deg", "horizontal FOV the best-yaw window covers (thesis: 115)", T::kFloat,
       nullptr, above(0, 360)},
      {"gain.vfov_deg", "vertical FOV of the gain rays (thesis: 60)", T::kFloat, nullptr,
       above(0, 179)},
      {"gain.yaw_bins", "yaw bins over 360 deg (>= 36, i.e. <= 10 deg each)", T::kUint,
       &e.gain.yaw_bins, within(36, 4096)},
      {"gain.rays_per_bin", "ray columns per yaw bin", T::kUint, &e.gain.rays_per_bin,
       within(1, 64)},
      {"gain.ray_rows", "ray elevations over the vertical FOV (7 = every 10 deg)", T::kUint,
       &e.gain.ray_rows, within(1, 256)},
      {"gain.w_unknown", "weight of unknown voxels (w_alpha)", T::kFloat, &e.gain.w_unknown,
       within(0, 1e6)},
      {"gain.w_dynamic", "weight of the dynamic term (w_beta)", T::kFloat, &e.gain.w_dynamic,
       within(0, 1e6)},
      {"gain.w_revisit", "weight of the last-seen sigmoid (w_gamma)", T::kFloat, &e.gain.w_revisit,
       within(0, 1e6)},
      {"gain.unknown_on", "count unknown voxels", T::kBool, &e.gain.unknown_on, kAnyBool},
      {"gain.dynamic_on", "count the dynamic term (also --dynamic-gain)", T::kBool,
       &e.gain.dynamic_on, kAnyBool},
      {"gain.revisit_on", "count the last-seen sigmoid", T::kBool, &e.gain.revisit_on, kAnyBool},
      {"gain.sigmoid_a", "slope a of sigma(d) = 1/(1+exp(-a(d-b))), d in sessions (thesis: 0.5)",
       T::kFloat, &e.gain.sigmoid_a, within(0, 100)},
      {"gain.sigmoid_b", "offset b of the sigmoid, sessions (thesis: 6)", T::kFloat,
       &e.gain.sigmoid_b, within(-10000, 10000)},
      {"gain.inflation_steps",
       "free voxels this many ray steps before an occupied one carry no dynamic term (thesis: 4)",
       T::kUint, &e.gain.inflation_steps, within(0, 16)},
      {"gain.dynamic_min_changes",
       "dynamic term only for voxels seen to change this often (n_fo + n_of; thesis: 0)", T::kUint,
       &e.gain.dynamic_min_changes, within(0, 1000)},
      {"gain.dynamic_once_per_block",
       "no dynamic term in a block of which any voxel was seen this session (thesis: false)",
       T::kBool, &e.gain.dynamic_once_per_block, kAnyBool},
      {"gain.term_grid_voxels",
       "voxels (8 bytes each) of the per-replan term grid; 0 or smaller than the world: none",
       T::kUint, &e.gain.term_grid_voxels, within(0, 268435456)},
      {"revisit.enabled",
       "each session flies to the view of the likeliest changes, and parks at home facing them "
       "(not in the thesis)",
       T::kBool, &e.revisit.enabled, kAnyBool},
      {"revisit.park_facing_changes",
       "end each session at home facing the view of the likeliest changes (else home's yaw)",
       T::kBool, &e.revisit.park_facing_changes, kAnyBool},
      {"revisit.on_way_home",
       "fly to the view after exploring, on the way home (false: before exploring)", T::kBool,
       &e.revisit.on_way_home, kAnyBool},
      {"revisit.way_home_max_detour_m", "a view on the way home adds at most this flight",
       T::kFloat, &e.revisit.way_home_max_detour_m, above(0, 1000)},
      {"revisit.min_changes", "only voxels seen to change this often (n_fo + n_of) count", T::kUint,
       &e.revisit.min_changes, within(0, 1000)},
      {"revisit.min_transition_p", "and whose p_fo (free) or p_of (occupied) is at least this",
       T::kFloat, &e.revisit.min_transition_p, within(0, 1)},
      {"revisit.min_mean_change_p",
       "fly only to a view whose changing voxels changed since last seen with this mean "
       "probability",
       T::kFloat, &e.revisit.min_mean_change_p, within(0, 1)},
      {"revisit.max_blocks", "heaviest changing 8^3 blocks kept for scoring views", T::kUint,
       &e.revisit.max_blocks, within(1, 65536)},
      {"revisit.candidates", "view positions tried per session", T::kUint, &e.revisit.candidates,
       within(1, 100000)},
      {"revisit.min_view_m", "candidates lie at least this far from a changing block", T::kFloat,
       &e.revisit.min_view_m, within(0, 100)},
      {"revisit.max_view_m", "and at most this far (and views are scored on what lies this close)",
       T::kFloat, &e.revisit.max_view_m, above(0, 100)},
      {"revisit.max_distance_m", "views farther than this from home are not flown to", T::kFloat,
       &e.revisit.max_distance_m, above(0, 1000)},
      {"revisit.lambda", "a view's expected changes are discounted by exp(-lambda * distance)",
       T::kFloat, &e.revisit.lambda, within(0, 100)},
      {"revisit.min_expected_changes", "no detour for a best view expecting fewer changed voxels",
       T::kFloat, &e.revisit.min_expected_changes, within(0, 1e9)},
      {"session.budget_s", "exploring time per session (thesis: 20 s); 0 = none", T::kFloat,
       &c.session.budget_s, within(0, 1e6)},
      {"session.budget_m", "exploring distance per session; 0 = none", T::kFloat,
       &c.session.budget_m, within(0, 1e6)},
      {"session.scan_period_s", "one depth scan into the map this often", T::kFloat,
       &c.session.scan_period_s, within(0, 3600)},
      {"session.target_timeout_s", "a target not reached in this time is abandoned", T::kFloat,
       &c.session.target_timeout_s, above(0, 1e6)},
      {"session.max_target_attempts", "failures near one target before it is blacklisted", T::kUint,
       &c.session.max_target_attempts, within(1, 1000)},
      {"session.max_replans", "replans per session before turning home", T::kUint,
       &c.session.max_replans, within(1, 1000000)},
      {"session.home_search_attempts", "goal-biased searches home before flying the trail back",
       T::kUint, &c.session.home_search_attempts, within(1, 1000)},
      {"session.home_tolerance_m", "distance from home that counts as home", T::kFloat,
       &c.session.home_tolerance_m, above(0, 100)},
      {"session.waypoint_timeout_s", "a waypoint home not reached in this time is replanned",
       T::kFloat, &c.session.waypoint_timeout_s, above(0, 1e6)},
      {"session.spin_steps", "look-around steps when the tree cannot grow (0 = never)", T::kUint,
       &c.session.spin_steps, within(0, 360)},
      {"session.body_clear_radius_m",
       "every scan also marks a sphere of this radius around the sensor free (the body is there)",
       T::kFloat, &c.session.body_clear_radius_m, within(0, 10)},
      {"session.clear_rays", "rays of that sphere", T::kUint, &c.session.clear_rays,
       within(0, 100000)},
      {"session.timeout_s", "simulated time after which a session is declared failed", T::kDouble,
       &c.session_timeout_s, above(0, 86400)},
      {"camera.width_px", "simulated depth camera columns", T::kUint, &c.camera.width_px,
       within(1, 4096)},
      {"camera.height_px", "simulated depth camera rows", T::kUint, &c.camera.height_px,
       within(1, 4096)},
      {"camera.hfov_deg", "camera horizontal FOV (thesis: 115)", T::kDouble, &c.camera.hfov_deg,
       above(0, 170)},
      {"camera.vfov_deg", "camera vertical FOV (thesis: 60)", T::kDouble, &c.camera.vfov_deg,
       above(0, 170)},
      {"camera.max_range_m", "camera and map insertion range (thesis: 7 m)", T::kDouble,
       &c.camera.max_range_m, above(0, 1000)},
      {"drone.max_speed_mps", "simulated drone speed limit", T::kDouble, &c.drone.max_speed_mps,
       above(0, 100)},
      {"drone.max_yaw_rate_rps", "simulated drone yaw rate limit", T::kDouble,
       &c.drone.max_yaw_rate_rps, above(0, 100)},
      {"drone.body_radius_m", "true collision sphere of the drone (collisions are counted)",
       T::kDouble, &c.drone.body_radius_m, above(0, 10)},
      {"sim.step_s", "control cycle and simulation step", T::kDouble, &c.sim_step_s,
       within(0.001, 1)},
      {"metrics.region_visited_share", "a region is visited when this share of it was seen",
       T::kDouble, &c.region_visited_share, above(0, 1)},
      {"metrics.box_observed_share", "a dynamic box is re-observed at this share of its shell",
       T::kDouble, &c.box_observed_share, above(0, 1)},
      {"metrics.slice_z_m", "height of the heat-map slices", T::kDouble, &c.slice_z_m,
       within(-1000, 1000)},
  };
}

namespace {

constexpr std::size_t kMaxQuoted = 40;
constexpr double kMaxStepsPerSession = 1.0e7;  // a mission's run time stays bounded

std::string quoted(const std::string& s) { return "'" + cli::printable_text(s, kMaxQuoted) + "'"; }

// The parameter's value as the program holds it (FOVs in degrees, as the file gives them).
double field_value(const MissionConfig& c, const ConfigParam& p) {
  using T = ConfigParam::Type;
  if (p.name == "gain.hfov_deg") return double(c.explorer.gain.hfov_rad * kRadToDeg);
  if (p.name == "gain.vfov_deg") return double(c.explorer.gain.vfov_rad * kRadToDeg);
  switch (p.type) {
    case T::kFloat:
      return double(*static_cast<const float*>(p.field));
    case T::kDouble:
      return *static_cast<const double*>(p.field);
    case T::kUint:
      return double(*static_cast<const std::uint32_t*>(p.field));
    case T::kBool:
      return *static_cast<const bool*>(p.field) ? 1.0 : 0.0;
  }
  return 0.0;
}

std::string value_text(const ConfigParam& p, double v) {
  return p.type == ConfigParam::Type::kFloat ? cli::format_float(static_cast<float>(v))
                                             : num_whole(v);
}

std::string out_of_range(const ConfigParam& p, double v) {
  return p.name + " = " + value_text(p, v) + " is outside " + p.range.text();
}

// Sets p from the text of its value; the value is checked as it will be held (a float's
// rounding included).
bool set_param(MissionConfig& c, const ConfigParam& p, const std::string& value,
               std::string* error) {
  using T = ConfigParam::Type;
  if (p.type == T::kBool) {
    if (value != "true" && value != "false" && value != "on" && value != "off") {
      *error = "expected true/false/on/off for " + p.name + ", not " + quoted(value);
      return false;
    }
    *static_cast<bool*>(p.field) = value == "true" || value == "on";
    return true;
  }
  double v = 0.0;
  if (!cli::parse_finite_double(value, &v)) {
    *error = "not a finite number for " + p.name + ": " + quoted(value);
    return false;
  }
  if (p.type == T::kUint && v != std::floor(v)) {
    *error = "expected a whole number for " + p.name + ": " + quoted(value);
    return false;
  }
  const double held = p.type == T::kFloat ? double(static_cast<float>(v)) : v;
  if (!p.range.contains(held)) {
    *error = out_of_range(p, held);
    return false;
  }
  if (p.name == "gain.hfov_deg") {
    c.explorer.gain.hfov_rad = static_cast<float>(v) / kRadToDeg;
  } else if (p.name == "gain.vfov_deg") {
    c.explorer.gain.vfov_rad = static_cast<float>(v) / kRadToDeg;
  } else if (p.type == T::kFloat) {
    *static_cast<float*>(p.field) = static_cast<float>(v);
  } else if (p.type == T::kDouble) {
    *static_cast<double*>(p.field) = v;
  } else {
    *static_cast<std::uint32_t*>(p.field) = static_cast<std::uint32_t>(v);
  }
  return true;
}

std::string trim(const std::string& s) {
  const auto b = s.find_first_not_of(" \t\r");
  if (b == std::string::npos) return "";
  const auto e = s.find_last_not_of(" \t\r");
  return s.substr(b, e - b + 1);
}

std::string num(float v) { return cli::format_float(v); }
std::string num(std::uint32_t v) { return std::to_string(v); }

}  // namespace

bool validate_mission_config(const MissionConfig& config, std::string* error) {
  MissionConfig c = config;  // config_params() hands out pointers into the config it is given
  for (const ConfigParam& p : config_params(c)) {
    if (p.type == ConfigParam::Type::kBool) continue;
    const double v = field_value(c, p);
    if (!p.range.contains(v)) {
      *error = out_of_range(p, v);
      return false;
    }
  }
  const explore::ExplorerConfig& e = c.explorer;
  if (e.planner.capacity < e.nodes_per_replan) {
    *error = "planner.capacity = " + num(e.planner.capacity) + " is below " +
             "planner.nodes_per_replan = " + num(e.nodes_per_replan);
    return false;
  }
  if (!(c.plan_z_min_m < c.plan_z_max_m)) {
    *error = "planner.z_min_m = " + num(c.plan_z_min_m) +
             " is not below planner.z_max_m = " + num(c.plan_z_max_m);
    return false;
  }
  if (!(e.revisit.min_view_m <= e.revisit.max_view_m)) {
    *error = "revisit.min_view_m = " + num(e.revisit.min_view_m) +
             " is above revisit.max_view_m = " + num(e.revisit.max_view_m);
    return false;
  }
  const double steps = c.session_timeout_s / c.sim_step_s;
  if (steps > kMaxStepsPerSession) {
    *error = "session.timeout_s / sim.step_s = " + cli::format_double(steps) +
             " simulation steps per session, more than " + num_whole(kMaxStepsPerSession);
    return false;
  }
  return true;
}

bool parse_config_text(const std::string& text, const std::string& source, MissionConfig& c,
                       std::string* error) {
  MissionConfig work = c;  // c changes only when the whole text is good
  const std::vector<ConfigParam> params = config_params(work);
  std::vector<int> set_at(params.size(), 0);
  std::size_t begin = 0;
  int number = 0;
  while (begin < text.size()) {
    std::size_t end = text.find('\n', begin);
    if (end == std::string::npos) end = text.size();
    std::string line = text.substr(begin, end - begin);
    begin = end + 1;
    ++number;
    const auto hash = line.find('#');
    if (hash != std::string::npos) line.resize(hash);
    line = trim(line);
    if (line.empty()) continue;
    const std::string where = source + ":" + std::to_string(number) + ": ";
    const auto eq = line.find('=');
    if (eq == std::string::npos) {
      *error = where + "expected 'name = value', not " + quoted(line);
      return false;
    }
    const std::string name = trim(line.substr(0, eq));
    const std::string value = trim(line.substr(eq + 1));
    std::size_t found = params.size();
    for (std::size_t i = 0; i < params.size(); ++i) {
      if (params[i].name == name) found = i;
    }
    if (found == params.size()) {
      *error = where + "unknown parameter " + quoted(name);
      return false;
    }
    if (set_at[found] != 0) {
      *error = where + name + " is set again (first on line " + std::to_string(set_at[found]) + ")";
      return false;
    }
    set_at[found] = number;
    std::string message;
    if (!set_param(work, params[found], value, &message)) {
      *error = where + message;
      return false;
    }
  }
  std::string message;
  if (!validate_mission_config(work, &message)) {
    *error = source + ": " + message;
    return false;
  }
  c = work;
  return true;
}

bool load_config_file(const std::string& path, MissionConfig& c, std::string* error) {
  std::ifstream in(path, std::ios::binary);
  if (!in) {
    *error = path + ": cannot read";
    return false;
  }
  std::ostringstream text;
  text << in.rdbuf();
  if (in.bad()) {
    *error = path + ": read error";
    return false;
  }
  return parse_config_text(text.str(), path, c, error);
}

std::string describe_config(MissionConfig& c) {
  using T = ConfigParam::Type;
  std::ostringstream out;
  for (const ConfigParam& p : config_params(c)) {
    const double v = field_value(c, p);
    out << p.name << " = ";
    if (p.type == T::kBool) {
      out << (v != 0.0 ? "true" : "false");
    } else if (p.type == T::kFloat) {
      out << cli::format_float(static_cast<float>(v));
    } else if (p.type == T::kDouble) {
      out << cli::format_double(v);
    } else {
      out << static_cast<std::uint32_t>(v);
    }
    out << "\n";
  }
  return out.str();
}

}  // namespace revisit::explore_port
