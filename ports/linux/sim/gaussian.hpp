#pragma once
#include <cmath>

#include "core/common/rng.hpp"

namespace revisit::sim {

// Standard normal sample from the caller's Rng by Box-Muller (one value per call, two 53-bit
// uniforms). Deterministic for a seed on every platform, unlike std::normal_distribution,
// whose algorithm is implementation-defined.
inline double standard_normal(Rng& rng) {
  constexpr double kTwoPi = 6.283185307179586476925286766559;
  const double u1 = static_cast<double>((rng.next_u64() >> 11) + 1) * 0x1.0p-53;  // (0, 1]
  const double u2 = static_cast<double>(rng.next_u64() >> 11) * 0x1.0p-53;        // [0, 1)
  return std::sqrt(-2.0 * std::log(u1)) * std::cos(kTwoPi * u2);
}

inline double gaussian(Rng& rng, double sigma) {
  return sigma == 0.0 ? 0.0 : sigma * standard_normal(rng);
}

}  // namespace revisit::sim
