#pragma once
#include <octomap/Pointcloud.h>
#include <octomap/ScanGraph.h>

#include <cstdint>
#include <cstring>
#include <sstream>
#include <string>
#include <vector>

namespace revisit::io::test {

// A small scan graph written by liboctomap itself: node i has i + 2 points at (1 + j, 0.5 j, -j)
// in the sensor frame, translation (i, 2, 3) and a yaw of 90 degrees; consecutive nodes are
// connected by an edge.
inline std::vector<std::uint8_t> small_graph_bytes(int nodes = 3) {
  octomap::ScanGraph graph;
  for (int i = 0; i < nodes; ++i) {
    auto* cloud = new octomap::Pointcloud();
    for (int j = 0; j < i + 2; ++j) {
      cloud->push_back(1.0f + static_cast<float>(j), 0.5f * static_cast<float>(j),
                       -static_cast<float>(j));
    }
    const octomap::pose6d pose(static_cast<float>(i), 2.0f, 3.0f, 0.0, 0.0, M_PI / 2);
    graph.addNode(cloud, pose);
    graph.connectPrevious();
  }
  std::ostringstream out(std::ios::binary);
  graph.writeBinary(out);
  const std::string text = out.str();
  return std::vector<std::uint8_t>(text.begin(), text.end());
}

inline void put_u32(std::vector<std::uint8_t>& bytes, std::size_t offset, std::uint32_t value) {
  std::memcpy(bytes.data() + offset, &value, 4);
}
inline void put_f64(std::vector<std::uint8_t>& bytes, std::size_t offset, double value) {
  std::memcpy(bytes.data() + offset, &value, 8);
}

}  // namespace revisit::io::test
