#pragma once
#include <cstddef>
#include <cstdint>
#include <fstream>
#include <memory>
#include <string>
#include <vector>

#include "ports/linux/io/scan_graph_format.hpp"

namespace revisit::io {

// One node of a scan graph, ready for DynamicMap::insert_scan: the sensor origin (the pose's
// translation) and the points mapped to the world frame by the node's pose.
struct Scan {
  std::uint32_t id = 0;
  float origin[3] = {0.0f, 0.0f, 0.0f};
  std::vector<float> points_xyz;  // x, y, z per point, world frame
  std::size_t point_count() const { return points_xyz.size() / 3; }
};

// A scan graph file read node by node: open() validates the whole file in one streaming pass
// (validate_scan_graph), then next() parses one node at a time with liboctomap
// (Pointcloud/Pose6D::readBinary, Pointcloud::transform), so only one node is in memory.
class ScanGraphFile {
 public:
  bool open(const std::string& path, GraphError* error);
  const GraphLayout& layout() const { return layout_; }
  // The next node into *scan (its buffers are reused). false at the end (error->message empty)
  // or on a read error (message set).
  bool next(Scan* scan, GraphError* error);

 private:
  std::ifstream in_;
  GraphLayout layout_;
  std::uint32_t next_node_ = 0;
  std::uint64_t offset_ = 0;
};

// Reads every node of a file (validated first). For the benchmark, which pre-loads all scans.
bool read_scan_graph_file(const std::string& path, std::vector<Scan>* scans, GraphLayout* layout,
                          GraphError* error);

// Bytes in, error or scans out: validates, then parses with liboctomap from memory without a
// copy. The entry point of the scan graph fuzz target; never allocates more than a small
// multiple of `size`.
bool read_scan_graph_bytes(const std::uint8_t* data, std::size_t size, std::vector<Scan>* scans,
                           GraphError* error);

}  // namespace revisit::io
