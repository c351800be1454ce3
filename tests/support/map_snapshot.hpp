#pragma once
// A deep copy of everything a DynamicMap holds (blocks by key with raw voxels, session counter,
// content statistics), to prove that a failed operation left a map exactly as it was, or that
// two maps are bit-identical. Header-only (used by tests and fuzzers).
#include <array>
#include <cstdint>
#include <cstring>
#include <map>
#include <tuple>

#include "core/map/dynamic_map.hpp"

namespace revisit::test {

struct MapSnapshot {
  using BlockKey = std::tuple<std::int32_t, std::int32_t, std::int32_t>;
  std::map<BlockKey, std::array<std::uint8_t, map::kBlockVoxels * sizeof(map::Voxel)>> blocks;
  std::uint32_t session = 0;
  bool in_session = false;
  std::uint32_t blocks_used = 0;
  std::uint64_t known_voxels = 0;
  std::size_t bytes_in_use = 0;

  static MapSnapshot of(const map::DynamicMap& m) {
    MapSnapshot s;
    m.for_each_block([&](const map::VoxelKey& b, const map::Voxel* v) {
      auto& bytes = s.blocks[BlockKey{b.x, b.y, b.z}];
      std::memcpy(bytes.data(), v, bytes.size());
    });
    s.session = m.current_session();
    s.in_session = m.in_session();
    const map::MapStats st = m.stats();
    s.blocks_used = st.blocks_used;
    s.known_voxels = st.known_voxels;
    s.bytes_in_use = st.bytes_in_use;
    return s;
  }
  friend bool operator==(const MapSnapshot& a, const MapSnapshot& b) {
    return a.blocks == b.blocks && a.session == b.session && a.in_session == b.in_session &&
           a.blocks_used == b.blocks_used && a.known_voxels == b.known_voxels &&
           a.bytes_in_use == b.bytes_in_use;
  }
  friend bool operator!=(const MapSnapshot& a, const MapSnapshot& b) { return !(a == b); }
};

}  // namespace revisit::test
