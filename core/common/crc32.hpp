#pragma once
#include <cstddef>
#include <cstdint>

namespace revisit {

// CRC-32 (IEEE 802.3, reflected, as zlib's crc32). Chain calls by passing the previous value.
std::uint32_t crc32(const void* data, std::size_t bytes, std::uint32_t previous = 0);

}  // namespace revisit
