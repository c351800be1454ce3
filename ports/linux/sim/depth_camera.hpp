#pragma once
#include <Eigen/Core>
#include <cstdint>
#include <vector>

#include "core/common/rng.hpp"
#include "hal/clock.hpp"
#include "hal/depth_sensor.hpp"
#include "hal/pose_source.hpp"
#include "ports/linux/sim/world.hpp"

namespace revisit::sim {

// A simulated depth camera. Noise is given as ratios of its standard deviation to the map's
// voxel size (thesis §4.1.1): a ratio of 0.5 with 0.1 m voxels is sigma = 0.05 m.
struct DepthCameraConfig {
  double hfov_deg = 115.0;  // thesis code: 115 x 60 degrees, 7 m
  double vfov_deg = 60.0;
  double max_range_m = 7.0;
  std::uint32_t width_px = 160;  // 160 x 60 gives about equal pixel pitch in both axes
  std::uint32_t height_px = 60;
  double voxel_size_m = 0.1;
  // Sensor noise: each point's range along its ray gets its own N(0, (ratio * voxel)^2).
  double sensor_noise_ratio = 0.0;
  // Localisation noise: per scan, the true sensor position is the nominal one plus an
  // N(0, (ratio * voxel)^2) offset on each axis; the points are then reported in the world frame
  // through the nominal pose, so they all share one error (the map is given the nominal pose).
  double localisation_noise_ratio = 0.0;
  // Optional per-scan yaw error of the true pose, sigma in degrees (not a ratio: an angle).
  double localisation_yaw_noise_deg = 0.0;
  std::uint64_t noise_seed = 1;
  // Region of interest: only pixels whose ray has |left/forward| <= roi_max_tan_h and
  // |up/forward| <= roi_max_tan_v are cast (infinity = the whole image). The pixel grid and pitch
  // stay those of the full image, so a crop sees exactly what the full camera sees there.
  double roi_max_tan_h = __builtin_inf();
  double roi_max_tan_v = __builtin_inf();
};

// What actually happened in the last scan (for tests and experiment diagnostics).
struct ScanTruth {
  hal::Pose nominal;
  Eigen::Vector3d true_position = Eigen::Vector3d::Zero();
  double true_yaw_rad = 0.0;
  std::size_t hits = 0;  // rays that hit a present box within max range
};

// Pinhole camera, level, looking along the pose's yaw; rays through pixel centres, row-major from
// the top-left pixel. Each ray is cast exactly against the world's present boxes (slab method).
// Hits become points at the (noisy) range along the ray; rays with no hit within max range
// become miss points at hal::kMissRangeFactor * max range (see hal::Scan). A noisy range that
// ends beyond max range is kept as is (the map then treats it as free up to max range).
class DepthCamera final : public hal::DepthSensor {
 public:
  // pose_source and clock are needed only by capture(); capture_at() takes the pose directly.
  DepthCamera(const World& world, const DepthCameraConfig& config,
              const hal::PoseSource* pose_source = nullptr, const hal::Clock* clock = nullptr);

  hal::DepthSensorInfo info() const override;
  // Captures from the pose source's current (nominal) pose.
  Status capture(hal::Vec3f* points, std::size_t capacity, hal::Scan* scan) override;
  // Captures from a given nominal pose.
  Status capture_at(const hal::Pose& nominal, hal::Vec3f* points, std::size_t capacity,
                    hal::Scan* scan);

  const DepthCameraConfig& config() const { return config_; }
  const ScanTruth& last_truth() const { return truth_; }
  // Unit ray directions in the sensor frame (x forward, y left, z up), row-major over the
  // pixels inside the region of interest (all pixels by default).
  const std::vector<Eigen::Vector3d>& ray_directions() const { return rays_; }

 private:
  const World& world_;
  DepthCameraConfig config_;
  const hal::PoseSource* pose_source_;
  const hal::Clock* clock_;
  Rng rng_;
  std::vector<Eigen::Vector3d> rays_;
  std::vector<int> candidates_;  // boxes within range of this scan's true origin
  ScanTruth truth_;
};

}  // namespace revisit::sim
