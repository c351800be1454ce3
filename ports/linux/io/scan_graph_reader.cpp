#include "ports/linux/io/scan_graph_reader.hpp"

#include <octomap/Pointcloud.h>
#include <octomap/math/Pose6D.h>

#include <cerrno>
#include <cstdio>
#include <cstring>
#include <istream>
#include <streambuf>

#include "ports/linux/io/quiet_stderr.hpp"

namespace revisit::io {
namespace {

// GraphBytes over an istream (the validating pass over a file).
class StreamBytes final : public GraphBytes {
 public:
  explicit StreamBytes(std::istream& in) : in_(in) {}
  std::size_t read(void* out, std::size_t bytes) override {
    in_.read(static_cast<char*>(out), static_cast<std::streamsize>(bytes));
    return static_cast<std::size_t>(in_.gcount());
  }

 private:
  std::istream& in_;
};

// GraphBytes over memory.
class MemoryBytes final : public GraphBytes {
 public:
  MemoryBytes(const std::uint8_t* data, std::size_t size) : data_(data), size_(size) {}
  std::size_t read(void* out, std::size_t bytes) override {
    const std::size_t n = std::min(bytes, size_ - pos_);
    if (n > 0) std::memcpy(out, data_ + pos_, n);
    pos_ += n;
    return n;
  }

 private:
  const std::uint8_t* data_;
  std::size_t size_;
  std::size_t pos_ = 0;
};

// A read-only streambuf over a caller's buffer, so liboctomap can parse memory without a copy.
class MemoryStreambuf final : public std::streambuf {
 public:
  MemoryStreambuf(const std::uint8_t* data, std::size_t size, std::size_t start) {
    char* p = const_cast<char*>(reinterpret_cast<const char*>(data));
    setg(p, p + start, p + size);
  }
  std::uint64_t position() const { return static_cast<std::uint64_t>(gptr() - eback()); }
};

// Parses one node at the stream's position with liboctomap. The graph was validated, so the
// counts liboctomap trusts are known to fit.
bool parse_node(std::istream& in, Scan* scan) {
  octomap::Pointcloud cloud;
  octomath::Pose6D pose;
  {
    QuietStderr quiet;
    cloud.readBinary(in);
    pose.readBinary(in);
  }
  std::uint32_t id = 0;
  in.read(reinterpret_cast<char*>(&id), sizeof(id));
  if (!in) return false;
  cloud.transform(pose);
  scan->id = id;
  scan->origin[0] = pose.trans().x();
  scan->origin[1] = pose.trans().y();
  scan->origin[2] = pose.trans().z();
  scan->points_xyz.resize(cloud.size() * 3);
  float* out = scan->points_xyz.data();
  for (const octomap::point3d& p : cloud) {
    *out++ = p.x();
    *out++ = p.y();
    *out++ = p.z();
  }
  return true;
}

}  // namespace

bool ScanGraphFile::open(const std::string& path, GraphError* error) {
  *error = GraphError{};
  in_.close();
  in_.clear();
  in_.open(path, std::ios::binary);
  if (!in_) {
    error->message = "cannot open " + path + ": " + std::strerror(errno);
    return false;
  }
  in_.seekg(0, std::ios::end);
  const std::streamoff size = in_.tellg();
  in_.seekg(0, std::ios::beg);
  if (size < 0) {
    error->message = "cannot determine the size of " + path;
    return false;
  }
  StreamBytes bytes(in_);
  if (!validate_scan_graph(bytes, static_cast<std::uint64_t>(size), &layout_, error)) {
    return false;
  }
  in_.clear();
  in_.seekg(4, std::ios::beg);  // first node
  next_node_ = 0;
  offset_ = 4;
  return static_cast<bool>(in_);
}

bool ScanGraphFile::next(Scan* scan, GraphError* error) {
  *error = GraphError{};
  if (next_node_ >= layout_.node_count) return false;
  if (!parse_node(in_, scan)) {
    error->offset = offset_;
    error->message = "node " + std::to_string(next_node_) +
                     ": liboctomap could not read it (did the file change after opening?)";
    return false;
  }
  offset_ = static_cast<std::uint64_t>(in_.tellg());
  ++next_node_;
  return true;
}

bool read_scan_graph_file(const std::string& path, std::vector<Scan>* scans, GraphLayout* layout,
                          GraphError* error) {
  ScanGraphFile file;
  if (!file.open(path, error)) return false;
  scans->clear();
  scans->reserve(file.layout().node_count);
  Scan scan;
  while (file.next(&scan, error)) scans->push_back(std::move(scan));
  if (!error->message.empty()) return false;
  if (layout != nullptr) *layout = file.layout();
  return true;
}

bool read_scan_graph_bytes(const std::uint8_t* data, std::size_t size, std::vector<Scan>* scans,
                           GraphError* error) {
  *error = GraphError{};
  scans->clear();
  MemoryBytes bytes(data, size);
  GraphLayout layout;
  if (!validate_scan_graph(bytes, size, &layout, error)) return false;
  MemoryStreambuf buffer(data, size, 4);  // starts at the first node
  std::istream in(&buffer);
  scans->reserve(layout.node_count);
  for (std::uint32_t node = 0; node < layout.node_count; ++node) {
    Scan scan;
    if (!parse_node(in, &scan)) {
      error->offset = buffer.position();
      error->message = "node " + std::to_string(node) + ": liboctomap could not read it";
      return false;
    }
    scans->push_back(std::move(scan));
  }
  return true;
}

}  // namespace revisit::io
