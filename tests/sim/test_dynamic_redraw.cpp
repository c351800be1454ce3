#include <gtest/gtest.h>

#include <cmath>

#include "ports/linux/sim/world_parser.hpp"

namespace revisit::sim {
namespace {

World three_boxes() {
  WorldParseResult r = parse_world(
      "box wall 0 0 0 1 1 1\n"
      "box rare 2 0 0 3 1 1 dynamic p=0.15\n"
      "box half 4 0 0 5 1 1 dynamic\n"
      "box often 6 0 0 7 1 1 dynamic p=0.85\n"
      "box never 8 0 0 9 1 1 dynamic p=0\n"
      "box always 10 0 0 11 1 1 dynamic p=1\n"
      "home 0 5 5\n",
      "d.world");
  EXPECT_TRUE(r.ok);
  return r.world;
}

TEST(DynamicRedraw, EachBoxAppearsWithItsProbability) {
  World w = three_boxes();
  Rng rng(42);
  constexpr int kSessions = 20000;
  int count[6] = {0, 0, 0, 0, 0, 0};
  for (int s = 0; s < kSessions; ++s) {
    w.redraw_dynamic(rng);
    for (int b = 0; b < 6; ++b) count[b] += w.is_present(b) ? 1 : 0;
  }
  EXPECT_EQ(count[0], kSessions);  // static: always present
  const double p[3] = {0.15, 0.5, 0.85};
  for (int b = 1; b <= 3; ++b) {
    const double sd = std::sqrt(p[b - 1] * (1 - p[b - 1]) / kSessions);
    EXPECT_NEAR(count[b] / double(kSessions), p[b - 1], 4 * sd) << w.boxes[b].name;
  }
  EXPECT_EQ(count[4], 0);
  EXPECT_EQ(count[5], kSessions);
}

TEST(DynamicRedraw, BoxesAreDrawnIndependently) {
  World w = three_boxes();
  Rng rng(9);
  constexpr int kSessions = 20000;
  int both = 0;
  for (int s = 0; s < kSessions; ++s) {
    w.redraw_dynamic(rng);
    both += (w.is_present(1) && w.is_present(2)) ? 1 : 0;
  }
  const double p = 0.15 * 0.5;
  EXPECT_NEAR(both / double(kSessions), p, 4 * std::sqrt(p * (1 - p) / kSessions));
}

TEST(DynamicRedraw, SameSeedSameSequence) {
  World a = three_boxes(), b = three_boxes();
  Rng ra(3), rb(3);
  for (int s = 0; s < 100; ++s) {
    a.redraw_dynamic(ra);
    b.redraw_dynamic(rb);
    EXPECT_EQ(a.present, b.present);
  }
}

TEST(DynamicRedraw, AbsentBoxesAreNotOccupied) {
  World w = three_boxes();
  EXPECT_TRUE(w.occupied({4.5, 0.5, 0.5}));
  w.present[2] = 0;
  EXPECT_FALSE(w.occupied({4.5, 0.5, 0.5}));
  w.reset_presence();
  EXPECT_TRUE(w.occupied({4.5, 0.5, 0.5}));
}

}  // namespace
}  // namespace revisit::sim

namespace revisit::sim {
namespace {

World slab(double x0) {
  World w;
  w.boxes.push_back(WorldBox{"slab", {x0, -1, -1}, {x0 + 1, 1, 1}, true, 0.5, 1});
  w.reset_presence();
  return w;
}

TEST(VoxelTruth, VoxelHoldingPartOfABoxIsOccupied) {
  const World w = slab(2.05);  // surface mid-voxel, as in the built-in worlds
  EXPECT_TRUE(w.voxel_occupied(20, 0, 0, 0.1));
  EXPECT_FALSE(w.voxel_occupied(19, 0, 0, 0.1));
  EXPECT_TRUE(w.voxel_occupied(25, -10, -10, 0.1));
  EXPECT_FALSE(w.voxel_occupied(25, 10, 0, 0.1));  // y from 1.0: touches the face only
}

TEST(VoxelTruth, TouchingOnlyAFaceIsFree) {
  const World w = slab(2.0);
  EXPECT_FALSE(w.voxel_occupied(19, 0, 0, 0.1));
  EXPECT_TRUE(w.voxel_occupied(20, 0, 0, 0.1));
}

TEST(VoxelTruth, AbsentBoxesAreFree) {
  World w = slab(2.0);
  w.present[0] = 0;
  EXPECT_FALSE(w.voxel_occupied(20, 0, 0, 0.1));
}

}  // namespace
}  // namespace revisit::sim
