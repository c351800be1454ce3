#pragma once
#include <cstdint>

#include "core/common/status.hpp"
#include "hal/types.hpp"

namespace revisit::hal {

// The robot's estimate of its own pose (odometry / state estimator). In simulation this is
// the nominal pose; any localisation error lives in the sensor model, not here.
class PoseSource {
 public:
  // kNotInitialised while no estimate is available yet.
  virtual Status pose(Pose* out, std::uint64_t* stamp_us) const = 0;

 protected:
  ~PoseSource() = default;
};

}  // namespace revisit::hal
