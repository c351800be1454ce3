#pragma once
#include <cstdint>

#include "core/common/memory_arena.hpp"
#include "core/map/map_types.hpp"

namespace revisit::map {

// Block coordinates (|b| < 2^17 per axis) packed into 54 bits: 18 bits per axis, offset by 2^17.
constexpr std::uint64_t kNoBlock = ~std::uint64_t{0};
constexpr std::uint64_t pack_block(std::int32_t bx, std::int32_t by, std::int32_t bz) {
  return (static_cast<std::uint64_t>(bx + (1 << 17)) << 36) |
         (static_cast<std::uint64_t>(by + (1 << 17)) << 18) |
         static_cast<std::uint64_t>(bz + (1 << 17));
}
constexpr VoxelKey unpack_block(std::uint64_t p) {
  return {static_cast<std::int32_t>((p >> 36) & 0x3FFFFu) - (1 << 17),
          static_cast<std::int32_t>((p >> 18) & 0x3FFFFu) - (1 << 17),
          static_cast<std::int32_t>(p & 0x3FFFFu) - (1 << 17)};
}

// Open-addressing hash from packed block key to pool slot: linear probing over a power-of-two
// table, at most max_probe slots per lookup, no deletion (so no tombstones), no rehash.
class BlockIndex {
 public:
  static constexpr std::uint32_t kNone = 0xFFFFFFFFu;

  static std::uint32_t table_size(std::uint32_t requested);  // next power of two (>= 2)
  static std::size_t bytes_for(std::uint32_t table_size) {
    return std::size_t{table_size} * (sizeof(std::uint64_t) + sizeof(std::uint32_t));
  }
  bool init(MemoryArena& arena, std::uint32_t table_size, std::uint32_t max_probe);
  void clear();

  // Slot of key, or kNone.
  std::uint32_t find(std::uint64_t key) const;
  // Stores key -> slot unless key is present; false if no free entry within max_probe.
  bool insert(std::uint64_t key, std::uint32_t slot);

 private:
  std::uint32_t home(std::uint64_t key) const {
    return static_cast<std::uint32_t>((key * 0x9E3779B97F4A7C15ull) >> shift_);
  }
  std::uint64_t* keys_ = nullptr;
  std::uint32_t* slots_ = nullptr;
  std::uint32_t mask_ = 0;
  std::uint32_t shift_ = 63;
  std::uint32_t max_probe_ = 1;
};

}  // namespace revisit::map
