// Writes the seed corpora of fuzz_map_load and fuzz_insert into the given directories:
//   fuzz_make_map_seeds fuzz/corpus/fuzz_map_load fuzz/corpus/fuzz_insert
// Map seeds are real map files (first byte = the fuzz target's mode byte), small enough for
// fast mutation; insert seeds are pseudo-random scripts.
#include <Eigen/Core>
#include <cstdio>
#include <string>
#include <vector>

#include "core/common/rng.hpp"
#include "core/map/dynamic_map.hpp"
#include "core/map/map_file.hpp"

namespace {

using namespace revisit;
using namespace revisit::map;

struct Sink final : ByteSink {
  std::vector<std::uint8_t> bytes;
  Status write(const void* d, std::size_t n) override {
    const auto* p = static_cast<const std::uint8_t*>(d);
    bytes.insert(bytes.end(), p, p + n);
    return Status::kOk;
  }
  Status sync() override { return Status::kOk; }
};

bool write_file(const std::string& path, std::uint8_t mode, const std::vector<std::uint8_t>& b) {
  std::FILE* f = std::fopen(path.c_str(), "wb");
  if (f == nullptr) return false;
  std::fputc(mode, f);
  std::fwrite(b.data(), 1, b.size(), f);
  return std::fclose(f) == 0;
}

std::vector<std::uint8_t> map_seed(float res, OccupancyParams params, std::uint32_t capacity,
                                   int sessions, const Eigen::Vector3f& origin) {
  MapConfig c;
  c.resolution_m = res;
  c.params = params;
  c.block_capacity = capacity;
  std::vector<std::uint8_t> buffer(DynamicMap::required_bytes(c));
  DynamicMap m;
  if (m.init(c, buffer.data(), buffer.size()) != Status::kOk) return {};
  for (int s = 0; s < sessions; ++s) {
    const Eigen::Vector3f pts[3] = {origin + Eigen::Vector3f((s % 2 ? 4.5f : 6.5f) * res, 0, 0),
                                    origin + Eigen::Vector3f(0, -9.0f * res, 2.0f * res),
                                    origin + Eigen::Vector3f(-3.2f * res, 3.3f * res, 0)};
    (void)m.begin_session();
    (void)m.insert_scan(origin, pts, 3, 50.0f * res);
    (void)m.end_session();
  }
  Sink sink;
  (void)save_map(m, sink);
  return sink.bytes;
}

}  // namespace

int main(int argc, char** argv) {
  if (argc != 3) {
    std::fprintf(stderr, "usage: %s MAP_LOAD_DIR INSERT_DIR\n", argv[0]);
    return 2;
  }
  const std::string load_dir = argv[1];
  const std::string insert_dir = argv[2];
  const Eigen::Vector3f near(0.05f, 0.05f, 0.05f);
  bool ok = true;
  ok &= write_file(load_dir + "/empty", 0,
                   map_seed(0.1f, OccupancyParams::default_preset(), 32, 0, near));
  ok &= write_file(load_dir + "/three_sessions", 0,
                   map_seed(0.1f, OccupancyParams::default_preset(), 32, 3, near));
  ok &= write_file(load_dir + "/three_sessions_resealed_short_reads", 3,
                   map_seed(0.1f, OccupancyParams::default_preset(), 32, 3, near));
  ok &= write_file(load_dir + "/fast_preset", 1,
                   map_seed(0.25f, OccupancyParams::fast_preset(), 8, 5, near));
  const float edge = static_cast<float>(kMaxVoxelCoord) - 10.0f;
  ok &= write_file(load_dir + "/extent_edge", 1,
                   map_seed(1.0f, OccupancyParams::default_preset(), 16, 2,
                            Eigen::Vector3f(-edge, edge, -edge)));
  ok &= write_file(load_dir + "/foreign_capacity", 4,
                   map_seed(0.1f, OccupancyParams::default_preset(), 1000, 1, near));
  Rng rng(2024);
  for (int i = 0; i < 8; ++i) {
    std::vector<std::uint8_t> script(static_cast<std::size_t>(64 << (i % 4)));
    for (auto& b : script) b = static_cast<std::uint8_t>(rng.next_u64());
    std::vector<std::uint8_t> body(script.begin() + 1, script.end());
    ok &= write_file(insert_dir + "/random_" + std::to_string(i), script[0], body);
  }
  return ok ? 0 : 1;
}
