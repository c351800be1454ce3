#pragma once
// Helpers shared by the map tests: a map that owns its buffer, and scripted observations.
#include <Eigen/Core>
#include <cstdint>
#include <memory>
#include <vector>

#include "core/map/dynamic_map.hpp"

namespace revisit::map::test {

struct OwnedMap {
  std::vector<std::uint8_t> buffer;
  DynamicMap map;

  explicit OwnedMap(const MapConfig& config) : buffer(DynamicMap::required_bytes(config)) {
    init_status = map.init(config, buffer.data(), buffer.size());
  }
  Status init_status;
};

inline MapConfig small_config(float res = 0.1f,
                              OccupancyParams params = OccupancyParams::default_preset()) {
  MapConfig c;
  c.resolution_m = res;
  c.params = params;
  c.block_capacity = 2048;
  return c;
}

// Centre of voxel k at resolution res.
inline Eigen::Vector3f centre(const VoxelKey& k, float res) {
  return {(static_cast<float>(k.x) + 0.5f) * res, (static_cast<float>(k.y) + 0.5f) * res,
          (static_cast<float>(k.z) + 0.5f) * res};
}

// One ray along +x ending in voxel `target`, starting 5 voxels before it: target gets a hit.
inline Status observe_hit(DynamicMap& m, const VoxelKey& target) {
  const float r = m.resolution_m();
  const Eigen::Vector3f p = centre(target, r);
  const Eigen::Vector3f o = p - Eigen::Vector3f(5.0f * r, 0.0f, 0.0f);
  return m.insert_scan(o, &p, 1, 100.0f);
}

// One ray along +x passing through `target` and ending 3 voxels beyond it: target gets a miss.
inline Status observe_miss(DynamicMap& m, const VoxelKey& target) {
  const float r = m.resolution_m();
  const Eigen::Vector3f c = centre(target, r);
  const Eigen::Vector3f o = c - Eigen::Vector3f(5.0f * r, 0.0f, 0.0f);
  const Eigen::Vector3f p = c + Eigen::Vector3f(3.0f * r, 0.0f, 0.0f);
  return m.insert_scan(o, &p, 1, 100.0f);
}

}  // namespace revisit::map::test
