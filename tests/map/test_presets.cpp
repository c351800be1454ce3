// The occupancy model: both thesis presets on scripted hit/miss sequences, custom values,
// validation, and the state thresholds.
#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>
#include <string>

#include "tests/map/map_test_util.hpp"

namespace revisit::map {
namespace {

constexpr VoxelKey kTarget{4, -3, 2};
// The stored grid (1/1024) in log-odds; rounding to it is off by at most half of it.
constexpr float kQuantum = static_cast<float>(kLogOddsStep) / kLogOddsScale;

float logit(float p) { return std::log(p / (1.0f - p)); }

// Plays a script of 'h' (hit) and 'm' (miss) on kTarget and checks every step against the
// clamped running sum of the fixed-point steps.
void play(const OccupancyParams& params, const std::string& script) {
  test::OwnedMap om(test::small_config(0.1f, params));
  ASSERT_EQ(om.init_status, Status::kOk);
  DynamicMap& m = om.map;
  const FixedLogOdds f = m.fixed_log_odds();
  std::int32_t expect = 0;
  for (char c : script) {
    ASSERT_EQ(c == 'h' ? test::observe_hit(m, kTarget) : test::observe_miss(m, kTarget),
              Status::kOk);
    expect = std::clamp(expect + (c == 'h' ? f.hit : f.miss), f.min, f.max);
    ASSERT_EQ(log_odds(*m.find_voxel(kTarget)), expect) << script;
    EXPECT_EQ(m.state(kTarget), expect >= 0 ? VoxelState::kOccupied : VoxelState::kFree);
  }
}

TEST(Presets, FixedPointStepsAreTheLogitsOfTheDefaultPreset) {
  FixedLogOdds f;
  ASSERT_EQ(to_fixed_log_odds(OccupancyParams::default_preset(), f), Status::kOk);
  EXPECT_NEAR(static_cast<float>(f.hit) / kLogOddsScale, logit(0.7f), kQuantum * 0.51f);
  EXPECT_NEAR(static_cast<float>(f.miss) / kLogOddsScale, logit(0.4f), kQuantum * 0.51f);
  EXPECT_NEAR(static_cast<float>(f.min) / kLogOddsScale, logit(0.1192f), kQuantum * 0.51f);
  EXPECT_NEAR(static_cast<float>(f.max) / kLogOddsScale, logit(0.971f), kQuantum * 0.51f);
}

TEST(Presets, FixedPointStepsLieOnTheVoxelGrid) {
  for (const OccupancyParams& p :
       {OccupancyParams::default_preset(), OccupancyParams::fast_preset(),
        OccupancyParams{0.55f, 0.45f, 0.001f, 0.999f}}) {
    FixedLogOdds f;
    ASSERT_EQ(to_fixed_log_odds(p, f), Status::kOk);
    EXPECT_EQ(f.hit % kLogOddsStep, 0);
    EXPECT_EQ(f.miss % kLogOddsStep, 0);
    EXPECT_EQ(f.min % kLogOddsStep, 0);
    EXPECT_EQ(f.max % kLogOddsStep, 0);
  }
}

TEST(Presets, FastPresetHitSpansTheWholeClampRange) {
  FixedLogOdds f;
  ASSERT_EQ(to_fixed_log_odds(OccupancyParams::fast_preset(), f), Status::kOk);
  EXPECT_EQ(f.hit, f.max - f.min);
  EXPECT_NEAR(static_cast<float>(f.miss) / kLogOddsScale, logit(0.3f), kQuantum * 0.51f);
  EXPECT_NEAR(static_cast<float>(f.min) / kLogOddsScale, logit(0.32f), kQuantum * 0.51f);
  EXPECT_NEAR(static_cast<float>(f.max) / kLogOddsScale, logit(0.87f), kQuantum * 0.51f);
}

TEST(Presets, DefaultFirstHitGivesProbabilityOfHit) {
  test::OwnedMap om(test::small_config());
  ASSERT_EQ(test::observe_hit(om.map, kTarget), Status::kOk);
  EXPECT_NEAR(om.map.probability(kTarget), 0.7f, 1e-3f);
  EXPECT_EQ(om.map.state(kTarget), VoxelState::kOccupied);
}

TEST(Presets, DefaultFirstMissGivesProbabilityOfMiss) {
  test::OwnedMap om(test::small_config());
  ASSERT_EQ(test::observe_miss(om.map, kTarget), Status::kOk);
  EXPECT_NEAR(om.map.probability(kTarget), 0.4f, 1e-3f);
  EXPECT_EQ(om.map.state(kTarget), VoxelState::kFree);
}

TEST(Presets, DefaultSaturatesAtClampMaxAndMin) {
  test::OwnedMap om(test::small_config());
  for (int i = 0; i < 10; ++i) ASSERT_EQ(test::observe_hit(om.map, kTarget), Status::kOk);
  EXPECT_NEAR(om.map.probability(kTarget), 0.971f, 1e-3f);
  for (int i = 0; i < 20; ++i) ASSERT_EQ(test::observe_miss(om.map, kTarget), Status::kOk);
  EXPECT_NEAR(om.map.probability(kTarget), 0.1192f, 1e-3f);
}

TEST(Presets, DefaultScriptedSequences) {
  play(OccupancyParams::default_preset(), "hmmhhhhhhhhmmmmmmmmmmmmhmhmhmhm");
  play(OccupancyParams::default_preset(), "mmmmmmmmmmhhhhhhhhhhhh");
}

TEST(Presets, FastHitJumpsToClampMaxFromClampMin) {
  test::OwnedMap om(test::small_config(0.1f, OccupancyParams::fast_preset()));
  for (int i = 0; i < 5; ++i) ASSERT_EQ(test::observe_miss(om.map, kTarget), Status::kOk);
  EXPECT_NEAR(om.map.probability(kTarget), 0.32f, 1e-3f);
  ASSERT_EQ(test::observe_hit(om.map, kTarget), Status::kOk);
  EXPECT_NEAR(om.map.probability(kTarget), 0.87f, 1e-3f);
}

TEST(Presets, FastFirstMissIsClampedToClampMin) {
  // logit(0.3) = -0.85 is below logit(0.32) = -0.75.
  test::OwnedMap om(test::small_config(0.1f, OccupancyParams::fast_preset()));
  ASSERT_EQ(test::observe_miss(om.map, kTarget), Status::kOk);
  EXPECT_NEAR(om.map.probability(kTarget), 0.32f, 1e-3f);
}

TEST(Presets, FastScriptedSequences) {
  play(OccupancyParams::fast_preset(), "hmmmhmhmmmmhhm");
  play(OccupancyParams::fast_preset(), "mhmhmmhmmmh");
}

TEST(Presets, CustomValuesAreHonoured) {
  const OccupancyParams custom{0.9f, 0.2f, 0.05f, 0.99f};
  test::OwnedMap om(test::small_config(0.1f, custom));
  ASSERT_EQ(om.init_status, Status::kOk);
  ASSERT_EQ(test::observe_hit(om.map, kTarget), Status::kOk);
  EXPECT_NEAR(om.map.probability(kTarget), 0.9f, 1e-3f);
  play(custom, "hhhhmmmmmmmmmmmmmmhhh");
}

TEST(Presets, InvalidValuesAreRejected) {
  const OccupancyParams bad[] = {
      {0.4f, 0.4f, 0.12f, 0.97f},           // hit below 0.5
      {0.7f, 0.6f, 0.12f, 0.97f},           // miss above 0.5
      {0.7f, 0.4f, 0.6f, 0.97f},            // clamp_min above 0.5
      {0.7f, 0.4f, 0.12f, 1.0f},            // clamp_max at 1
      {0.7f, 0.4f, 1e-6f, 0.97f},           // clamp_min beyond the fixed-point range
      {std::nanf(""), 0.4f, 0.12f, 0.97f},  // NaN
  };
  for (const OccupancyParams& p : bad) {
    FixedLogOdds f;
    EXPECT_EQ(to_fixed_log_odds(p, f), Status::kInvalidArgument);
    MapConfig c = test::small_config(0.1f, p);
    EXPECT_EQ(DynamicMap::required_bytes(c), 0u);
    std::vector<std::uint8_t> buf(1 << 20);
    DynamicMap m;
    EXPECT_EQ(m.init(c, buf.data(), buf.size()), Status::kInvalidArgument);
    EXPECT_FALSE(m.initialised());
  }
}

TEST(Presets, UnknownUntilObservedAndProbabilityHalf) {
  test::OwnedMap om(test::small_config());
  EXPECT_EQ(om.map.state(kTarget), VoxelState::kUnknown);
  EXPECT_EQ(om.map.probability(kTarget), 0.5f);
  ASSERT_EQ(test::observe_hit(om.map, {kTarget.x + 1, kTarget.y, kTarget.z}), Status::kOk);
  // kTarget is on that ray (a miss now), its neighbour beyond is still unknown.
  EXPECT_EQ(om.map.state(kTarget), VoxelState::kFree);
  EXPECT_EQ(om.map.state({kTarget.x + 2, kTarget.y, kTarget.z}), VoxelState::kUnknown);
}

}  // namespace
}  // namespace revisit::map
