#pragma once
#include <cmath>
#include <cstdint>

#include "hal/clock.hpp"

namespace revisit::sim {

// Simulated monotonic time; only advance() moves it (the drone advances it as it flies).
class SimClock final : public hal::Clock {
 public:
  std::uint64_t now_us() const override { return now_us_; }
  double now_s() const { return static_cast<double>(now_us_) * 1e-6; }
  void advance(double dt_s) {
    if (dt_s > 0.0) now_us_ += static_cast<std::uint64_t>(std::llround(dt_s * 1e6));
  }

 private:
  std::uint64_t now_us_ = 0;
};

}  // namespace revisit::sim
