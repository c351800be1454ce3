#include "ports/common/scenario/map_checksum.hpp"

#include "core/common/crc32.hpp"

namespace revisit::scenario {
namespace {

void put_le(std::uint8_t* out, std::uint32_t value, int bytes) {
  for (int i = 0; i < bytes; ++i) out[i] = static_cast<std::uint8_t>(value >> (8 * i));
}

}  // namespace

MapDigest digest(const map::DynamicMap& map) {
  MapDigest d;
  map.for_each_known_voxel([&d](const map::VoxelKey& key, const map::Voxel& v) {
    std::uint8_t record[18];
    put_le(record + 0, static_cast<std::uint32_t>(key.x), 4);
    put_le(record + 4, static_cast<std::uint32_t>(key.y), 4);
    put_le(record + 8, static_cast<std::uint32_t>(key.z), 4);
    put_le(record + 12, static_cast<std::uint16_t>(v.occupancy), 2);
    put_le(record + 14, map::history(v), 4);
    d.crc = crc32(record, sizeof record, d.crc);
    ++d.known;
    if (map::state_of(v) == map::VoxelState::kOccupied) ++d.occupied;
    if (map::state_of(v) == map::VoxelState::kFree) ++d.free;
  });
  return d;
}

}  // namespace revisit::scenario
