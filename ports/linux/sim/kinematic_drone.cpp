#include "ports/linux/sim/kinematic_drone.hpp"

#include <algorithm>
#include <cmath>

namespace revisit::sim {
namespace {
constexpr double kPi = 3.14159265358979323846;

hal::Pose to_pose(const Eigen::Vector3d& p, double yaw) {
  return hal::Pose{
      {static_cast<float>(p.x()), static_cast<float>(p.y()), static_cast<float>(p.z())},
      static_cast<float>(wrap_angle(yaw))};
}
}  // namespace

double wrap_angle(double a) {
  double r = std::fmod(a, 2.0 * kPi);
  if (r <= -kPi) r += 2.0 * kPi;
  if (r > kPi) r -= 2.0 * kPi;
  return r;
}

KinematicDrone::KinematicDrone(const World& world, const DroneConfig& config,
                               const hal::Pose& start, SimClock* clock)
    : world_(world),
      config_(config),
      clock_(clock),
      position_(start.position.x, start.position.y, start.position.z),
      yaw_(wrap_angle(start.yaw_rad)),
      target_position_(position_),
      target_yaw_(yaw_) {
  check_collision(position_);
}

Status KinematicDrone::command(const hal::Pose& target) {
  const Eigen::Vector3d p(target.position.x, target.position.y, target.position.z);
  if (!p.allFinite() || !std::isfinite(target.yaw_rad)) return Status::kInvalidArgument;
  target_position_ = p;
  target_yaw_ = wrap_angle(target.yaw_rad);
  has_target_ = true;
  return Status::kOk;
}

void KinematicDrone::stop() {
  target_position_ = position_;
  target_yaw_ = yaw_;
  has_target_ = false;
}

hal::MotionProgress KinematicDrone::progress() const {
  hal::MotionProgress p;
  p.pose = to_pose(position_, yaw_);
  p.target = to_pose(target_position_, target_yaw_);
  const double distance = (target_position_ - position_).norm();
  const double yaw_error = std::fabs(wrap_angle(target_yaw_ - yaw_));
  p.distance_m = static_cast<float>(distance);
  p.yaw_error_rad = static_cast<float>(yaw_error);
  p.has_target = has_target_;
  p.reached = distance <= config_.position_tolerance_m && yaw_error <= config_.yaw_tolerance_rad;
  return p;
}

Status KinematicDrone::pose(hal::Pose* out, std::uint64_t* stamp_us) const {
  if (out == nullptr) return Status::kInvalidArgument;
  *out = to_pose(position_, yaw_);
  if (stamp_us != nullptr) *stamp_us = clock_ != nullptr ? clock_->now_us() : 0;
  return Status::kOk;
}

bool KinematicDrone::overlaps_world(const Eigen::Vector3d& p, int* box) const {
  const double r2 = config_.body_radius_m * config_.body_radius_m;
  for (std::size_t i = 0; i < world_.boxes.size(); ++i) {
    if (!world_.is_present(i)) continue;
    if (squared_distance_to_box(p, world_.boxes[i].min, world_.boxes[i].max) < r2) {
      *box = static_cast<int>(i);
      return true;
    }
  }
  return false;
}

void KinematicDrone::check_collision(const Eigen::Vector3d& p) {
  int box = -1;
  const bool now = overlaps_world(p, &box);
  if (now && !in_collision_) {
    ++stats_.collisions;
    stats_.last_collision_box = box;
    stats_.last_collision_position = p;
  }
  in_collision_ = now;
}

void KinematicDrone::step(double dt_s) {
  if (!(dt_s > 0.0)) return;
  const Eigen::Vector3d to_target = target_position_ - position_;
  const double distance = to_target.norm();
  const double move = std::min(distance, config_.max_speed_mps * dt_s);
  const double yaw_error = wrap_angle(target_yaw_ - yaw_);
  const double turn = std::min(std::fabs(yaw_error), config_.max_yaw_rate_rps * dt_s);

  const Eigen::Vector3d start = position_;
  const Eigen::Vector3d delta =
      distance > 0.0 ? Eigen::Vector3d(to_target * (move / distance)) : Eigen::Vector3d::Zero();
  const double max_substep = std::max(1e-3, 0.25 * config_.body_radius_m);
  const int substeps = std::max(1, static_cast<int>(std::ceil(move / max_substep)));
  bool collided_in_step = false;
  for (int i = 1; i <= substeps; ++i) {
    check_collision(start + delta * (static_cast<double>(i) / substeps));
    collided_in_step = collided_in_step || in_collision_;
  }
  position_ = move == distance ? target_position_ : Eigen::Vector3d(start + delta);
  yaw_ = wrap_angle(yaw_ + std::copysign(turn, yaw_error));

  stats_.time_s += dt_s;
  stats_.distance_m += move;
  stats_.max_speed_seen_mps = std::max(stats_.max_speed_seen_mps, move / dt_s);
  stats_.max_yaw_rate_seen_rps = std::max(stats_.max_yaw_rate_seen_rps, turn / dt_s);
  ++stats_.steps;
  if (collided_in_step) ++stats_.steps_in_collision;
  if (clock_ != nullptr) clock_->advance(dt_s);
}

bool KinematicDrone::fly_until_reached(double dt_s, double timeout_s) {
  double t = 0.0;
  while (!progress().reached) {
    if (t >= timeout_s || !(dt_s > 0.0)) return false;
    step(dt_s);
    t += dt_s;
  }
  return true;
}

void KinematicDrone::teleport(const hal::Pose& pose) {
  position_ = Eigen::Vector3d(pose.position.x, pose.position.y, pose.position.z);
  yaw_ = wrap_angle(pose.yaw_rad);
  target_position_ = position_;
  target_yaw_ = yaw_;
  has_target_ = false;
  in_collision_ = false;
  check_collision(position_);
}

}  // namespace revisit::sim
