// End to end: a few short simulated sessions (world, depth camera, drone, map, planner, session
// controller, metrics) fly without collision and always come home.
#include <gtest/gtest.h>

#include "ports/linux/explore/experiments_report.hpp"
#include "ports/linux/explore/mission.hpp"
#include "ports/linux/sim/builtin_worlds.hpp"

namespace revisit::explore_port {
namespace {

MissionConfig light(const std::string& world, int sessions) {
  MissionConfig c = default_mission_config();
  c.world = world;
  c.sessions = sessions;
  c.explorer.nodes_per_replan = 120;
  c.explorer.max_iterations_per_replan = 1200;
  c.session.budget_s = 10.0f;
  c.map.block_capacity = 4096;
  return c;
}

// Runs c in its world and checks that it flew every session without collision and came home.
void run_safely(MissionConfig c, MissionResult* r) {
  sim::WorldParseResult w = sim::load_world(c.world);
  ASSERT_TRUE(w.ok);
  std::string error;
  ASSERT_TRUE(run_mission(c, w.world, r, nullptr, &error)) << error;
  ASSERT_EQ(r->records.size(), static_cast<std::size_t>(c.sessions));
  EXPECT_EQ(r->collisions, 0u);
  EXPECT_EQ(r->return_home_rate, 1.0);
}

TEST(Mission, ShortMissionHasNoCollisionAndAlwaysReturnsHome) {
  MissionConfig c = light("four-rooms-dynamic", 3);
  MissionResult r;
  run_safely(c, &r);
  for (const SessionRecord& s : r.records) {
    EXPECT_TRUE(s.returned_home) << "session " << s.session;
    EXPECT_GT(s.distance_m, 1.0) << "session " << s.session;
    EXPECT_GT(s.observed_voxels, 0u);
  }
  EXPECT_EQ(r.regions.size(), 5u);
  EXPECT_EQ(r.dynamic_region, "west");
  EXPECT_FALSE(r.replan_ms.empty());
}

TEST(Mission, GatedGainMissionHasNoCollisionAndAlwaysReturnsHome) {
  MissionConfig c = light("four-rooms-dynamic", 3);
  use_gated_dynamic_gain(&c.explorer.gain);
  EXPECT_TRUE(c.explorer.gain.dynamic_on);
  EXPECT_EQ(c.explorer.gain.dynamic_min_changes, 1u);
  EXPECT_TRUE(c.explorer.gain.dynamic_once_per_block);
  MissionResult r;
  run_safely(c, &r);
}

TEST(Mission, RevisitMissionHasNoCollisionAndAlwaysReturnsHome) {
  // Enough sessions for the boxes to be seen changing, so that views on the way home are flown.
  MissionConfig c = light("four-rooms-dynamic", 12);
  use_revisits(&c.explorer);
  EXPECT_TRUE(c.explorer.revisit.enabled);
  EXPECT_TRUE(c.explorer.revisit.on_way_home);
  MissionResult r;
  run_safely(c, &r);
  int revisits = 0;
  for (const SessionRecord& s : r.records) {
    EXPECT_TRUE(s.returned_home) << s.session;
    revisits += s.revisit_planned ? 1 : 0;
  }
  EXPECT_GT(revisits, 0);
}

TEST(ExperimentsReport, ARunsSessionTimeAndDistanceAreTheMeansOverItsSessions) {
  MissionResult r;
  r.records.resize(2);
  r.records[0].duration_s = 40.0;
  r.records[0].distance_m = 9.0;
  r.records[1].duration_s = 60.0;
  r.records[1].distance_m = 14.0;
  const RunNumbers n = numbers_of(r);
  EXPECT_DOUBLE_EQ(n.session_s, 50.0);
  EXPECT_DOUBLE_EQ(n.session_m, 11.5);
}

TEST(Mission, SameSeedSameMission) {
  MissionConfig c = light("empty-room", 1);
  sim::WorldParseResult w = sim::load_world(c.world);
  ASSERT_TRUE(w.ok);
  MissionResult a, b;
  std::string error;
  MissionConfig c2 = c;
  ASSERT_TRUE(run_mission(c, w.world, &a, nullptr, &error)) << error;
  ASSERT_TRUE(run_mission(c2, w.world, &b, nullptr, &error)) << error;
  EXPECT_EQ(a.records[0].distance_m, b.records[0].distance_m);
  EXPECT_EQ(a.records[0].known_voxels, b.records[0].known_voxels);
}

// What run_mission says when the parameters do not fit the world; nothing is flown.
std::string world_mismatch(MissionConfig c) {
  sim::WorldParseResult w = sim::load_world(c.world);
  EXPECT_TRUE(w.ok);
  MissionResult r;
  std::string error;
  EXPECT_FALSE(run_mission(c, w.world, &r, nullptr, &error));
  EXPECT_TRUE(r.records.empty());
  return error;
}

TEST(Mission, AHeatMapSliceOutsideTheWorldIsRejected) {
  MissionConfig c = light("four-rooms", 1);
  c.slice_z_m = 5.0;
  EXPECT_EQ(world_mismatch(c),
            "metrics.slice_z_m = 5 is outside the box of world four-rooms (x -9.35..9.45, "
            "y -9.35..9.45, z -0.15..2.75)");
}

TEST(Mission, AMarginThatLeavesNoPlanningSpaceIsRejected) {
  MissionConfig c = light("four-rooms", 1);
  c.plan_margin_m = 9.5f;
  EXPECT_EQ(world_mismatch(c).rfind("planner.margin_m = 9.5 leaves no planning space", 0), 0u);
}

TEST(Mission, PlanningHeightsOutsideTheWorldAreRejected) {
  MissionConfig c = light("four-rooms", 1);
  c.plan_z_max_m = 3.0f;
  EXPECT_EQ(world_mismatch(c).rfind("planner.z_min_m..planner.z_max_m (0.9..3) is not inside", 0),
            0u);
}

TEST(Mission, AHomeOutsideThePlanningHeightsIsRejected) {
  MissionConfig c = light("four-rooms", 1);
  c.plan_z_min_m = 1.2f;  // home is at z = 1
  EXPECT_EQ(world_mismatch(c).rfind("home (0, 0, 1) of world four-rooms is outside", 0), 0u);
}

TEST(Mission, AnOutOfRangeParameterSetInCodeIsRejected) {
  MissionConfig c = light("four-rooms", 1);
  c.sim_step_s = 0.0;  // would never advance the simulated clock
  EXPECT_EQ(world_mismatch(c), "sim.step_s = 0 is outside [0.001, 1]");
}

}  // namespace
}  // namespace revisit::explore_port
