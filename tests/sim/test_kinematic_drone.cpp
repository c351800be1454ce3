#include <gtest/gtest.h>

#include <cmath>

#include "ports/linux/sim/builtin_worlds.hpp"
#include "ports/linux/sim/kinematic_drone.hpp"

namespace revisit::sim {
namespace {

constexpr double kPi = 3.14159265358979323846;

World wall_world() {
  WorldParseResult r = parse_world("box thin 2 -5 -5 2.02 5 5\nhome 0 0 0\n", "w.world");
  EXPECT_TRUE(r.ok);
  return r.world;
}

TEST(KinematicDrone, NeverExceedsMaxSpeedOrYawRate) {
  World empty;
  DroneConfig c;
  c.max_speed_mps = 1.5;
  c.max_yaw_rate_rps = 0.8;
  KinematicDrone drone(empty, c, hal::Pose{});
  Rng rng(1);
  for (int leg = 0; leg < 50; ++leg) {
    drone.command(hal::Pose{{rng.uniform(-10, 10), rng.uniform(-10, 10), rng.uniform(0, 3)},
                            rng.uniform(-3.1f, 3.1f)});
    for (int i = 0; i < 40; ++i) {
      const double dt = 0.01 + 0.3 * rng.uniform01();
      const Eigen::Vector3d before = drone.position();
      const double yaw_before = drone.yaw_rad();
      drone.step(dt);
      EXPECT_LE((drone.position() - before).norm(), c.max_speed_mps * dt + 1e-9);
      EXPECT_LE(std::fabs(wrap_angle(drone.yaw_rad() - yaw_before)),
                c.max_yaw_rate_rps * dt + 1e-9);
    }
  }
  EXPECT_LE(drone.stats().max_speed_seen_mps, c.max_speed_mps + 1e-9);
  EXPECT_LE(drone.stats().max_yaw_rate_seen_rps, c.max_yaw_rate_rps + 1e-9);
  EXPECT_GT(drone.stats().max_speed_seen_mps, 0.99 * c.max_speed_mps);  // limits were reached
}

TEST(KinematicDrone, ReachesTheTargetInTheMinimumTime) {
  World empty;
  SimClock clock;
  KinematicDrone drone(empty, DroneConfig{}, hal::Pose{}, &clock);
  ASSERT_EQ(drone.command(hal::Pose{{3, 4, 0}, 0}), Status::kOk);
  EXPECT_FALSE(drone.progress().reached);
  EXPECT_TRUE(drone.fly_until_reached(0.05, 100));
  EXPECT_TRUE(drone.progress().reached);
  // 5 m at 1 m/s, stopping as soon as within the position tolerance
  const double tolerance = DroneConfig{}.position_tolerance_m;
  EXPECT_NEAR(clock.now_s(), 5.0 - tolerance, 0.051);
  EXPECT_NEAR(drone.stats().distance_m, 5.0, tolerance + 1e-9);
  hal::Pose p;
  std::uint64_t stamp = 0;
  ASSERT_EQ(drone.pose(&p, &stamp), Status::kOk);
  EXPECT_NEAR(p.position.x, 3.0f, tolerance);
  EXPECT_EQ(stamp, clock.now_us());
}

TEST(KinematicDrone, TurnsTheShortWayAcrossPi) {
  World empty;
  KinematicDrone drone(empty, DroneConfig{},
                       hal::Pose{{0, 0, 0}, static_cast<float>(170 * kPi / 180)});
  drone.command(hal::Pose{{0, 0, 0}, static_cast<float>(-170 * kPi / 180)});
  EXPECT_TRUE(drone.fly_until_reached(0.01, 10));
  EXPECT_NEAR(drone.stats().time_s, 20 * kPi / 180, 0.02);  // 20 degrees at 1 rad/s
}

TEST(KinematicDrone, TimesOutWhenTheTargetIsTooFar) {
  World empty;
  KinematicDrone drone(empty, DroneConfig{}, hal::Pose{});
  drone.command(hal::Pose{{100, 0, 0}, 0});
  EXPECT_FALSE(drone.fly_until_reached(0.1, 5));
  EXPECT_NEAR(drone.position().x(), 5.0, 0.11);
}

TEST(KinematicDrone, RejectsNonFiniteTargetsAndKeepsTheOldOne) {
  World empty;
  KinematicDrone drone(empty, DroneConfig{}, hal::Pose{});
  drone.command(hal::Pose{{1, 0, 0}, 0});
  EXPECT_EQ(drone.command(hal::Pose{{NAN, 0, 0}, 0}), Status::kInvalidArgument);
  EXPECT_FLOAT_EQ(drone.progress().target.position.x, 1.0f);
}

TEST(KinematicDrone, FlyingThroughAWallIsCountedOnce) {
  const World w = wall_world();
  KinematicDrone drone(w, DroneConfig{}, hal::Pose{});
  EXPECT_EQ(drone.stats().collisions, 0u);
  drone.command(hal::Pose{{4, 0, 0}, 0});
  EXPECT_TRUE(drone.fly_until_reached(0.05, 10));
  EXPECT_EQ(drone.stats().collisions, 1u);
  EXPECT_GT(drone.stats().steps_in_collision, 0u);
  EXPECT_EQ(drone.stats().last_collision_box, 0);
  EXPECT_NEAR(drone.stats().last_collision_position.x(), 2.0 - 0.25, 0.07);
  EXPECT_FALSE(drone.in_collision());
}

TEST(KinematicDrone, LargeStepsCannotTunnelThroughAThinWall) {
  const World w = wall_world();
  DroneConfig c;
  c.max_speed_mps = 10.0;
  KinematicDrone drone(w, c, hal::Pose{});
  drone.command(hal::Pose{{4, 0, 0}, 0});
  drone.step(1.0);  // one step from x = 0 to 4 across a 2 cm wall
  EXPECT_EQ(drone.position().x(), 4.0);
  EXPECT_EQ(drone.stats().collisions, 1u);
}

TEST(KinematicDrone, GrazingWithinTheBodyRadiusIsACollision) {
  const World w = wall_world();
  KinematicDrone drone(w, DroneConfig{}, hal::Pose{{1.5, 0, 0}, 0});
  drone.command(hal::Pose{{1.7, 0, 0}, 0});  // 0.3 m from the wall: free
  drone.fly_until_reached(0.05, 10);
  EXPECT_EQ(drone.stats().collisions, 0u);
  drone.command(hal::Pose{{1.8, 0, 0}, 0});  // 0.2 m < radius 0.25
  drone.fly_until_reached(0.05, 10);
  EXPECT_EQ(drone.stats().collisions, 1u);
  EXPECT_TRUE(drone.in_collision());
}

TEST(KinematicDrone, AbsentDynamicBoxesDoNotCollide) {
  WorldParseResult r = parse_world("box crate 2 -1 -1 3 1 1 dynamic\nhome 0 0 0\n", "c.world");
  ASSERT_TRUE(r.ok);
  r.world.present[0] = 0;
  KinematicDrone drone(r.world, DroneConfig{}, hal::Pose{});
  drone.command(hal::Pose{{5, 0, 0}, 0});
  drone.fly_until_reached(0.05, 10);
  EXPECT_EQ(drone.stats().collisions, 0u);
  r.world.present[0] = 1;
  drone.command(hal::Pose{{0, 0, 0}, 0});
  drone.fly_until_reached(0.05, 10);
  EXPECT_EQ(drone.stats().collisions, 1u);
}

TEST(KinematicDrone, StartingInsideABoxIsACollision) {
  const World w = wall_world();
  KinematicDrone drone(w, DroneConfig{}, hal::Pose{{2.01f, 0, 0}, 0});
  EXPECT_EQ(drone.stats().collisions, 1u);
}

TEST(KinematicDrone, FreeFlightAroundHomeInTheBuiltinWorldsIsCollisionFree) {
  for (const char* name : {"empty-room", "four-rooms", "apartment"}) {
    WorldParseResult r = load_world(name);
    ASSERT_TRUE(r.ok);
    const hal::Pose home{{0, 0, 1}, 0};
    KinematicDrone drone(r.world, DroneConfig{}, home);
    for (float yaw = 0; yaw < 6.3f; yaw += 0.5f) {
      drone.command(hal::Pose{{0.6f * std::cos(yaw), 0.6f * std::sin(yaw), 1.0f}, yaw});
      drone.fly_until_reached(0.05, 10);
      drone.command(home);
      drone.fly_until_reached(0.05, 10);
    }
    EXPECT_EQ(drone.stats().collisions, 0u) << name;
  }
}

}  // namespace
}  // namespace revisit::sim
