#pragma once
#include <cstddef>
#include <cstdint>
#include <string>

namespace revisit::io {

// Layout of OctoMap's binary scan graph (octomap::ScanGraph::writeBinary), little endian:
//
//   u32 node_count
//   node_count x { u32 point_count
//                  point_count x { i32 3, f64 x, f64 y, f64 z }   points in the sensor frame
//                  i32 3, f64 x, y, z                            pose translation (world)
//                  i32 4, f64 w, x, y, z                         pose rotation (unit quaternion)
//                  u32 id }
//   u32 edge_count
//   edge_count x { u32 first_id, u32 second_id, pose (64 bytes as above), f64 weight }
//
// liboctomap's reader trusts every count (a corrupt one makes it reserve gigabytes or read
// garbage), so validate_scan_graph() walks the same layout first and checks each count and
// size against the bytes that remain.
constexpr std::size_t kGraphPointBytes = 4 + 3 * 8;                    // 28
constexpr std::size_t kGraphPoseBytes = (4 + 3 * 8) + (4 + 4 * 8);     // 64
constexpr std::size_t kGraphNodeFixedBytes = 4 + kGraphPoseBytes + 4;  // 72 + 28 per point
constexpr std::size_t kGraphEdgeBytes = 4 + 4 + kGraphPoseBytes + 8;   // 80

// Where and why a graph was rejected.
struct GraphError {
  std::uint64_t offset = 0;  // byte offset of the offending field
  std::string message;       // what is wrong, e.g. "node 3: point count 4000000000 needs ..."
  // "byte OFFSET: MESSAGE"
  std::string text() const { return "byte " + std::to_string(offset) + ": " + message; }
};

// What a valid graph holds.
struct GraphLayout {
  std::uint64_t file_bytes = 0;
  std::uint32_t node_count = 0;
  std::uint32_t edge_count = 0;
  std::uint64_t total_points = 0;
  std::uint32_t max_points_per_node = 0;
  // Bounding box of the node translations (sensor origins); zeros when there are no nodes.
  double origin_min[3] = {0.0, 0.0, 0.0};
  double origin_max[3] = {0.0, 0.0, 0.0};
};

// Sequential bytes of a graph (a file or a memory buffer), read front to back.
class GraphBytes {
 public:
  virtual ~GraphBytes() = default;
  // Copies up to `bytes`; returns how many were copied (fewer only at the end or on error).
  virtual std::size_t read(void* out, std::size_t bytes) = 0;
};

// Walks the whole graph of `total_bytes` bytes once, holding at most a small buffer, and
// checks: every count fits in the bytes remaining, every point/pose component count is 3 (4 for
// the rotation), pose values are finite with a unit quaternion (|q| within 1e-3 of 1), the edge
// list fills the rest of the file exactly. Point coordinates are not checked (a NaN point is
// valid input that the map rejects and counts).
bool validate_scan_graph(GraphBytes& bytes, std::uint64_t total_bytes, GraphLayout* layout,
                         GraphError* error);

}  // namespace revisit::io
