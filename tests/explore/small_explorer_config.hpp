#pragma once
// The explorer configuration of the explore unit tests: a 10 x 10 m room around the origin,
// short rays and a small tree, so that a replan takes milliseconds.
#include <cstdint>

#include "core/explore/explorer.hpp"

namespace revisit::test {

// nodes / iterations per replan, tree capacity and the way home's iterations.
inline explore::ExplorerConfig small_explorer_config(std::uint32_t nodes, std::uint32_t iterations,
                                                     std::uint32_t capacity,
                                                     std::uint32_t home_iterations) {
  explore::ExplorerConfig c;
  c.nodes_per_replan = nodes;
  c.max_iterations_per_replan = iterations;
  c.planner.capacity = capacity;
  c.planner.bounds = plan::Aabb{{-5, -5, 0.5f}, {5, 5, 1.5f}};
  c.planner.extension_range_m = 1.5f;
  c.planner.connection_radius_m = 1.5f;
  c.planner.sampling_half_extents_m = {4, 4, 0.5f};
  c.gain.range_m = 2.0f;
  c.gain.yaw_bins = 36;
  c.gain.ray_rows = 3;
  c.gain.bounds = plan::Aabb{{-5, -5, 0}, {5, 5, 2}};
  c.home_query.max_iterations = home_iterations;
  return c;
}

}  // namespace revisit::test
