#include "ports/linux/sim/mapping_experiment.hpp"

#include <cmath>
#include <memory>

#include "core/map/dynamic_map.hpp"
#include "ports/linux/sim/depth_camera.hpp"

namespace revisit::sim {
namespace {

struct LayerKeys {
  std::int32_t x = 0;                           // voxel column along the viewing axis
  std::int32_t y0 = 0, y1 = 0, z0 = 0, z1 = 0;  // inclusive ranges
};

}  // namespace

const char* mapping_layer_name(int layer) {
  static const char* const kNames[kLayerCount] = {"wall", "1F", "2F", "1B", "2B"};
  return layer >= 0 && layer < kLayerCount ? kNames[layer] : "?";
}

bool run_mapping_experiment(const World& scene, const MappingExperimentConfig& config,
                            MappingExperimentResult* result, std::string* error,
                            const std::function<void(std::uint32_t)>& progress) {
  const int wall_index = scene.find_box("wall");
  if (wall_index < 0) {
    *error = "scene '" + scene.name + "' has no box named 'wall'";
    return false;
  }
  if (!(config.presence >= 0.0 && config.presence <= 1.0) || config.sessions == 0 ||
      config.scans_per_session == 0 || !(config.voxel_size_m > 0.0)) {
    *error = "bad experiment configuration";
    return false;
  }

  // The scene with the wall's presence probability set and the optional grid offset.
  World world = scene;
  const double shift_m = config.surface_offset_voxels * config.voxel_size_m;
  for (WorldBox& b : world.boxes) {
    b.min.x() += shift_m;
    b.max.x() += shift_m;
  }
  WorldBox& wall = world.boxes[static_cast<std::size_t>(wall_index)];
  wall.dynamic = true;
  wall.presence = config.presence;
  world.reset_presence();

  // The wall's voxels; the scene is meant to put the wall on whole voxels.
  const double res = config.voxel_size_m;
  const auto cell = [res](double v) {
    return static_cast<std::int32_t>(std::floor(v / res + 1e-6));
  };
  const std::int32_t wx0 = cell(wall.min.x());
  const std::int32_t wx1 = cell(wall.max.x()) - 1;
  LayerKeys base;
  base.y0 = cell(wall.min.y());
  base.y1 = cell(wall.max.y()) - 1;
  base.z0 = cell(wall.min.z());
  base.z1 = cell(wall.max.z()) - 1;
  std::array<LayerKeys, kLayerCount> layers;
  const std::int32_t column[kLayerCount] = {wx0, wx0 - 1, wx0 - 2, wx1 + 1, wx1 + 2};
  for (int l = 0; l < kLayerCount; ++l) {
    layers[l] = base;
    layers[l].x = column[l];
  }
  const int wall_layers = static_cast<int>(wx1 - wx0 + 1);

  // Camera at home looking along +x, cropped to the rays that can reach the layers (with a
  // margin for noise); the crop keeps the full camera's pixel pitch.
  DepthCameraConfig camera;
  camera.width_px = config.width_px;
  camera.height_px = config.height_px;
  camera.voxel_size_m = res;
  camera.sensor_noise_ratio = config.sensor_noise_ratio;
  camera.localisation_noise_ratio = config.localisation_noise_ratio;
  camera.noise_seed = config.seed * 2 + 1;
  const Eigen::Vector3d& home = world.home;
  // Nearest face of the 2F layer, less a margin for noise and localisation error.
  const double near_x = (wx0 - 2) * res - home.x() - 0.1;
  if (near_x <= 0.3) {
    *error = "the wall must be at least 0.5 m in front of the sensor";
    return false;
  }
  const double margin = 0.15;
  camera.roi_max_tan_h =
      (std::max(std::fabs(wall.min.y() - home.y()), std::fabs(wall.max.y() - home.y())) + margin) /
      near_x;
  camera.roi_max_tan_v =
      (std::max(std::fabs(wall.min.z() - home.z()), std::fabs(wall.max.z() - home.z())) + margin) /
      near_x;
  DepthCamera sensor(world, camera);
  std::vector<hal::Vec3f> points(sensor.ray_directions().size());

  map::MapConfig map_config;
  map_config.resolution_m = static_cast<float>(res);
  map_config.params = config.params;
  map_config.block_capacity = 2048;
  const std::size_t bytes = map::DynamicMap::required_bytes(map_config);
  if (bytes == 0) {
    *error = "invalid map parameters";
    return false;
  }
  std::unique_ptr<std::max_align_t[]> memory(
      new std::max_align_t[(bytes + sizeof(std::max_align_t) - 1) / sizeof(std::max_align_t)]);
  map::DynamicMap map;
  if (map.init(map_config, memory.get(), bytes) != Status::kOk) {
    *error = "map init failed";
    return false;
  }

  MappingExperimentResult r;
  r.rays_per_scan = points.size();
  for (int l = 0; l < kLayerCount; ++l) {
    r.truth_p_fo[l] = l == kLayerWall ? config.presence : 0.0;
    r.truth_p_of[l] = l == kLayerWall ? 1.0 - config.presence : 0.5;
  }
  Rng world_rng(config.seed);
  const hal::Pose pose{
      {static_cast<float>(home.x()), static_cast<float>(home.y()), static_cast<float>(home.z())},
      0.0f};
  const float origin[3] = {pose.position.x, pose.position.y, pose.position.z};
  for (std::uint32_t s = 1; s <= config.sessions; ++s) {
    world.redraw_dynamic(world_rng);
    MappingSession rec;
    rec.wall_present = world.is_present(static_cast<std::size_t>(wall_index));
    r.sessions_with_wall += rec.wall_present ? 1 : 0;
    if (map.begin_session() != Status::kOk) {
      *error = "begin_session failed";
      return false;
    }
    for (std::uint32_t k = 0; k < config.scans_per_session; ++k) {
      hal::Scan scan;
      sensor.capture_at(pose, points.data(), points.size(), &scan);
      const Status st =
          map.insert_scan(origin, &points[0].x, scan.count, static_cast<float>(camera.max_range_m));
      static_assert(sizeof(hal::Vec3f) == 3 * sizeof(float), "packed x,y,z floats");
      if (st != Status::kOk) {
        *error = std::string("insert_scan: ") + status_name(st);
        return false;
      }
    }
    if (map.end_session() != Status::kOk) {
      *error = "end_session failed";
      return false;
    }
    for (int l = 0; l < kLayerCount; ++l) {
      double fo = 0, of = 0, occ = 0;
      int n = 0;
      // The wall layer averages every wall column (one for the 1-voxel wall).
      const int columns = l == kLayerWall ? wall_layers : 1;
      for (int c = 0; c < columns; ++c) {
        for (std::int32_t y = layers[l].y0; y <= layers[l].y1; ++y) {
          for (std::int32_t z = layers[l].z0; z <= layers[l].z1; ++z) {
            const map::VoxelInfo info = map.info(map::VoxelKey{layers[l].x + c, y, z});
            fo += info.p_fo;
            of += info.p_of;
            occ += info.state == map::VoxelState::kOccupied ? 1.0 : 0.0;
            ++n;
          }
        }
      }
      rec.p_fo[l] = fo / n;
      rec.p_of[l] = of / n;
      rec.occupied_share[l] = occ / n;
    }
    r.sessions.push_back(rec);
    if (s >= config.eval_first_session && s <= config.eval_last_session) {
      ++r.evaluated_sessions;
      for (int l = 0; l < kLayerCount; ++l) {
        r.error_p_fo[l] += std::fabs(rec.p_fo[l] - r.truth_p_fo[l]);
        r.error_p_of[l] += std::fabs(rec.p_of[l] - r.truth_p_of[l]);
      }
    }
    if (progress) progress(s);
  }
  for (int l = 0; l < kLayerCount; ++l) {
    if (r.evaluated_sessions > 0) {
      r.error_p_fo[l] /= r.evaluated_sessions;
      r.error_p_of[l] /= r.evaluated_sessions;
    }
  }
  const map::MapStats stats = map.stats();
  r.points_inserted = stats.points_inserted;
  r.dropped_updates = stats.dropped_updates;
  *result = std::move(r);
  return true;
}

}  // namespace revisit::sim
