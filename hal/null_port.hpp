#pragma once
// A do-nothing port implementing every HAL interface: for bring-up, for linking the core on a
// new target, and for tests that need a HAL but not its behaviour. Every object is plain data
// (no heap), so the whole port can be a static.
#include <cstddef>
#include <cstdint>

#include "hal/clock.hpp"
#include "hal/depth_sensor.hpp"
#include "hal/log.hpp"
#include "hal/motion.hpp"
#include "hal/pose_source.hpp"
#include "hal/storage.hpp"

namespace revisit::hal {

// Sees nothing: every scan is empty.
class NullDepthSensor final : public DepthSensor {
 public:
  DepthSensorInfo info() const override { return DepthSensorInfo{}; }
  Status capture(Vec3f*, std::size_t, Scan* scan) override {
    if (scan == nullptr) return Status::kInvalidArgument;
    *scan = Scan{};
    return Status::kOk;
  }
};

// Always at the configured pose.
class NullPoseSource final : public PoseSource {
 public:
  explicit NullPoseSource(const Pose& pose = Pose{}) : pose_(pose) {}
  Status pose(Pose* out, std::uint64_t* stamp_us) const override {
    if (out == nullptr) return Status::kInvalidArgument;
    *out = pose_;
    if (stamp_us != nullptr) *stamp_us = 0;
    return Status::kOk;
  }

 private:
  Pose pose_;
};

// Teleports: every command is reached at once.
class NullMotion final : public Motion {
 public:
  Status command(const Pose& target) override {
    const float v[4] = {target.position.x, target.position.y, target.position.z, target.yaw_rad};
    for (float x : v) {
      if (!(x - x == 0.0f)) return Status::kInvalidArgument;  // NaN or inf
    }
    pose_ = target;
    has_target_ = true;
    return Status::kOk;
  }
  void stop() override { has_target_ = false; }
  MotionProgress progress() const override {
    MotionProgress p;
    p.pose = pose_;
    p.target = pose_;
    p.has_target = has_target_;
    p.reached = true;
    return p;
  }

 private:
  Pose pose_;
  bool has_target_ = false;
};

// Advances by a fixed tick every time it is read, so loops waiting on time still end.
class NullClock final : public Clock {
 public:
  explicit NullClock(std::uint64_t tick_us = 1000) : tick_us_(tick_us) {}
  std::uint64_t now_us() const override { return now_us_ += tick_us_; }

 private:
  std::uint64_t tick_us_;
  mutable std::uint64_t now_us_ = 0;
};

// Accepts and discards every write; nothing is ever found.
class NullStorage final : public Storage {
 public:
  Status begin_write(const char* name, ByteSink** sink) override {
    if (!is_valid_blob_name(name) || sink == nullptr) return Status::kInvalidArgument;
    if (writing_) return Status::kWrongState;
    writing_ = true;
    *sink = &sink_;
    return Status::kOk;
  }
  Status commit_write() override {
    if (!writing_) return Status::kWrongState;
    writing_ = false;
    return Status::kOk;
  }
  void abort_write() override { writing_ = false; }
  Status open_read(const char* name, ByteSource** source) override {
    if (!is_valid_blob_name(name) || source == nullptr) return Status::kInvalidArgument;
    return Status::kNotFound;
  }
  void close_read() override {}

 private:
  class DiscardSink final : public ByteSink {
   public:
    Status write(const void*, std::size_t) override { return Status::kOk; }
    Status sync() override { return Status::kOk; }
  };
  DiscardSink sink_;
  bool writing_ = false;
};

// Drops every message.
class NullLog final : public Log {
 public:
  void write(LogLevel, const char*) override {}
};

// The whole port in one object.
struct NullPort {
  NullDepthSensor sensor;
  NullPoseSource pose_source;
  NullMotion motion;
  NullClock clock;
  NullStorage storage;
  NullLog log;
};

}  // namespace revisit::hal
