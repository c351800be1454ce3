// Builds against the installed headers and library: a map in a static buffer, one scan, the
// voxel it hit and the voxels its ray crossed. Exit status 0 when they read back as expected.
#include <cstdint>
#include <cstdio>

#include "core/map/dynamic_map.hpp"
#include "hal/motion.hpp"

// The HAL's headers are installed too (a port implements them).
static_assert(sizeof(revisit::hal::MotionProgress) > 0, "hal/motion.hpp is usable");

namespace {
alignas(64) unsigned char g_map_memory[1u << 20];
}

int main() {
  revisit::map::MapConfig config;
  config.resolution_m = 0.1f;
  config.block_capacity = 256;
  if (revisit::map::DynamicMap::required_bytes(config) > sizeof(g_map_memory)) return 2;
  revisit::map::DynamicMap map;
  if (map.init(config, g_map_memory, sizeof(g_map_memory)) != revisit::Status::kOk) return 3;
  const float origin[3] = {0.05f, 0.05f, 0.05f};
  const float points[3] = {1.05f, 0.05f, 0.05f};
  if (map.insert_scan(origin, points, 1, 5.0f) != revisit::Status::kOk) return 4;
  const revisit::map::VoxelState hit = map.state_at(Eigen::Vector3f(1.05f, 0.05f, 0.05f));
  const revisit::map::VoxelState crossed = map.state_at(Eigen::Vector3f(0.55f, 0.05f, 0.05f));
  std::printf("consumer: hit %d, crossed %d\n", static_cast<int>(hit), static_cast<int>(crossed));
  return hit == revisit::map::VoxelState::kOccupied && crossed == revisit::map::VoxelState::kFree
             ? 0
             : 1;
}
