#include "ports/linux/explore/mission_config.hpp"

#include <cmath>
#include <cstdio>
#include <fstream>
#include <sstream>

#include "ports/linux/cli/flags.hpp"

namespace revisit::explore_port {
namespace {
constexpr float kDeg = 3.14159265358979f / 180.0f;

// Shortest text of a float parameter ("0.1", not the double 0.100000001490116).
std::string float_text(float v) {
  char buf[32];
  std::snprintf(buf, sizeof buf, "%.7g", double(v));
  return buf;
}
}  // namespace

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

void use_revisit_first(explore::ExplorerConfig* explorer) { explorer->revisit.enabled = true; }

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
      {"map.resolution_m", "voxel edge length, metres", T::kFloat, &c.map.resolution_m},
      {"map.block_capacity", "8x8x8 voxel blocks in the map's fixed pool (3 KiB each)", T::kUint,
       &c.map.block_capacity},
      {"planner.nodes_per_replan", "tree size each replan grows to (thesis: 450)", T::kUint,
       &e.nodes_per_replan},
      {"planner.max_iterations_per_replan", "bound on RRT* iterations per replan", T::kUint,
       &e.max_iterations_per_replan},
      {"planner.capacity", "node arena size (>= nodes_per_replan; the way home uses the rest)",
       T::kUint, &e.planner.capacity},
      {"planner.extension_range_m", "RRT* steering distance (thesis: 3 m)", T::kFloat,
       &e.planner.extension_range_m},
      {"planner.connection_radius_m", "RRT* choose-parent / rewire radius", T::kFloat,
       &e.planner.connection_radius_m},
      {"planner.max_neighbours", "neighbours examined per RRT* iteration", T::kUint,
       &e.planner.max_neighbours},
      {"planner.sampling_half_x_m", "sampling box half size around the robot, x", T::kFloat,
       &e.planner.sampling_half_extents_m.x},
      {"planner.sampling_half_y_m", "sampling box half size around the robot, y", T::kFloat,
       &e.planner.sampling_half_extents_m.y},
      {"planner.sampling_half_z_m", "sampling box half size around the robot, z", T::kFloat,
       &e.planner.sampling_half_extents_m.z},
      {"planner.lambda", "cost weight: score adds gain * exp(-lambda * edge length) (thesis: 0.5)",
       T::kFloat, &e.lambda},
      {"planner.min_score", "best score at or below this means no gain: return home", T::kFloat,
       &e.min_score},
      {"planner.blacklist_radius_m", "nodes this close to a blacklisted target get no gain",
       T::kFloat, &e.blacklist_radius_m},
      {"planner.home_tolerance_m", "way home: a node this close to home reaches it", T::kFloat,
       &e.home_query.tolerance_m},
      {"planner.home_goal_bias", "way home: probability of sampling home itself", T::kFloat,
       &e.home_query.goal_bias},
      {"planner.home_max_iterations", "way home: RRT* iterations per search", T::kUint,
       &e.home_query.max_iterations},
      {"planner.home_sampling_margin_m", "way home: sampling box = robot..home grown by this",
       T::kFloat, &e.home_query.sampling_margin_m},
      {"planner.body_radius_m", "radius of the robot's collision cylinder for planning", T::kFloat,
       &c.body_radius_m},
      {"planner.body_half_height_m", "half height of that cylinder", T::kFloat,
       &c.body_half_height_m},
      {"planner.z_min_m", "lowest planning height", T::kFloat, &c.plan_z_min_m},
      {"planner.z_max_m", "highest planning height", T::kFloat, &c.plan_z_max_m},
      {"planner.margin_m", "planning bounds stay this far inside the world's bounds", T::kFloat,
       &c.plan_margin_m},
      {"gain.range_m", "gain range: voxels farther than this are not counted (thesis: 7 m)",
       T::kFloat, &e.gain.range_m},
      {"gain.hfov_deg", "horizontal FOV the best-yaw window covers (thesis: 115)", T::kFloat,
       nullptr},
      {"gain.vfov_deg", "vertical FOV of the gain rays (thesis: 60)", T::kFloat, nullptr},
      {"gain.yaw_bins", "yaw bins over 360 deg (>= 36, i.e. <= 10 deg each)", T::kUint,
       &e.gain.yaw_bins},
      {"gain.rays_per_bin", "ray columns per yaw bin", T::kUint, &e.gain.rays_per_bin},
      {"gain.ray_rows", "ray elevations over the vertical FOV (7 = every 10 deg)", T::kUint,
       &e.gain.ray_rows},
      {"gain.w_unknown", "weight of unknown voxels (w_alpha)", T::kFloat, &e.gain.w_unknown},
      {"gain.w_dynamic", "weight of the dynamic term (w_beta)", T::kFloat, &e.gain.w_dynamic},
      {"gain.w_revisit", "weight of the last-seen sigmoid (w_gamma)", T::kFloat, &e.gain.w_revisit},
      {"gain.unknown_on", "count unknown voxels", T::kBool, &e.gain.unknown_on},
      {"gain.dynamic_on", "count the dynamic term (also --dynamic-gain)", T::kBool,
       &e.gain.dynamic_on},
      {"gain.revisit_on", "count the last-seen sigmoid", T::kBool, &e.gain.revisit_on},
      {"gain.sigmoid_a", "slope a of sigma(d) = 1/(1+exp(-a(d-b))), d in sessions (thesis: 0.5)",
       T::kFloat, &e.gain.sigmoid_a},
      {"gain.sigmoid_b", "offset b of the sigmoid, sessions (thesis: 6)", T::kFloat,
       &e.gain.sigmoid_b},
      {"gain.inflation_steps",
       "free voxels this many ray steps before an occupied one carry no dynamic term (thesis: 4)",
       T::kUint, &e.gain.inflation_steps},
      {"gain.dynamic_min_changes",
       "dynamic term only for voxels seen to change this often (n_fo + n_of; thesis: 0)", T::kUint,
       &e.gain.dynamic_min_changes},
      {"gain.dynamic_once_per_block",
       "no dynamic term in a block of which any voxel was seen this session (thesis: false)",
       T::kBool, &e.gain.dynamic_once_per_block},
      {"gain.term_grid_voxels",
       "voxels (8 bytes each) of the per-replan term grid; 0 or smaller than the world: none",
       T::kUint, &e.gain.term_grid_voxels},
      {"revisit.enabled",
       "each session first flies to the view of the likeliest changes, and parks at home facing "
       "them (not in the thesis)",
       T::kBool, &e.revisit.enabled},
      {"revisit.min_changes", "only voxels seen to change this often (n_fo + n_of) count", T::kUint,
       &e.revisit.min_changes},
      {"revisit.min_transition_p", "and whose p_fo (free) or p_of (occupied) is at least this",
       T::kFloat, &e.revisit.min_transition_p},
      {"revisit.min_mean_change_p",
       "fly only to a view whose changing voxels changed since last seen with this mean "
       "probability",
       T::kFloat, &e.revisit.min_mean_change_p},
      {"revisit.max_blocks", "heaviest changing 8^3 blocks kept for scoring views", T::kUint,
       &e.revisit.max_blocks},
      {"revisit.candidates", "view positions tried per session", T::kUint, &e.revisit.candidates},
      {"revisit.min_view_m", "candidates lie at least this far from a changing block", T::kFloat,
       &e.revisit.min_view_m},
      {"revisit.max_view_m", "and at most this far (and views are scored on what lies this close)",
       T::kFloat, &e.revisit.max_view_m},
      {"revisit.max_distance_m", "views farther than this from home are not flown to", T::kFloat,
       &e.revisit.max_distance_m},
      {"revisit.lambda", "a view's expected changes are discounted by exp(-lambda * distance)",
       T::kFloat, &e.revisit.lambda},
      {"revisit.min_expected_changes", "no detour for a best view expecting fewer changed voxels",
       T::kFloat, &e.revisit.min_expected_changes},
      {"session.budget_s", "exploring time per session (thesis: 20 s); 0 = none", T::kFloat,
       &c.session.budget_s},
      {"session.budget_m", "exploring distance per session; 0 = none", T::kFloat,
       &c.session.budget_m},
      {"session.scan_period_s", "one depth scan into the map this often", T::kFloat,
       &c.session.scan_period_s},
      {"session.target_timeout_s", "a target not reached in this time is abandoned", T::kFloat,
       &c.session.target_timeout_s},
      {"session.max_target_attempts", "failures near one target before it is blacklisted", T::kUint,
       &c.session.max_target_attempts},
      {"session.max_replans", "replans per session before turning home", T::kUint,
       &c.session.max_replans},
      {"session.home_search_attempts", "goal-biased searches home before flying the trail back",
       T::kUint, &c.session.home_search_attempts},
      {"session.home_tolerance_m", "distance from home that counts as home", T::kFloat,
       &c.session.home_tolerance_m},
      {"session.waypoint_timeout_s", "a waypoint home not reached in this time is replanned",
       T::kFloat, &c.session.waypoint_timeout_s},
      {"session.spin_steps", "look-around steps when the tree cannot grow (0 = never)", T::kUint,
       &c.session.spin_steps},
      {"session.body_clear_radius_m",
       "every scan also marks a sphere of this radius around the sensor free (the body is there)",
       T::kFloat, &c.session.body_clear_radius_m},
      {"session.clear_rays", "rays of that sphere", T::kUint, &c.session.clear_rays},
      {"session.timeout_s", "simulated time after which a session is declared failed", T::kDouble,
       &c.session_timeout_s},
      {"camera.width_px", "simulated depth camera columns", T::kUint, &c.camera.width_px},
      {"camera.height_px", "simulated depth camera rows", T::kUint, &c.camera.height_px},
      {"camera.hfov_deg", "camera horizontal FOV (thesis: 115)", T::kDouble, &c.camera.hfov_deg},
      {"camera.vfov_deg", "camera vertical FOV (thesis: 60)", T::kDouble, &c.camera.vfov_deg},
      {"camera.max_range_m", "camera and map insertion range (thesis: 7 m)", T::kDouble,
       &c.camera.max_range_m},
      {"drone.max_speed_mps", "simulated drone speed limit", T::kDouble, &c.drone.max_speed_mps},
      {"drone.max_yaw_rate_rps", "simulated drone yaw rate limit", T::kDouble,
       &c.drone.max_yaw_rate_rps},
      {"drone.body_radius_m", "true collision sphere of the drone (collisions are counted)",
       T::kDouble, &c.drone.body_radius_m},
      {"sim.step_s", "control cycle and simulation step", T::kDouble, &c.sim_step_s},
      {"metrics.region_visited_share", "a region is visited when this share of it was seen",
       T::kDouble, &c.region_visited_share},
      {"metrics.box_observed_share", "a dynamic box is re-observed at this share of its shell",
       T::kDouble, &c.box_observed_share},
      {"metrics.slice_z_m", "height of the heat-map slices", T::kDouble, &c.slice_z_m},
  };
}

