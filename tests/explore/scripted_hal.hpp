#pragma once
// A scripted HAL for session-controller tests: a clock the test advances, a motion that either
// teleports to every command or never moves, a sensor that sees nothing, and stub edge checkers.
#include <cmath>
#include <cstdint>

#include "core/plan/edge_checker.hpp"
#include "hal/clock.hpp"
#include "hal/depth_sensor.hpp"
#include "hal/motion.hpp"
#include "hal/pose_source.hpp"

namespace revisit::test {

class ManualClock final : public hal::Clock {
 public:
  std::uint64_t now_us() const override { return now_us_; }
  void advance_s(double s) { now_us_ += static_cast<std::uint64_t>(s * 1e6); }

 private:
  std::uint64_t now_us_ = 1000;
};

// Teleports (reached at once) unless stuck, then it stays where it is and never arrives.
class ScriptedMotion final : public hal::Motion, public hal::PoseSource {
 public:
  explicit ScriptedMotion(const hal::Pose& start) : pose_(start) { visit(start); }
  Status command(const hal::Pose& target) override {
    target_ = target;
    has_target_ = true;
    ++commands;
    if (!stuck) {
      pose_ = target;  // a straight flight from the last position
      visit(target);
    }
    return Status::kOk;
  }
  void stop() override { target_ = pose_; }
  hal::MotionProgress progress() const override {
    hal::MotionProgress p;
    p.pose = pose_;
    p.target = target_;
    p.has_target = has_target_;
    const float dx = pose_.position.x - target_.position.x;
    const float dy = pose_.position.y - target_.position.y;
    const float dz = pose_.position.z - target_.position.z;
    p.distance_m = std::sqrt(dx * dx + dy * dy + dz * dz);
    p.reached = p.distance_m < 1e-4f && std::fabs(pose_.yaw_rad - target_.yaw_rad) < 1e-4f;
    return p;
  }
  Status pose(hal::Pose* out, std::uint64_t* stamp_us) const override {
    *out = pose_;
    if (stamp_us != nullptr) *stamp_us = 0;
    return Status::kOk;
  }
  void place(const hal::Pose& p) {
    pose_ = p;
    visit(p);
  }

  bool stuck = false;
  int commands = 0;
  // Where it has been, in order (fixed capacity: no allocation while a session runs); the legs
  // flown are the straight lines between consecutive entries.
  static constexpr int kMaxVisits = 4096;
  hal::Vec3f visited[kMaxVisits];
  int visits = 0;

 private:
  void visit(const hal::Pose& p) {
    if (visits > 0 && visited[visits - 1].x == p.position.x &&
        visited[visits - 1].y == p.position.y && visited[visits - 1].z == p.position.z) {
      return;
    }
    if (visits < kMaxVisits) visited[visits++] = p.position;
  }
  hal::Pose pose_;
  hal::Pose target_;
  bool has_target_ = false;
};

class BlindSensor final : public hal::DepthSensor {
 public:
  explicit BlindSensor(const hal::PoseSource* pose) : pose_(pose) {}
  hal::DepthSensorInfo info() const override {
    hal::DepthSensorInfo i;
    i.hfov_rad = 2.0f;
    i.vfov_rad = 1.0f;
    i.max_range_m = 7.0f;
    i.width_px = 4;
    i.height_px = 2;
    return i;
  }
  Status capture(hal::Vec3f*, std::size_t, hal::Scan* scan) override {
    hal::Pose p;
    pose_->pose(&p, nullptr);
    *scan = hal::Scan{};
    scan->origin = p.position;
    scan->max_range_m = 7.0f;
    ++captures;
    return Status::kOk;
  }
  int captures = 0;

 private:
  const hal::PoseSource* pose_;
};

// Every edge free, or every edge blocked once `block_all` is set.
class SwitchChecker final : public plan::EdgeChecker {
 public:
  bool edge_free(const plan::Vec3f& a, const plan::Vec3f& b) override {
    return !block_all && plan::distance(a, b) <= max_edge_m;
  }
  bool block_all = false;
  float max_edge_m = 1.0e9f;  // longer edges are blocked (forces paths of several legs)
};

}  // namespace revisit::test
