#include <gtest/gtest.h>

#include <cmath>

#include "hal/null_port.hpp"
#include "tests/support/alloc_counter.hpp"

namespace revisit::hal {
namespace {

TEST(NullPort, EveryInterfaceIsImplementedWithoutAllocating) {
  test::AllocationScope scope;
  NullPort port;
  DepthSensor& sensor = port.sensor;
  PoseSource& pose_source = port.pose_source;
  Motion& motion = port.motion;
  Clock& clock = port.clock;
  Storage& storage = port.storage;
  Log& log = port.log;

  Vec3f points[4];
  Scan scan;
  EXPECT_EQ(sensor.capture(points, 4, &scan), Status::kOk);
  EXPECT_EQ(scan.count, 0u);
  EXPECT_EQ(sensor.info().max_points(), 0u);

  Pose pose;
  EXPECT_EQ(pose_source.pose(&pose, nullptr), Status::kOk);

  EXPECT_EQ(motion.command(Pose{{1.0f, 2.0f, 3.0f}, 0.5f}), Status::kOk);
  EXPECT_TRUE(motion.progress().reached);
  EXPECT_FLOAT_EQ(motion.progress().pose.position.y, 2.0f);

  const std::uint64_t t0 = clock.now_us();
  EXPECT_GT(clock.now_us(), t0);

  ByteSink* sink = nullptr;
  ASSERT_EQ(storage.begin_write("map", &sink), Status::kOk);
  EXPECT_EQ(sink->write("abc", 3), Status::kOk);
  EXPECT_EQ(storage.commit_write(), Status::kOk);
  ByteSource* source = nullptr;
  EXPECT_EQ(storage.open_read("map", &source), Status::kNotFound);

  log.write(LogLevel::kInfo, "hello");
  EXPECT_EQ(scope.count(), 0u);
}

TEST(NullMotion, RejectsNonFiniteTargets) {
  NullMotion motion;
  EXPECT_EQ(motion.command(Pose{{NAN, 0.0f, 0.0f}, 0.0f}), Status::kInvalidArgument);
  EXPECT_EQ(motion.command(Pose{{0.0f, 0.0f, 0.0f}, INFINITY}), Status::kInvalidArgument);
  EXPECT_FALSE(motion.progress().has_target);
}

TEST(NullStorage, SecondWriterIsRefused) {
  NullStorage storage;
  ByteSink* sink = nullptr;
  ASSERT_EQ(storage.begin_write("a", &sink), Status::kOk);
  EXPECT_EQ(storage.begin_write("b", &sink), Status::kWrongState);
  storage.abort_write();
  EXPECT_EQ(storage.begin_write("b", &sink), Status::kOk);
}

}  // namespace
}  // namespace revisit::hal
