#pragma once
#include "core/common/status.hpp"
#include "hal/types.hpp"

namespace revisit::hal {

// Where the vehicle is with respect to the last commanded target.
struct MotionProgress {
  Pose pose;                   // current pose (same estimate as PoseSource)
  Pose target;                 // last commanded target
  float distance_m = 0.0f;     // straight-line distance to target position
  float yaw_error_rad = 0.0f;  // |wrapped target yaw - yaw|
  bool has_target = false;
  bool reached = false;  // within the port's position and yaw tolerances
};

// Waypoint-level motion: the core commands a pose with yaw; the port flies there
// (straight line, its own speed and yaw-rate limits) and reports progress.
class Motion {
 public:
  // Replaces any previous target. kInvalidArgument for non-finite values.
  virtual Status command(const Pose& target) = 0;
  // Holds the current pose (the target becomes the current pose).
  virtual void stop() = 0;
  virtual MotionProgress progress() const = 0;

 protected:
  ~Motion() = default;
};

}  // namespace revisit::hal
