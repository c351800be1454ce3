#pragma once
#include <cstdint>

namespace revisit::hal {

// Monotonic time since an arbitrary epoch (boot, or simulation start). Never goes back.
class Clock {
 public:
  virtual std::uint64_t now_us() const = 0;

 protected:
  ~Clock() = default;
};

inline float seconds_between(std::uint64_t from_us, std::uint64_t to_us) {
  return static_cast<float>(static_cast<double>(to_us - from_us) * 1e-6);
}

}  // namespace revisit::hal
