#include "core/map/block_index.hpp"

namespace revisit::map {

std::uint32_t BlockIndex::table_size(std::uint32_t requested) {
  std::uint32_t n = 2;
  while (n < requested && n < (1u << 31)) n <<= 1;
  return n;
}

bool BlockIndex::init(MemoryArena& arena, std::uint32_t table_size, std::uint32_t max_probe) {
  keys_ = arena.take_array<std::uint64_t>(table_size);
  slots_ = arena.take_array<std::uint32_t>(table_size);
  if (keys_ == nullptr || slots_ == nullptr) return false;
  mask_ = table_size - 1;
  std::uint32_t bits = 0;
  while ((1u << bits) < table_size) ++bits;
  shift_ = 64u - bits;
  max_probe_ = max_probe < table_size ? max_probe : table_size;
  clear();
  return true;
}

void BlockIndex::clear() {
  for (std::uint32_t i = 0; i <= mask_; ++i) keys_[i] = kNoBlock;
}

std::uint32_t BlockIndex::find(std::uint64_t key) const {
  std::uint32_t i = home(key);
  for (std::uint32_t n = 0; n < max_probe_; ++n, i = (i + 1) & mask_) {
    if (keys_[i] == key) return slots_[i];
    if (keys_[i] == kNoBlock) return kNone;
  }
  return kNone;
}

bool BlockIndex::insert(std::uint64_t key, std::uint32_t slot) {
  std::uint32_t i = home(key);
  for (std::uint32_t n = 0; n < max_probe_; ++n, i = (i + 1) & mask_) {
    if (keys_[i] == key) return true;
    if (keys_[i] == kNoBlock) {
      keys_[i] = key;
      slots_[i] = slot;
      return true;
    }
  }
  return false;
}

}  // namespace revisit::map
