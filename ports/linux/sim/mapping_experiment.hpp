#pragma once
#include <array>
#include <cstdint>
#include <functional>
#include <string>
#include <vector>

#include "core/map/occupancy_params.hpp"
#include "ports/linux/sim/world.hpp"

namespace revisit::sim {

// The thesis's mapping experiment (§4.1): a depth camera at the origin looks at a small wall
// (box "wall" of the scene, 1 x 10 x 10 voxels) in front of a background wall. At the start of
// each session the wall is present with probability `presence`; the camera takes
// `scans_per_session` noisy scans, which go into a DynamicMap inside one session. After every
// session the mean estimated p_fo and p_of over the voxels of each layer are recorded.
struct MappingExperimentConfig {
  map::OccupancyParams params = map::OccupancyParams::default_preset();
  double presence = 0.5;
  double sensor_noise_ratio = 0.5;        // sigma of range noise / voxel size
  double localisation_noise_ratio = 0.0;  // sigma of the per-scan position offset / voxel size
  std::uint32_t sessions = 200;
  std::uint32_t scans_per_session = 4;     // see table notes: what the thesis implies
  std::uint32_t eval_first_session = 150;  // 1-based, inclusive (thesis: sessions 150-200)
  std::uint32_t eval_last_session = 200;
  double voxel_size_m = 0.1;
  std::uint32_t width_px = 64;   // of the full 115 x 60 degree, 7 m camera: about one
  std::uint32_t height_px = 24;  // ray per voxel face at the wall
  // Shifts the scene away from the sensor by this many voxels. 0: the wall's faces lie on voxel
  // faces; 0.5 (default): its front face lies mid-voxel, as for a Gazebo box centred on a round
  // coordinate. The evaluated wall layer is the voxel column holding the front face.
  double surface_offset_voxels = 0.5;
  std::uint64_t seed = 1;
};

// Layers, front to back: two voxel layers in front of the wall, the wall, two behind.
enum MappingLayer : int { kLayerWall = 0, kLayer1F, kLayer2F, kLayer1B, kLayer2B, kLayerCount };
const char* mapping_layer_name(int layer);  // "wall", "1F", "2F", "1B", "2B"

struct MappingSession {
  bool wall_present = false;
  std::array<double, kLayerCount> p_fo{};  // mean over the layer's voxels after end_session()
  std::array<double, kLayerCount> p_of{};
  std::array<double, kLayerCount> occupied_share{};  // share of the layer occupied at the end
};

struct MappingExperimentResult {
  std::vector<MappingSession> sessions;
  // Ground truth as the thesis draws it (dashed lines of Fig. 4.3-4.5): wall p_fo = presence,
  // p_of = 1 - presence; every other layer is truly always free, so p_fo = 0, and its p_of is
  // never measured and stays at the prior 0.5 ("unmeasured ... initial states (0.5)", §4.1.2).
  std::array<double, kLayerCount> truth_p_fo{};
  std::array<double, kLayerCount> truth_p_of{};
  // Mean over the evaluated sessions of |layer mean estimate - truth| (thesis Table 4.2).
  std::array<double, kLayerCount> error_p_fo{};
  std::array<double, kLayerCount> error_p_of{};
  std::uint32_t evaluated_sessions = 0;
  std::uint32_t sessions_with_wall = 0;
  std::uint64_t points_inserted = 0;
  std::uint64_t dropped_updates = 0;  // map capacity problems (must be 0)
  std::size_t rays_per_scan = 0;
};

// Runs the experiment on `scene` (needs a box named "wall"). False with a message on a bad
// scene or config. progress(done_sessions) is called after every session.
bool run_mapping_experiment(const World& scene, const MappingExperimentConfig& config,
                            MappingExperimentResult* result, std::string* error,
                            const std::function<void(std::uint32_t)>& progress = nullptr);

}  // namespace revisit::sim
