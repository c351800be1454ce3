// fuzz_scan_graph: arbitrary bytes as an OctoMap binary scan graph. Either a clean error (a
// message, an offset inside the input) or scans that agree with the validator's layout (node
// and point counts, finite origins); the scans then go through DynamicMap::insert_scan (max
// range 5 m, a small pool), after which the map's invariants must hold.
#include <cmath>
#include <cstdio>
#include <cstdlib>
#include <cstring>
#include <vector>

#include "core/map/dynamic_map.hpp"
#include "ports/linux/io/scan_graph_format.hpp"
#include "ports/linux/io/scan_graph_reader.hpp"
#include "tests/support/map_invariants.hpp"

namespace {

using namespace revisit;

[[noreturn]] void fail(const char* what, const std::string& detail = "") {
  std::fprintf(stderr, "fuzz_scan_graph: %s %s\n", what, detail.c_str());
  std::abort();
}

class MemoryBytes final : public io::GraphBytes {
 public:
  MemoryBytes(const std::uint8_t* d, std::size_t n) : d_(d), n_(n) {}
  std::size_t read(void* out, std::size_t bytes) override {
    const std::size_t take = bytes < n_ - pos_ ? bytes : n_ - pos_;
    if (take > 0) std::memcpy(out, d_ + pos_, take);
    pos_ += take;
    return take;
  }

 private:
  const std::uint8_t* d_;
  std::size_t n_;
  std::size_t pos_ = 0;
};

}  // namespace

extern "C" int LLVMFuzzerTestOneInput(const std::uint8_t* data, std::size_t size) {
  MemoryBytes bytes(data, size);
  io::GraphLayout layout;
  io::GraphError verror;
  const bool valid = io::validate_scan_graph(bytes, size, &layout, &verror);
  std::vector<io::Scan> scans;
  io::GraphError error;
  const bool ok = io::read_scan_graph_bytes(data, size, &scans, &error);
  if (valid != ok) fail("validator and reader disagree:", ok ? verror.text() : error.text());
  if (!ok) {
    if (error.message.empty()) fail("an error without a message");
    if (error.offset > size) fail("error offset beyond the input:", error.text());
    return 0;
  }
  if (scans.size() != layout.node_count) fail("node count differs from the layout");
  std::uint64_t points = 0;
  for (const io::Scan& s : scans) {
    if (s.points_xyz.size() % 3 != 0) fail("a partial point");
    points += s.point_count();
    for (float o : s.origin) {
      // Known and reported: a finite double translation beyond float range becomes +-inf in
      // Scan::origin (the map then rejects that scan's points, counted). NaN cannot come from
      // a validated pose.
      if (std::isnan(o)) fail("a NaN origin from a validated pose");
    }
  }
  if (points != layout.total_points) fail("point count differs from the layout");

  map::MapConfig config;
  config.block_capacity = 16;
  static std::vector<std::uint8_t> buffer(map::DynamicMap::required_bytes(config));
  map::DynamicMap m;
  if (m.init(config, buffer.data(), buffer.size()) != Status::kOk) fail("map init");
  for (const io::Scan& s : scans) {
    const Status st = m.insert_scan(s.origin, s.points_xyz.data(), s.point_count(), 5.0f);
    const bool finite_origin =
        std::isfinite(s.origin[0]) && std::isfinite(s.origin[1]) && std::isfinite(s.origin[2]);
    const bool refused =
        finite_origin ? st == Status::kOutOfBounds : st == Status::kInvalidArgument;
    if (st != Status::kOk && st != Status::kCapacity && !refused) {
      fail("insert_scan:", status_name(st));
    }
  }
  const std::string broken = test::check_map_invariants(m);
  if (!broken.empty()) fail("map invariant:", broken);
  return 0;
}
