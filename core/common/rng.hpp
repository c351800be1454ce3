#pragma once
#include <cstdint>

namespace revisit {

// Seeded PRNG owned by the caller (the splitmix64 stream):
// identical sequences on every platform, no global state.
class Rng {
 public:
  explicit constexpr Rng(std::uint64_t seed = 1) : state_(seed) {}

  constexpr std::uint64_t next_u64() {
    std::uint64_t z = (state_ += 0x9E3779B97F4A7C15ULL);
    z = (z ^ (z >> 30)) * 0xBF58476D1CE4E5B9ULL;
    z = (z ^ (z >> 27)) * 0x94D049BB133111EBULL;
    return z ^ (z >> 31);
  }

  // Uniform in [0, 1) with 24 random bits: exact in float on every target.
  constexpr float uniform01() {
    return static_cast<float>(next_u64() >> 40) * (1.0f / 16777216.0f);
  }

  constexpr float uniform(float lo, float hi) { return lo + (hi - lo) * uniform01(); }

  // Uniform integer in [0, n), n > 0.
  constexpr std::uint32_t below(std::uint32_t n) {
    return static_cast<std::uint32_t>((next_u64() >> 32) * n >> 32);
  }

  constexpr std::uint64_t state() const { return state_; }

 private:
  std::uint64_t state_;
};

}  // namespace revisit
