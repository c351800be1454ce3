#pragma once
#include <cstdint>
#include <string>
#include <vector>

#include "core/explore/explorer.hpp"
#include "core/explore/session_controller.hpp"
#include "core/map/dynamic_map.hpp"
#include "ports/linux/sim/depth_camera.hpp"
#include "ports/linux/sim/kinematic_drone.hpp"

namespace revisit::explore_port {

// Everything one simulated exploration mission needs. Defaults are the thesis reference
// configuration (ports/linux/config/thesis.cfg documents every parameter and holds the same
// values); a config file overrides any of them by name.
struct MissionConfig {
  // What to run (set from the command line).
  std::string world = "four-rooms-dynamic";
  int sessions = 30;
  std::uint64_t seed = 1;
  // "objects": dynamic boxes redrawn every session (dynamic), or always present (static).
  bool static_objects = false;
  double sensor_noise_ratio = 0.0;
  double localisation_noise_ratio = 0.0;

  map::MapConfig map;
  explore::ExplorerConfig explorer;
  explore::SessionConfig session;
  sim::DepthCameraConfig camera;
  sim::DroneConfig drone;

  float body_radius_m = 0.35f;      // planner's collision cylinder (drone body + margin)
  float body_half_height_m = 0.3f;  // covers the drone's 0.25 m sphere vertically
  float plan_z_min_m = 0.9f;        // planning bounds in z; x/y come from the world
  float plan_z_max_m = 1.6f;
  float plan_margin_m = 0.3f;        // planning bounds stay this far inside the world's bounds
  double sim_step_s = 0.05;          // control cycle / simulation step
  double session_timeout_s = 240.0;  // simulated time after which a session is declared failed
  // Metrics.
  double region_visited_share = 0.5;  // a region is visited when this share of its voxels was seen
  double box_observed_share = 0.25;   // a dynamic box is re-observed at this share of its shell
  double slice_z_m = 1.0;             // height of the heat-map slices
};

MissionConfig default_mission_config();

// Revisit's gated dynamic gain (`--dynamic-gain gated`): the thesis's dynamic term, but only for
// voxels the map has seen change (n_fo + n_of >= 1), at most once per block per session, and
// weighted so that a changing object competes with a room not seen for a few sessions. With the
// thesis's wβ = 1 the term is a few rays' worth beside thousands of revisit voxels, and a larger
// wβ alone mostly rewards rarely seen static space (its prior p is 1/2).
constexpr float kGatedDynamicWeight = 200.0f;
void use_gated_dynamic_gain(explore::GainConfig* gain);
// Revisit's revisits (`--dynamic-gain revisit`): the thesis gain, and each session flies to the
// view from which the most voxels are expected to have changed since they were last seen
// (explore::RevisitViewFinder), when one is worth it: on the way home, or before exploring with
// revisit.on_way_home = false.
void use_revisits(explore::ExplorerConfig* explorer);

// The values a parameter accepts: min <= v <= max, or min < v <= max when min_exclusive.
struct ParamRange {
  double min = 0.0;
  double max = 0.0;
  bool min_exclusive = false;
  bool contains(double v) const { return (min_exclusive ? v > min : v >= min) && v <= max; }
  std::string text() const;  // "(0, 100]"
};

// One named, documented parameter of MissionConfig (for config files and the report).
struct ConfigParam {
  std::string name;
  std::string doc;
  enum class Type { kFloat, kDouble, kUint, kBool } type;
  void* field;
  ParamRange range;  // unused for kBool
};
std::vector<ConfigParam> config_params(MissionConfig& c);

// Reads `name = value` lines ('#' comments) into c: every value in its parameter's range, each
// parameter at most once, then validate_mission_config. false with "SOURCE:LINE: message" (or
// "SOURCE: message" for a rule between parameters) on error, and c is left as it was.
bool parse_config_text(const std::string& text, const std::string& source, MissionConfig& c,
                       std::string* error);
// The same for a file (source = its path).
bool load_config_file(const std::string& path, MissionConfig& c, std::string* error);
// Every parameter in its range and the rules between them (capacity >= nodes per replan,
// z_min < z_max, min_view <= max_view, ...); false with a message naming the parameters.
bool validate_mission_config(const MissionConfig& c, std::string* error);
// The effective parameters as `name = value` lines.
std::string describe_config(MissionConfig& c);

}  // namespace revisit::explore_port