namespace {

constexpr float kRadToDeg = 180.0f / 3.14159265358979f;

bool set_param(MissionConfig& c, const ConfigParam& p, const std::string& value,
               std::string* error) {
  using T = ConfigParam::Type;
  if (p.type == T::kBool) {
    if (value != "true" && value != "false" && value != "on" && value != "off") {
      *error = "expected true/false for " + p.name;
      return false;
    }
    *static_cast<bool*>(p.field) = value == "true" || value == "on";
    return true;
  }
  double v = 0.0;
  if (!cli::parse_finite_double(value, &v)) {
    *error = "not a number for " + p.name + ": '" + value + "'";
    return false;
  }
  if (p.name == "gain.hfov_deg") {
    c.explorer.gain.hfov_rad = static_cast<float>(v) / kRadToDeg;
    return true;
  }
  if (p.name == "gain.vfov_deg") {
    c.explorer.gain.vfov_rad = static_cast<float>(v) / kRadToDeg;
    return true;
  }
  switch (p.type) {
    case T::kFloat:
      *static_cast<float*>(p.field) = static_cast<float>(v);
      break;
    case T::kDouble:
      *static_cast<double*>(p.field) = v;
      break;
    case T::kUint:
      if (v < 0 || v != std::floor(v) || v > 4.0e9) {
        *error = "expected a non-negative integer for " + p.name;
        return false;
      }
      *static_cast<std::uint32_t*>(p.field) = static_cast<std::uint32_t>(v);
      break;
    default:
      break;
  }
  return true;
}

std::string trim(const std::string& s) {
  const auto b = s.find_first_not_of(" \t\r");
  if (b == std::string::npos) return "";
  const auto e = s.find_last_not_of(" \t\r");
  return s.substr(b, e - b + 1);
}

}  // namespace

