#pragma once
#include <cstddef>
#include <cstdint>

#include "core/common/status.hpp"
#include "hal/types.hpp"

namespace revisit::hal {

// Fixed properties of a depth camera: a pinhole camera with rays through pixel centres.
struct DepthSensorInfo {
  float hfov_rad = 0.0f;
  float vfov_rad = 0.0f;
  float max_range_m = 0.0f;
  std::uint32_t width_px = 0;
  std::uint32_t height_px = 0;
  // Upper bound on Scan::count: the buffer a caller must hand to capture().
  std::size_t max_points() const { return std::size_t{width_px} * height_px; }
};

// One scan, all in the world frame as the robot believes it to be (its nominal pose).
// Convention for rays that return nothing within max range ("misses"): the point is placed
// along the ray at kMissRangeFactor * max_range_m from the origin. A map inserting the scan
// with the same max range therefore clears free space up to max range and records no hit,
// which is exactly how it treats any point beyond max range.
struct Scan {
  Vec3f origin;          // sensor origin
  float yaw_rad = 0.0f;  // sensor heading at capture
  float max_range_m = 0.0f;
  std::size_t count = 0;   // points written to the caller's buffer
  std::size_t misses = 0;  // of which miss points (beyond max range by construction)
  std::uint64_t stamp_us = 0;
};

constexpr float kMissRangeFactor = 2.0f;

// A range sensor. capture() writes at most `capacity` points into `points` (caller memory,
// no allocation). If the sensor has more rays than `capacity` it writes what fits, sets
// scan->count = capacity and returns Status::kCapacity: nothing is dropped silently.
class DepthSensor {
 public:
  virtual DepthSensorInfo info() const = 0;
  virtual Status capture(Vec3f* points, std::size_t capacity, Scan* scan) = 0;

 protected:
  ~DepthSensor() = default;
};

}  // namespace revisit::hal
