#pragma once
// Maps with history for the persistence tests: several sessions of scans with a wall that
// toggles, so voxels carry log-odds, session stamps, start states and Markov counters.
#include <Eigen/Core>
#include <cstdint>
#include <vector>

#include "core/common/crc32.hpp"
#include "core/common/rng.hpp"
#include "core/map/dynamic_map.hpp"
#include "core/map/map_file.hpp"
#include "tests/support/memory_streams.hpp"

namespace revisit::test {

struct TestMap {
  std::vector<std::uint8_t> buffer;
  map::DynamicMap map;
  Status init_status;
  explicit TestMap(const map::MapConfig& config) : buffer(map::DynamicMap::required_bytes(config)) {
    init_status = map.init(config, buffer.data(), buffer.size());
  }
};

inline map::MapConfig persist_config(std::uint32_t block_capacity = 64, float res = 0.1f) {
  map::MapConfig c;
  c.resolution_m = res;
  c.block_capacity = block_capacity;
  return c;
}

// One scan from `origin` of `rays` random rays of length up to `range_m`, wall at x = wall_x_m.
inline Status random_scan(map::DynamicMap& m, Rng& rng, const Eigen::Vector3f& origin, int rays,
                          float range_m) {
  std::vector<Eigen::Vector3f> points;
  for (int i = 0; i < rays; ++i) {
    const Eigen::Vector3f d(rng.uniform(-1.0f, 1.0f), rng.uniform(-1.0f, 1.0f),
                            rng.uniform(-0.3f, 0.3f));
    points.push_back(origin + d * rng.uniform(0.1f, range_m));
  }
  return m.insert_scan(origin, points.data(), points.size(), range_m);
}

// A few sessions around the origin (negative coordinates included); the wall at x = 1 m is
// there in odd sessions only, so its voxels switch between free and occupied.
inline void build_history(map::DynamicMap& m, std::uint64_t seed, int sessions = 4, int rays = 40) {
  Rng rng(seed);
  for (int s = 0; s < sessions; ++s) {
    (void)m.begin_session();
    const Eigen::Vector3f origin(-0.35f, 0.05f, 0.15f);
    std::vector<Eigen::Vector3f> wall;
    for (int y = -3; y <= 3; ++y) {
      wall.emplace_back(s % 2 == 1 ? 1.05f : 1.85f, 0.1f * static_cast<float>(y) + 0.05f, 0.15f);
    }
    for (int k = 0; k < 2; ++k) (void)m.insert_scan(origin, wall.data(), wall.size(), 5.0f);
    (void)random_scan(m, rng, origin, rays, 1.5f);
    (void)m.end_session();
  }
  // Some observations outside a session too (occupancy only).
  (void)random_scan(m, rng, Eigen::Vector3f(0.2f, -0.3f, 0.0f), rays / 2, 1.0f);
}

// Two sessions of two short rays across block borders (negative coordinates included): a few
// blocks and a few dozen voxels with stamps and counters, small enough for exhaustive tests.
// `variant` moves the hits, for a second, different small map.
inline void build_small_history(map::DynamicMap& m, int variant = 0) {
  const Eigen::Vector3f origin(-0.45f, -0.05f, 0.05f);
  const float shift = 0.1f * static_cast<float>(variant);
  for (int s = 0; s < 2; ++s) {
    const Eigen::Vector3f points[2] = {{(s == 0 ? 0.55f : 0.35f) + shift, 0.15f, 0.05f},
                                       {-0.45f, -0.95f - shift, 0.25f}};
    (void)m.begin_session();
    (void)m.insert_scan(origin, points, 2, 5.0f);
    (void)m.end_session();
  }
}

inline std::vector<std::uint8_t> saved_bytes(const map::DynamicMap& m) {
  VectorSink sink;
  (void)map::save_map(m, sink);
  return sink.bytes;
}

inline Status load_bytes(map::DynamicMap& m, const std::vector<std::uint8_t>& bytes,
                         std::size_t chunk = ~std::size_t{0}) {
  SpanSource a(bytes, chunk);
  SpanSource b(bytes, chunk);
  return map::load_map(m, a, b);
}

// Cheap fingerprint of a map's whole state in allocation order (for loops that compare a map
// with itself thousands of times; MapSnapshot is the readable deep version).
inline std::uint32_t fingerprint(const map::DynamicMap& m) {
  std::uint32_t c = 0;
  for (std::uint32_t i = 0; i < m.block_count(); ++i) {
    const map::VoxelKey k = m.block_key(i);
    c = crc32(&k, sizeof k, c);
    c = crc32(m.block_voxels(i), map::kBlockVoxels * sizeof(map::Voxel), c);
  }
  const map::MapStats s = m.stats();
  const std::uint64_t extra[4] = {m.current_session(), s.blocks_used, s.known_voxels,
                                  s.bytes_in_use};
  return crc32(extra, sizeof extra, c);
}

// Recomputes the payload CRC and the header CRC of a (deliberately altered) map file, so that
// a test reaches the structural checks behind the checksums.
inline void reseal(std::vector<std::uint8_t>& f) {
  auto put32 = [&](std::size_t at, std::uint32_t v) {
    for (int i = 0; i < 4; ++i) f[at + i] = static_cast<std::uint8_t>(v >> (8 * i));
  };
  auto put64 = [&](std::size_t at, std::uint64_t v) {
    for (int i = 0; i < 8; ++i) f[at + i] = static_cast<std::uint8_t>(v >> (8 * i));
  };
  const std::size_t h = map::kMapFileHeaderBytes;
  put64(56, f.size() - h);
  put32(64, crc32(f.data() + h, f.size() - h));
  put32(map::kMapFileHeaderCrcOffset, crc32(f.data(), map::kMapFileHeaderCrcOffset));
}

}  // namespace revisit::test
