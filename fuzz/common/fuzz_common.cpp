// Fuzzes core/common: MemoryArena's contract under arbitrary request sequences, and CRC-32
// against a bitwise reference and its chaining rule.
#include <cstddef>
#include <cstdint>
#include <cstdlib>
#include <cstring>

#include "core/common/crc32.hpp"
#include "core/common/memory_arena.hpp"

namespace {

// Bit-at-a-time CRC-32 straight from the definition (reflected polynomial 0xEDB88320).
std::uint32_t crc32_reference(const std::uint8_t* p, std::size_t n) {
  std::uint32_t c = 0xFFFFFFFFu;
  for (std::size_t i = 0; i < n; ++i) {
    c ^= p[i];
    for (int k = 0; k < 8; ++k) c = (c & 1u) ? (c >> 1) ^ 0xEDB88320u : c >> 1;
  }
  return c ^ 0xFFFFFFFFu;
}

void require(bool ok) {
  if (!ok) std::abort();
}

void check_crc(const std::uint8_t* data, std::size_t size) {
  const std::uint32_t whole = revisit::crc32(data, size);
  require(whole == crc32_reference(data, size));
  const std::size_t split = size == 0 ? 0 : data[0] % (size + 1);
  require(revisit::crc32(data + split, size - split, revisit::crc32(data, split)) == whole);
}

// Each request is 3 bytes: size (16 bits), alignment exponent (0..7 -> 1..128).
void check_arena(const std::uint8_t* data, std::size_t size) {
  alignas(128) static std::uint8_t buffer[4096];
  const std::size_t capacity = size == 0 ? 0 : (std::size_t{data[0]} * 16) % (sizeof buffer + 1);
  revisit::MemoryArena arena(buffer, capacity);
  std::uintptr_t end_of_previous = reinterpret_cast<std::uintptr_t>(buffer);
  for (std::size_t i = 1; i + 3 <= size; i += 3) {
    const std::size_t bytes = std::size_t{data[i]} | (std::size_t{data[i + 1]} << 8);
    const std::size_t alignment = std::size_t{1} << (data[i + 2] % 8);
    const std::size_t used_before = arena.used();
    void* p = arena.take(bytes, alignment);
    if (p == nullptr) {
      require(arena.used() == used_before);  // a refusal changes nothing
      continue;
    }
    const auto at = reinterpret_cast<std::uintptr_t>(p);
    require(at % alignment == 0);
    require(at >= end_of_previous);  // front to back, never overlapping
    require(at + bytes <= reinterpret_cast<std::uintptr_t>(buffer) + capacity);
    require(arena.used() + arena.remaining() == capacity);
    if (bytes > 0) std::memset(p, 0xA5, bytes);  // ASan flags any piece outside the buffer
    end_of_previous = at + bytes;
  }
}

}  // namespace

extern "C" int LLVMFuzzerTestOneInput(const std::uint8_t* data, std::size_t size) {
  check_crc(data, size);
  check_arena(data, size);
  return 0;
}
