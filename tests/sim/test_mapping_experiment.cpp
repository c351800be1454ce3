#include <gtest/gtest.h>

#include <cmath>

#include "ports/linux/sim/builtin_worlds.hpp"
#include "ports/linux/sim/mapping_experiment.hpp"

namespace revisit::sim {
namespace {

World scene() {
  WorldParseResult r = load_world("mapping-wall");
  EXPECT_TRUE(r.ok);
  return r.world;
}

// A tiny configuration: coarse camera, few sessions and scans.
MappingExperimentConfig tiny() {
  MappingExperimentConfig c;
  c.width_px = 96;
  c.height_px = 36;
  c.sessions = 60;
  c.scans_per_session = 4;
  c.eval_first_session = 41;
  c.eval_last_session = 60;
  c.sensor_noise_ratio = 0.0;
  c.surface_offset_voxels = 0.5;  // noiseless hits well inside the wall's voxels
  return c;
}

TEST(MappingExperiment, NoiselessStaticWallIsLearnedStaticAndItsFrontStaysFree) {
  MappingExperimentConfig c = tiny();
  c.presence = 1.0;
  MappingExperimentResult r;
  std::string error;
  ASSERT_TRUE(run_mapping_experiment(scene(), c, &r, &error)) << error;
  ASSERT_EQ(r.sessions.size(), 60u);
  EXPECT_EQ(r.sessions_with_wall, 60u);
  EXPECT_EQ(r.dropped_updates, 0u);
  const MappingSession& last = r.sessions.back();
  EXPECT_EQ(last.occupied_share[kLayerWall], 1.0);
  EXPECT_EQ(last.occupied_share[kLayer1F], 0.0);
  // 59 occupied -> occupied transitions after the first session: p_of = 1 / (59 + 2).
  EXPECT_NEAR(last.p_of[kLayerWall], 1.0 / 61.0, 1e-6);
  EXPECT_NEAR(last.p_fo[kLayer1F], 1.0 / 61.0, 1e-6);
  EXPECT_NEAR(last.p_of[kLayer1F], 0.5, 1e-6);  // never occupied: the prior
  EXPECT_LT(r.error_p_of[kLayerWall], 0.03);
  EXPECT_LT(r.error_p_fo[kLayer1F], 0.03);
}

TEST(MappingExperiment, NoiselessDynamicWallConvergesToItsPresence) {
  MappingExperimentConfig c = tiny();
  c.presence = 0.5;
  c.params = map::OccupancyParams::fast_preset();
  MappingExperimentResult r;
  std::string error;
  ASSERT_TRUE(run_mapping_experiment(scene(), c, &r, &error)) << error;
  EXPECT_NEAR(r.sessions_with_wall / 60.0, 0.5, 4 * std::sqrt(0.25 / 60));
  // Each session's end state equals the wall's presence, so the counters see the true chain.
  for (const MappingSession& s : r.sessions) {
    EXPECT_EQ(s.occupied_share[kLayerWall], s.wall_present ? 1.0 : 0.0);
  }
  EXPECT_NEAR(r.sessions.back().p_fo[kLayerWall], 0.5, 0.2);
  EXPECT_NEAR(r.sessions.back().p_of[kLayerWall], 0.5, 0.2);
}

TEST(MappingExperiment, ErrorIsTheMeanAbsoluteErrorOverTheEvaluatedSessions) {
  MappingExperimentConfig c = tiny();
  c.sensor_noise_ratio = 0.5;
  c.surface_offset_voxels = 0.0;
  MappingExperimentResult r;
  std::string error;
  ASSERT_TRUE(run_mapping_experiment(scene(), c, &r, &error)) << error;
  ASSERT_EQ(r.evaluated_sessions, 20u);
  for (int l = 0; l < kLayerCount; ++l) {
    double fo = 0, of = 0;
    for (std::uint32_t s = 41; s <= 60; ++s) {
      fo += std::fabs(r.sessions[s - 1].p_fo[l] - r.truth_p_fo[l]);
      of += std::fabs(r.sessions[s - 1].p_of[l] - r.truth_p_of[l]);
    }
    EXPECT_NEAR(r.error_p_fo[l], fo / 20, 1e-12) << mapping_layer_name(l);
    EXPECT_NEAR(r.error_p_of[l], of / 20, 1e-12) << mapping_layer_name(l);
  }
  EXPECT_DOUBLE_EQ(r.truth_p_fo[kLayerWall], 0.5);
  EXPECT_DOUBLE_EQ(r.truth_p_of[kLayerWall], 0.5);
  EXPECT_DOUBLE_EQ(r.truth_p_fo[kLayer1F], 0.0);
  EXPECT_DOUBLE_EQ(r.truth_p_of[kLayer2B], 0.5);
}

TEST(MappingExperiment, SameSeedSameResult) {
  MappingExperimentConfig c = tiny();
  c.sessions = 10;
  c.sensor_noise_ratio = 1.0;
  MappingExperimentResult a, b;
  std::string error;
  ASSERT_TRUE(run_mapping_experiment(scene(), c, &a, &error));
  ASSERT_TRUE(run_mapping_experiment(scene(), c, &b, &error));
  for (std::size_t s = 0; s < a.sessions.size(); ++s) {
    EXPECT_EQ(a.sessions[s].p_fo, b.sessions[s].p_fo);
    EXPECT_EQ(a.sessions[s].p_of, b.sessions[s].p_of);
  }
}

TEST(MappingExperiment, SceneWithoutAWallIsRejected) {
  World w;
  MappingExperimentResult r;
  std::string error;
  EXPECT_FALSE(run_mapping_experiment(w, tiny(), &r, &error));
  EXPECT_NE(error.find("no box named 'wall'"), std::string::npos);
}

TEST(MappingExperiment, ProgressIsReportedEverySession) {
  MappingExperimentConfig c = tiny();
  c.sessions = 5;
  MappingExperimentResult r;
  std::string error;
  std::vector<std::uint32_t> calls;
  ASSERT_TRUE(run_mapping_experiment(scene(), c, &r, &error,
                                     [&](std::uint32_t done) { calls.push_back(done); }));
  EXPECT_EQ(calls, (std::vector<std::uint32_t>{1, 2, 3, 4, 5}));
}

}  // namespace
}  // namespace revisit::sim