bool load_config_file(const std::string& path, MissionConfig& c, std::string* error) {
  std::ifstream in(path);
  if (!in) {
    *error = path + ": cannot read";
    return false;
  }
  std::vector<ConfigParam> params = config_params(c);
  std::string line;
  int number = 0;
  while (std::getline(in, line)) {
    ++number;
    const auto hash = line.find('#');
    if (hash != std::string::npos) line = line.substr(0, hash);
    line = trim(line);
    if (line.empty()) continue;
    const auto eq = line.find('=');
    const std::string where = path + ":" + std::to_string(number) + ": ";
    if (eq == std::string::npos) {
      *error = where + "expected 'name = value'";
      return false;
    }
    const std::string name = trim(line.substr(0, eq));
    const std::string value = trim(line.substr(eq + 1));
    const ConfigParam* found = nullptr;
    for (const ConfigParam& p : params) {
      if (p.name == name) found = &p;
    }
    if (found == nullptr) {
      *error = where + "unknown parameter '" + name + "'";
      return false;
    }
    std::string message;
    if (!set_param(c, *found, value, &message)) {
      *error = where + message;
      return false;
    }
  }
  return true;
}

std::string describe_config(MissionConfig& c) {
  using T = ConfigParam::Type;
  std::ostringstream out;
  for (const ConfigParam& p : config_params(c)) {
    out << p.name << " = ";
    if (p.name == "gain.hfov_deg") {
      out << float_text(c.explorer.gain.hfov_rad * kRadToDeg);
    } else if (p.name == "gain.vfov_deg") {
      out << float_text(c.explorer.gain.vfov_rad * kRadToDeg);
    } else if (p.type == T::kBool) {
      out << (*static_cast<bool*>(p.field) ? "true" : "false");
    } else if (p.type == T::kFloat) {
      out << float_text(*static_cast<float*>(p.field));
    } else if (p.type == T::kDouble) {
      out << cli::format_double(*static_cast<double*>(p.field));
    } else {
      out << *static_cast<std::uint32_t*>(p.field);
    }
    out << "\n";
  }
  return out.str();
}

}  // namespace revisit::explore_port
