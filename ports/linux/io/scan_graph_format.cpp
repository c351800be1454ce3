#include "ports/linux/io/scan_graph_format.hpp"

#include <cmath>
#include <cstring>
#include <vector>

namespace revisit::io {
namespace {

// Reads through GraphBytes while tracking the offset and the bytes left.
class Walker {
 public:
  Walker(GraphBytes& bytes, std::uint64_t total) : bytes_(bytes), total_(total) {}

  std::uint64_t offset() const { return offset_; }
  std::uint64_t remaining() const { return total_ - offset_; }

  bool read(void* out, std::size_t n, const char* what, GraphError* error) {
    if (remaining() < n) {
      fail(error, std::string("file ends inside ") + what + " (needs " + std::to_string(n) +
                      " bytes, " + std::to_string(remaining()) + " remain)");
      return false;
    }
    const std::size_t got = bytes_.read(out, n);
    if (got != n) {
      fail(error, std::string("read error inside ") + what);
      return false;
    }
    offset_ += n;
    return true;
  }

  bool fail(GraphError* error, const std::string& message) const {
    error->offset = offset_;
    error->message = message;
    return false;
  }

 private:
  GraphBytes& bytes_;
  std::uint64_t total_;
  std::uint64_t offset_ = 0;
};

std::uint32_t load_u32(const unsigned char* p) {
  std::uint32_t v;
  std::memcpy(&v, p, 4);
  return v;
}
std::int32_t load_i32(const unsigned char* p) {
  std::int32_t v;
  std::memcpy(&v, p, 4);
  return v;
}
double load_f64(const unsigned char* p) {
  double v;
  std::memcpy(&v, p, 8);
  return v;
}

// Checks the pose at the walker's position and returns its translation in translation[3].
bool check_pose(Walker& w, const std::string& where, double translation[3], GraphError* error) {
  unsigned char pose[kGraphPoseBytes];
  const std::uint64_t start = w.offset();
  if (!w.read(pose, sizeof(pose), (where + " pose").c_str(), error)) return false;
  const std::int32_t n_trans = load_i32(pose);
  const std::int32_t n_rot = load_i32(pose + 28);
  if (n_trans != 3 || n_rot != 4) {
    error->offset = n_trans != 3 ? start : start + 28;
    error->message = where + " pose: component count " +
                     std::to_string(n_trans != 3 ? n_trans : n_rot) + ", expected " +
                     (n_trans != 3 ? "3" : "4");
    return false;
  }
  double norm2 = 0.0;
  for (int i = 0; i < 7; ++i) {
    const double v = load_f64(pose + (i < 3 ? 4 + 8 * i : 32 + 8 * (i - 3)));
    if (!std::isfinite(v)) {
      error->offset = start;
      error->message = where + " pose: non-finite value";
      return false;
    }
    if (i < 3) translation[i] = v;
    if (i >= 3) norm2 += v * v;
  }
  if (std::fabs(std::sqrt(norm2) - 1.0) > 1e-3) {
    error->offset = start + 28;
    error->message = where + " pose: rotation quaternion has norm " +
                     std::to_string(std::sqrt(norm2)) + ", expected 1";
    return false;
  }
  return true;
}

}  // namespace

bool validate_scan_graph(GraphBytes& bytes, std::uint64_t total_bytes, GraphLayout* layout,
                         GraphError* error) {
  Walker w(bytes, total_bytes);
  GraphLayout out;
  out.file_bytes = total_bytes;
  unsigned char word[4];
  if (!w.read(word, 4, "the node count", error)) return false;
  out.node_count = load_u32(word);
  // Every node needs at least its fixed part; the edge count follows.
  const std::uint64_t min_bytes = std::uint64_t{out.node_count} * kGraphNodeFixedBytes + 4;
  if (min_bytes > w.remaining()) {
    error->offset = 0;
    error->message = "node count " + std::to_string(out.node_count) + " needs at least " +
                     std::to_string(min_bytes + 4) + " bytes, the file has " +
                     std::to_string(total_bytes);
    return false;
  }

  constexpr std::size_t kChunkPoints = 4096;
  std::vector<unsigned char> chunk(kChunkPoints * kGraphPointBytes);
  for (std::uint32_t node = 0; node < out.node_count; ++node) {
    const std::string where = "node " + std::to_string(node);
    const std::uint64_t count_offset = w.offset();
    if (!w.read(word, 4, (where + " point count").c_str(), error)) return false;
    const std::uint32_t points = load_u32(word);
    // This node's points and fixed tail, then at least the fixed part of every later node.
    const std::uint64_t need = std::uint64_t{points} * kGraphPointBytes + kGraphPoseBytes + 4 +
                               std::uint64_t{out.node_count - node - 1} * kGraphNodeFixedBytes + 4;
    if (need > w.remaining()) {
      error->offset = count_offset;
      error->message = where + ": point count " + std::to_string(points) + " needs " +
                       std::to_string(need) + " more bytes, " + std::to_string(w.remaining()) +
                       " remain";
      return false;
    }
    for (std::uint32_t done = 0; done < points;) {
      const std::uint32_t n =
          static_cast<std::uint32_t>(std::min<std::uint64_t>(kChunkPoints, points - done));
      const std::uint64_t chunk_offset = w.offset();
      if (!w.read(chunk.data(), n * kGraphPointBytes, (where + " points").c_str(), error)) {
        return false;
      }
      for (std::uint32_t i = 0; i < n; ++i) {
        const std::int32_t components = load_i32(chunk.data() + i * kGraphPointBytes);
        if (components != 3) {
          error->offset = chunk_offset + i * kGraphPointBytes;
          error->message = where + " point " + std::to_string(done + i) + ": component count " +
                           std::to_string(components) + ", expected 3";
          return false;
        }
      }
      done += n;
    }
    double t[3];
    if (!check_pose(w, where, t, error)) return false;
    for (int a = 0; a < 3; ++a) {
      out.origin_min[a] = node == 0 ? t[a] : std::min(out.origin_min[a], t[a]);
      out.origin_max[a] = node == 0 ? t[a] : std::max(out.origin_max[a], t[a]);
    }
    if (!w.read(word, 4, (where + " id").c_str(), error)) return false;
    out.total_points += points;
    out.max_points_per_node = std::max(out.max_points_per_node, points);
  }

  const std::uint64_t edges_offset = w.offset();
  if (!w.read(word, 4, "the edge count", error)) return false;
  out.edge_count = load_u32(word);
  const std::uint64_t edge_bytes = std::uint64_t{out.edge_count} * kGraphEdgeBytes;
  if (edge_bytes != w.remaining()) {
    error->offset = edges_offset;
    error->message =
        "edge count " + std::to_string(out.edge_count) + " needs " + std::to_string(edge_bytes) +
        " bytes, " + std::to_string(w.remaining()) +
        (edge_bytes < w.remaining() ? " remain (trailing bytes after the graph)" : " remain");
    return false;
  }
  // Edges are not used by Revisit; their sizes are all that matters for safety.
  *layout = out;
  return true;
}

}  // namespace revisit::io
