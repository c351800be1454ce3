// GainEvaluator's term grid (hold_map with GainConfig::term_grid_voxels): the same gains as
// reading the map's blocks, which test_gain.cpp checks against brute force.
#include <gtest/gtest.h>

#include <cmath>
#include <vector>

#include "core/common/rng.hpp"
#include "core/explore/gain.hpp"
#include "tests/explore/owned_gain.hpp"
#include "tests/explore/test_map.hpp"
#include "tests/support/alloc_counter.hpp"

namespace revisit::explore {
namespace {

using test::HandMap;

// Bounds of the test room: 6 x 6 x 2.4 m, not aligned to voxels or blocks.
constexpr plan::Aabb kRoom{{-2.97f, -3.03f, -0.41f}, {3.02f, 2.96f, 1.99f}};

using test::Evaluator;

GainConfig room_config() {
  GainConfig c;
  c.range_m = 5.0f;
  c.ray_rows = 5;
  c.bounds = kRoom;
  c.term_grid_voxels = 64 * 64 * 30;  // the room's 60 x 60 x 24 voxels and the margin
  return c;
}

// Every kind of voxel the terms tell apart: unknown, free and occupied, seen in the open
// session or sessions ago, with and without changes, walls, and whole blocks left unknown.
HandMap mixed_room(std::uint32_t seed) {
  HandMap m;
  m.set_session(30, true);
  Rng rng(seed);
  for (int x = -30; x < 30; ++x) {
    for (int y = -30; y < 30; ++y) {
      for (int z = -4; z < 20; ++z) {
        if (((x >> 3) + (y >> 3) + (z >> 3)) % 5 == 0) continue;  // unobserved blocks
        const float u = rng.uniform01();
        if (u < 0.15f) continue;  // unknown voxel in an observed block
        const bool wall = x == 29 || y == -30 || z == -4;
        const bool occupied = wall || u > 0.97f;
        const std::uint32_t seen = rng.uniform01() < 0.3f ? 30u : 1u + rng.below(29);
        m.set({x, y, z}, occupied, seen, rng.below(30), rng.below(4), rng.below(30), rng.below(4));
      }
    }
  }
  return m;
}

// Gains at `positions` read from the blocks (no hold) and from the term grid.
void expect_grid_matches_blocks(const GainConfig& c, const HandMap& m,
                                const std::vector<plan::Vec3f>& positions) {
  Evaluator blocks{c};
  Evaluator grid{c};
  ASSERT_EQ(blocks.status, Status::kOk);
  ASSERT_EQ(grid.status, Status::kOk);
  grid.gain.hold_map(m);
  ASSERT_TRUE(grid.gain.term_grid_ready());
  EXPECT_EQ(grid.gain.stats().term_grids_built, 1u);
  for (const plan::Vec3f& p : positions) {
    GainResult a, b;
    ASSERT_EQ(blocks.gain.evaluate(m, p, &a), Status::kOk);
    ASSERT_EQ(grid.gain.evaluate(m, p, &b), Status::kOk);
    EXPECT_NEAR(b.gain, a.gain, 1e-5f * a.gain) << p.x << " " << p.y << " " << p.z;
    EXPECT_EQ(b.best_bin, a.best_bin);
    EXPECT_EQ(b.voxel_steps, a.voxel_steps);
    for (std::uint32_t i = 0; i < c.yaw_bins; ++i) {
      EXPECT_NEAR(grid.gain.bin_gains()[i], blocks.gain.bin_gains()[i],
                  1e-5f * (1.0f + blocks.gain.bin_gains()[i]));
    }
  }
  grid.gain.release_map();
  EXPECT_FALSE(grid.gain.term_grid_ready());
}

std::vector<plan::Vec3f> random_positions(std::uint32_t seed, int count) {
  Rng rng(seed);
  std::vector<plan::Vec3f> out;
  for (int i = 0; i < count; ++i) {
    out.push_back({rng.uniform(-2.5f, 2.5f), rng.uniform(-2.5f, 2.5f), rng.uniform(-0.2f, 1.8f)});
  }
  return out;
}

TEST(GainTermGrid, MatchesBlockReadsWithEveryTerm) {
  expect_grid_matches_blocks(room_config(), mixed_room(1), random_positions(11, 12));
}

TEST(GainTermGrid, MatchesBlockReadsWithGatedDynamicTerm) {
  GainConfig c = room_config();
  c.dynamic_min_changes = 2;
  c.w_dynamic = 40.0f;
  expect_grid_matches_blocks(c, mixed_room(2), random_positions(12, 8));
}

TEST(GainTermGrid, MatchesBlockReadsWithOncePerBlock) {
  GainConfig c = room_config();
  c.dynamic_once_per_block = true;
  expect_grid_matches_blocks(c, mixed_room(3), random_positions(13, 8));
}

TEST(GainTermGrid, MatchesBlockReadsWithTermsSwitchedOff) {
  GainConfig c = room_config();
  c.unknown_on = false;
  c.revisit_on = false;
  c.inflation_steps = 16;
  expect_grid_matches_blocks(c, mixed_room(4), random_positions(14, 8));
}

TEST(GainTermGrid, MatchesBlockReadsOutsideASession) {
  HandMap m = mixed_room(5);
  m.set_session(30, false);
  expect_grid_matches_blocks(room_config(), m, random_positions(15, 8));
}

// Rays from just inside every face and corner end where the blocks' rays end: the grid's
// margin holds every voxel they enter (ASan would report a read outside it).
TEST(GainTermGrid, MatchesBlockReadsAtTheBounds) {
  const float e = 1.0e-4f;
  std::vector<plan::Vec3f> at_bounds;
  for (float x : {kRoom.min.x + e, 0.0f, kRoom.max.x - e}) {
    for (float y : {kRoom.min.y + e, 0.0f, kRoom.max.y - e}) {
      for (float z : {kRoom.min.z + e, kRoom.max.z - e}) at_bounds.push_back({x, y, z});
    }
  }
  expect_grid_matches_blocks(room_config(), mixed_room(6), at_bounds);
}

TEST(GainTermGrid, BoundsLargerThanTheGridReadTheBlocks) {
  GainConfig c = room_config();
  c.term_grid_voxels = 64 * 64 * 20;  // too few voxels for the room's height
  Evaluator e{c};
  ASSERT_EQ(e.status, Status::kOk);
  const HandMap m = mixed_room(7);
  e.gain.hold_map(m);
  EXPECT_FALSE(e.gain.term_grid_ready());
  EXPECT_EQ(e.gain.stats().term_grid_too_small, 1u);
  EXPECT_EQ(e.gain.stats().term_grids_built, 0u);
  Evaluator plain{c};
  GainResult a, b;
  ASSERT_EQ(e.gain.evaluate(m, {0.3f, 0.2f, 0.9f}, &a), Status::kOk);
  ASSERT_EQ(plain.gain.evaluate(m, {0.3f, 0.2f, 0.9f}, &b), Status::kOk);
  EXPECT_EQ(a.gain, b.gain);
}

TEST(GainTermGrid, NoGridWithoutCapacity) {
  GainConfig c = room_config();
  c.term_grid_voxels = 0;
  Evaluator e{c};
  const HandMap m = mixed_room(8);
  e.gain.hold_map(m);
  EXPECT_FALSE(e.gain.term_grid_ready());
}

TEST(GainTermGrid, CostsEightBytesPerVoxelAndTheRayTemplates) {
  GainConfig c = room_config();
  const std::size_t with = GainEvaluator::required_bytes(c, 0.1f);
  const std::size_t templates = GainEvaluator::ray_template_bytes(c, 0.1f);
  // A ray's template: its voxels to range (range / res to sqrt(3) x as many), a grid offset
  // each and a near-field offset for those in the near field.
  const std::size_t rays = std::size_t{c.yaw_bins} * c.rays_per_bin * c.ray_rows;
  const std::size_t voxels_to_range = static_cast<std::size_t>(c.range_m / 0.1f);
  EXPECT_GT(templates, rays * 4u * voxels_to_range);
  EXPECT_LT(templates, rays * (8u * 2u * voxels_to_range + 64u));
  c.term_grid_voxels = 0;
  EXPECT_EQ(GainEvaluator::ray_template_bytes(c, 0.1f), 0u);
  EXPECT_EQ(with - GainEvaluator::required_bytes(c, 0.1f), 8u * 64u * 64u * 30u + templates);
}

TEST(GainTermGrid, HoldAndEvaluateNeverAllocate) {
  Evaluator e{room_config()};
  const HandMap m = mixed_room(9);
  GainResult r;
  test::AllocationScope scope;
  e.gain.hold_map(m);
  for (int i = 0; i < 5; ++i) e.gain.evaluate(m, plan::Vec3f{0.2f * i, 0.1f, 0.5f}, &r);
  e.gain.release_map();
  EXPECT_EQ(scope.count(), 0u);
}

}  // namespace
}  // namespace revisit::explore
