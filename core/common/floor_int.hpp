#pragma once
#include <cstdint>

namespace revisit {

// floor(v) as an integer, by truncation: exact for finite |v| < 2^31 (callers check the range).
// std::floor is a library call on baseline x86-64, which has no rounding instruction.
inline std::int32_t floor_int(float v) {
  const std::int32_t t = static_cast<std::int32_t>(v);
  return static_cast<float>(t) > v ? t - 1 : t;
}

}  // namespace revisit
