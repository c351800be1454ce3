#pragma once
#include <Eigen/Core>
#include <cstdint>

#include "hal/motion.hpp"
#include "hal/pose_source.hpp"
#include "ports/linux/sim/sim_clock.hpp"
#include "ports/linux/sim/world.hpp"

namespace revisit::sim {

struct DroneConfig {
  double max_speed_mps = 1.0;
  double max_yaw_rate_rps = 1.0;
  double body_radius_m = 0.25;  // collision sphere around the position
  double position_tolerance_m = 0.05;
  double yaw_tolerance_rad = 0.02;
};

// Collisions and motion measured so far. A collision is an entry of the body sphere into a
// present box (counted once per entry); steps spent overlapping are counted separately.
struct DroneStats {
  double time_s = 0.0;
  double distance_m = 0.0;
  double max_speed_seen_mps = 0.0;
  double max_yaw_rate_seen_rps = 0.0;
  std::uint64_t steps = 0;
  std::uint32_t collisions = 0;
  std::uint64_t steps_in_collision = 0;
  int last_collision_box = -1;  // index into World::boxes
  Eigen::Vector3d last_collision_position = Eigen::Vector3d::Zero();
};

// A kinematic drone: flies straight toward the commanded position at up to max speed while
// turning toward the commanded yaw (shortest way) at up to max yaw rate; no dynamics, perfect
// tracking, so PoseSource reports the true pose. Every step checks the body sphere against the
// true world (present boxes) at sub-steps no longer than a quarter of the radius, so a thin wall
// cannot be tunnelled through. It keeps flying through obstacles: collisions are counted and
// reported, never prevented or hidden.
class KinematicDrone final : public hal::Motion, public hal::PoseSource {
 public:
  // clock (optional) is advanced by every step().
  KinematicDrone(const World& world, const DroneConfig& config, const hal::Pose& start,
                 SimClock* clock = nullptr);

  // hal::Motion
  Status command(const hal::Pose& target) override;
  void stop() override;
  hal::MotionProgress progress() const override;
  // hal::PoseSource
  Status pose(hal::Pose* out, std::uint64_t* stamp_us) const override;

  // Advances the simulation by dt_s > 0.
  void step(double dt_s);
  // Steps by dt_s until the target is reached or timeout_s passes; true if reached.
  bool fly_until_reached(double dt_s, double timeout_s);
  // Places the drone without flying (and without collision bookkeeping of the jump).
  void teleport(const hal::Pose& pose);

  bool in_collision() const { return in_collision_; }
  const Eigen::Vector3d& position() const { return position_; }
  double yaw_rad() const { return yaw_; }
  const DroneStats& stats() const { return stats_; }
  const DroneConfig& config() const { return config_; }

 private:
  bool overlaps_world(const Eigen::Vector3d& p, int* box) const;
  void check_collision(const Eigen::Vector3d& p);

  const World& world_;
  DroneConfig config_;
  SimClock* clock_;
  Eigen::Vector3d position_;
  double yaw_;
  Eigen::Vector3d target_position_;
  double target_yaw_;
  bool has_target_ = false;
  bool in_collision_ = false;
  DroneStats stats_;
};

// An angle wrapped into (-pi, pi].
double wrap_angle(double a);

}  // namespace revisit::sim
