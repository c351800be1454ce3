#pragma once
#include <cstdint>

#include "core/map/dynamic_map.hpp"

namespace revisit::scenario {

// Summary of a map's content for comparing runs across platforms.
struct MapDigest {
  std::uint32_t crc = 0;    // CRC-32 over every known voxel, in the map's block order
  std::uint32_t known = 0;  // known voxels
  std::uint32_t occupied = 0;
  std::uint32_t free = 0;
};

// Every known voxel contributes its key (3 x int32), log-odds (int16), last session (uint16)
// and Markov counters (uint32), serialised little-endian field by field, so the digest does
// not depend on struct layout or byte order.
MapDigest digest(const map::DynamicMap& map);

}  // namespace revisit::scenario
