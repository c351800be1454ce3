#include "ports/linux/sim/depth_camera.hpp"

#include <cmath>

#include "ports/linux/sim/gaussian.hpp"
#include "ports/linux/sim/raycast.hpp"

namespace revisit::sim {
namespace {

constexpr double kDegToRad = 3.14159265358979323846 / 180.0;

}  // namespace

DepthCamera::DepthCamera(const World& world, const DepthCameraConfig& config,
                         const hal::PoseSource* pose_source, const hal::Clock* clock)
    : world_(world),
      config_(config),
      pose_source_(pose_source),
      clock_(clock),
      rng_(config.noise_seed) {
  const double th = std::tan(0.5 * config.hfov_deg * kDegToRad);
  const double tv = std::tan(0.5 * config.vfov_deg * kDegToRad);
  const double w = config.width_px;
  const double h = config.height_px;
  rays_.reserve(std::size_t{config.width_px} * config.height_px);
  for (std::uint32_t v = 0; v < config.height_px; ++v) {
    for (std::uint32_t u = 0; u < config.width_px; ++u) {
      const double left = th * (1.0 - 2.0 * (u + 0.5) / w);
      const double up = tv * (1.0 - 2.0 * (v + 0.5) / h);
      if (std::fabs(left) > config.roi_max_tan_h || std::fabs(up) > config.roi_max_tan_v) continue;
      rays_.push_back(Eigen::Vector3d(1.0, left, up).normalized());
    }
  }
}

hal::DepthSensorInfo DepthCamera::info() const {
  hal::DepthSensorInfo i;
  i.hfov_rad = static_cast<float>(config_.hfov_deg * kDegToRad);
  i.vfov_rad = static_cast<float>(config_.vfov_deg * kDegToRad);
  i.max_range_m = static_cast<float>(config_.max_range_m);
  i.width_px = config_.width_px;
  i.height_px = config_.height_px;
  return i;
}

Status DepthCamera::capture(hal::Vec3f* points, std::size_t capacity, hal::Scan* scan) {
  if (pose_source_ == nullptr) return Status::kNotInitialised;
  hal::Pose pose;
  const Status s = pose_source_->pose(&pose, nullptr);
  if (s != Status::kOk) return s;
  return capture_at(pose, points, capacity, scan);
}

Status DepthCamera::capture_at(const hal::Pose& nominal, hal::Vec3f* points, std::size_t capacity,
                               hal::Scan* scan) {
  if (scan == nullptr || (points == nullptr && capacity > 0)) return Status::kInvalidArgument;
  const Eigen::Vector3d nominal_position(nominal.position.x, nominal.position.y,
                                         nominal.position.z);
  const double nominal_yaw = nominal.yaw_rad;
  if (!nominal_position.allFinite() || !std::isfinite(nominal_yaw)) {
    return Status::kInvalidArgument;
  }

  // One localisation error per scan, drawn before any per-point noise (fixed draw order).
  const double loc_sigma = config_.localisation_noise_ratio * config_.voxel_size_m;
  Eigen::Vector3d offset = Eigen::Vector3d::Zero();
  double yaw_offset = 0.0;
  if (loc_sigma > 0.0) {
    for (int a = 0; a < 3; ++a) offset[a] = gaussian(rng_, loc_sigma);
  }
  if (config_.localisation_yaw_noise_deg > 0.0) {
    yaw_offset = gaussian(rng_, config_.localisation_yaw_noise_deg * kDegToRad);
  }
  truth_ = ScanTruth{};
  truth_.nominal = nominal;
  truth_.true_position = nominal_position + offset;
  truth_.true_yaw_rad = nominal_yaw + yaw_offset;

  const double range_sigma = config_.sensor_noise_ratio * config_.voxel_size_m;
  const double miss_range = static_cast<double>(hal::kMissRangeFactor) * config_.max_range_m;
  hal::Scan out;
  out.origin = nominal.position;
  out.yaw_rad = nominal.yaw_rad;
  out.max_range_m = static_cast<float>(config_.max_range_m);
  out.stamp_us = clock_ != nullptr ? clock_->now_us() : 0;
  Status status = Status::kOk;
  boxes_within_range(world_, truth_.true_position, config_.max_range_m, &candidates_);
  const double ct = std::cos(truth_.true_yaw_rad), st = std::sin(truth_.true_yaw_rad);
  const double cn = std::cos(nominal_yaw), sn = std::sin(nominal_yaw);
  for (const Eigen::Vector3d& ray : rays_) {
    if (out.count == capacity) {
      status = Status::kCapacity;
      break;
    }
    const Eigen::Vector3d true_dir(ct * ray.x() - st * ray.y(), st * ray.x() + ct * ray.y(),
                                   ray.z());
    const RayHit hit = cast_ray(world_, candidates_.data(), candidates_.size(),
                                truth_.true_position, true_dir, config_.max_range_m);
    double range = miss_range;
    if (hit.hit) {
      range = hit.t + gaussian(rng_, range_sigma);
      if (range < 1e-3) range = 1e-3;  // noise cannot put a point behind the camera
      ++truth_.hits;
    } else {
      ++out.misses;
    }
    const Eigen::Vector3d p =
        nominal_position +
        range * Eigen::Vector3d(cn * ray.x() - sn * ray.y(), sn * ray.x() + cn * ray.y(), ray.z());
    points[out.count++] =
        hal::Vec3f{static_cast<float>(p.x()), static_cast<float>(p.y()), static_cast<float>(p.z())};
  }
  *scan = out;
  return status;
}

}  // namespace revisit::sim
