#pragma once
#include <octomap/Pointcloud.h>
#include <octomap/ScanGraph.h>

#include <algorithm>
#include <cmath>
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

// Three scans of a closed 6 x 5 x 3 m room (a 48 x 24 ray sphere each, yawed sensors), with
// rays beyond a 4 m max range: realistic free space, walls and max-range cuts.
inline std::vector<std::uint8_t> room_graph_bytes() {
  octomap::ScanGraph graph;
  const double lo[3] = {-3.01, -2.52, -0.03}, hi[3] = {2.99, 2.48, 2.97};
  for (int scan = 0; scan < 3; ++scan) {
    const double o[3] = {0.03 + 0.7 * scan, 0.02 - 0.3 * scan, 1.41};
    const double yaw = 0.3 + 1.1 * scan;
    const double c = std::cos(yaw), s = std::sin(yaw);
    auto* cloud = new octomap::Pointcloud();
    for (int i = 0; i < 48; ++i) {
      for (int j = 0; j < 24; ++j) {
        const double az = -M_PI + (i + 0.5) * (2 * M_PI / 48);
        const double el = -1.2 + (j + 0.5) * (2.4 / 24);
        const double ds[3] = {std::cos(el) * std::cos(az), std::cos(el) * std::sin(az),
                              std::sin(el)};
        const double dw[3] = {c * ds[0] - s * ds[1], s * ds[0] + c * ds[1], ds[2]};
        double t = 1e30;
        for (int a = 0; a < 3; ++a) {
          if (dw[a] > 1e-12) t = std::min(t, (hi[a] - o[a]) / dw[a]);
          if (dw[a] < -1e-12) t = std::min(t, (lo[a] - o[a]) / dw[a]);
        }
        cloud->push_back(static_cast<float>(t * ds[0]), static_cast<float>(t * ds[1]),
                         static_cast<float>(t * ds[2]));
      }
    }
    graph.addNode(cloud, octomap::pose6d(static_cast<float>(o[0]), static_cast<float>(o[1]),
                                         static_cast<float>(o[2]), 0.0, 0.0, yaw));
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
