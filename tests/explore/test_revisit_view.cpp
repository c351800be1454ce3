// RevisitViewFinder on hand-built maps: which voxels count as likely changes, and the view and
// heading it picks for them.
#include <gtest/gtest.h>

#include <cmath>
#include <vector>

#include "core/explore/revisit_view.hpp"
#include "tests/explore/scripted_hal.hpp"
#include "tests/explore/test_map.hpp"
#include "tests/support/alloc_counter.hpp"

namespace revisit::explore {
namespace {

constexpr float kPi = 3.14159265f;

RevisitConfig finder_config() {
  RevisitConfig c;
  c.enabled = true;
  c.candidates = 64;
  c.min_view_m = 1.0f;
  c.max_view_m = 2.5f;
  c.max_distance_m = 10.0f;
  c.lambda = 0.0f;
  c.min_expected_changes = 5.0f;
  c.min_mean_change_p = 0.6f;
  return c;
}

const plan::Aabb kBounds{{-3.0f, -3.0f, 0.0f}, {3.0f, 3.0f, 2.0f}};

// A room of observed free space, and a 4 x 4 x 4-voxel object in one block, x 1.7..2.1,
// y 0.1..0.5, z 0.9..1.3, that was occupied with p_of = 5/10 (4 of 8 occupied starts ended
// free).
struct Room {
  explicit Room(std::uint32_t object_last_seen, std::uint32_t current = 5, bool open = true) {
    map.set_session(current, open);
    for (int x = -30; x < 30; ++x)
      for (int y = -30; y < 30; ++y)
        for (int z = 0; z < 20; ++z) map.set({x, y, z}, false, 1, 20, 0, 0, 0);
    for_object([&](const map::VoxelKey& k) { map.set(k, true, object_last_seen, 0, 0, 8, 4); });
  }
  template <typename F>
  static void for_object(F&& f) {
    for (int x = 17; x < 21; ++x)
      for (int y = 1; y < 5; ++y)
        for (int z = 9; z < 13; ++z) f(map::VoxelKey{x, y, z});
  }
  test::HandMap map;
};

struct Finder {
  explicit Finder(const RevisitConfig& c = finder_config()) {
    buffer.resize(RevisitViewFinder::required_bytes(c));
    MemoryArena arena(buffer.data(), buffer.size());
    EXPECT_EQ(finder.init(c, GainConfig{}, 0.1f, kBounds, arena), Status::kOk);
  }
  std::vector<unsigned char> buffer;
  RevisitViewFinder finder;
  test::SwitchChecker checker;
  Rng rng{7};
};

const plan::Vec3f kObjectCentre{1.9f, 0.3f, 1.1f};

float angle_between(float a, float b) {
  float d = std::fabs(a - b);
  return d > kPi ? 2.0f * kPi - d : d;
}

TEST(RevisitView, ChangeWeightIsTheChanceOfAChangeSinceLastSeen) {
  Finder f;
  // Occupied, p_of = (4 + 1) / (8 + 2), last seen 2 sessions ago: 1 - (1 - 0.5)^2.
  const map::Voxel occupied = map::make_voxel(100, 3, map::pack_counters(0, 0, 8, 4));
  EXPECT_FLOAT_EQ(f.finder.change_weight(occupied, 5, 5), 0.75f);
  // Free, p_fo = (2 + 1) / (8 + 2), last seen in the previous session.
  const map::Voxel free = map::make_voxel(-100, 4, map::pack_counters(8, 2, 0, 0));
  EXPECT_FLOAT_EQ(f.finder.change_weight(free, 5, 5), 0.3f);
}

TEST(RevisitView, VoxelsSeenThisSessionOrRarelyChangingWeighNothing) {
  Finder f;
  EXPECT_EQ(f.finder.change_weight(map::make_voxel(100, 5, map::pack_counters(0, 0, 8, 4)), 5, 5),
            0.0f);  // observed in the open session
  EXPECT_EQ(f.finder.change_weight(map::make_voxel(100, 3, map::pack_counters(0, 0, 8, 1)), 5, 5),
            0.0f);  // one change: below min_changes
  EXPECT_EQ(f.finder.change_weight(map::make_voxel(100, 3, map::pack_counters(0, 0, 30, 2)), 5, 5),
            0.0f);  // p_of = 3/32: below min_transition_p
  EXPECT_EQ(f.finder.change_weight(map::kUnknownVoxel, 5, 5), 0.0f);
}

TEST(RevisitView, FindsAViewFacingTheChangingObject) {
  Room room(3);
  Finder f;
  RevisitView view;
  ASSERT_EQ(f.finder.find(room.map, f.checker, {-2.0f, 0.0f, 1.0f}, f.rng, &view), Status::kOk);
  EXPECT_FLOAT_EQ(view.expected_changes, 64 * 0.75f);
  EXPECT_FLOAT_EQ(view.changing_voxels, 64.0f);
  EXPECT_EQ(view.blocks_seen, 1u);
  EXPECT_EQ(view.changing_blocks, 1u);
  const plan::Vec3f d = kObjectCentre - view.position;
  EXPECT_LE(plan::norm(d), 2.5f + 0.6f);
  EXPECT_LE(angle_between(view.yaw_rad, std::atan2(d.y, d.x)), 10.0f * kPi / 180.0f);
}

TEST(RevisitView, AnObjectSeenInThePreviousSessionWaitsOneMore) {
  // p = 1/2 and seen one session ago: the mean chance of a change is 0.5 < 0.6.
  Room room(4);
  Finder f;
  RevisitView view;
  EXPECT_EQ(f.finder.find(room.map, f.checker, {-2.0f, 0.0f, 1.0f}, f.rng, &view),
            Status::kNotFound);
  EXPECT_EQ(view.changing_blocks, 1u);
}

TEST(RevisitView, OnTheWayHomeAnObjectSeenInThePreviousSessionIsWorthALook) {
  // The same object as above: below min_mean_change_p, but a view on the way home costs no
  // exploring time.
  Room room(4);
  Finder f;
  RevisitView view;
  const plan::Vec3f home{-2.0f, 0.0f, 1.0f};
  ASSERT_EQ(f.finder.find(room.map, f.checker, {-2.0f, 0.5f, 1.0f}, f.rng, &view, &home),
            Status::kOk);
  EXPECT_FLOAT_EQ(view.expected_changes, 64 * 0.5f);
}

TEST(RevisitView, AViewOnTheWayHomeAddsAtMostTheDetourLimit) {
  // From start = home at (-2, 0, 1) the detour is twice the distance to the view; views lie
  // 1..2.5 m from the object 3.9 m away, so at least 1.4 m from home.
  Room room(3);
  const plan::Vec3f home{-2.0f, 0.0f, 1.0f};
  RevisitConfig c = finder_config();
  c.way_home_max_detour_m = 6.0f;
  Finder near(c);
  RevisitView view;
  ASSERT_EQ(near.finder.find(room.map, near.checker, home, near.rng, &view, &home), Status::kOk);
  EXPECT_LE(2.0f * plan::distance(view.position, home), 6.0f + 1e-4f);
  c.way_home_max_detour_m = 2.5f;
  Finder far(c);
  EXPECT_EQ(far.finder.find(room.map, far.checker, home, far.rng, &view, &home), Status::kNotFound);
}

TEST(RevisitView, AnObjectBehindWallsIsNotWorthADetour) {
  Room room(3);
  // Static occupied walls on the faces of the object's block (x 1.6..2.4, y 0..0.8, z 0.8..1.6).
  for (int a = 14; a <= 25; ++a)
    for (int b = -2; b <= 9; ++b)
      for (int c = 6; c <= 17; ++c) {
        const bool shell = a == 15 || a == 24 || b == -1 || b == 8 || c == 7 || c == 16;
        const bool inside = a > 15 && a < 24 && b > -1 && b < 8 && c > 7 && c < 16;
        if (shell && !inside && a >= 15 && a <= 24 && b >= -1 && b <= 8 && c >= 7 && c <= 16) {
          room.map.set({a, b, c}, true, 1, 0, 0, 20, 0);
        }
      }
  Finder f;
  RevisitView view;
  EXPECT_EQ(f.finder.find(room.map, f.checker, {-2.0f, 0.0f, 1.0f}, f.rng, &view),
            Status::kNotFound);
  EXPECT_EQ(view.changing_blocks, 1u);
}

TEST(RevisitView, ASurfaceInFrontOfUnobservedSpaceIsNotAChange) {
  // A wall's face flips with the view angle; what lies behind it was never seen.
  Room room(3);
  Room::for_object([&](const map::VoxelKey& k) {
    if (k.x != 17) room.map.set_unknown(k);
  });
  Finder f;
  RevisitView view;
  EXPECT_EQ(f.finder.find(room.map, f.checker, {-2.0f, 0.0f, 1.0f}, f.rng, &view),
            Status::kNotFound);
  EXPECT_EQ(view.changing_blocks, 0u);
}

TEST(RevisitView, NoViewIsFartherThanTheFlightLimit) {
  Room room(3);
  RevisitConfig c = finder_config();
  c.max_distance_m = 1.0f;  // every view of the object is more than 1 m from the start
  Finder f(c);
  RevisitView view;
  EXPECT_EQ(f.finder.find(room.map, f.checker, {-2.0f, 0.0f, 1.0f}, f.rng, &view),
            Status::kNotFound);
}

TEST(RevisitView, ParkYawFacesWhatThisSessionSawChange) {
  // Seen in the open session: for the next one it was seen one session ago (weight p = 0.5 >=
  // min_expected over 64 voxels), and the mean test does not apply to parking.
  Room room(5);
  Finder f;
  float yaw = 0.0f;
  float expected = 0.0f;
  const plan::Vec3f home{0.0f, -1.0f, 1.0f};
  ASSERT_EQ(f.finder.park_yaw(room.map, home, &yaw, &expected), Status::kOk);
  EXPECT_FLOAT_EQ(expected, 64 * 0.5f);
  const plan::Vec3f d = kObjectCentre - home;
  EXPECT_LE(angle_between(yaw, std::atan2(d.y, d.x)), 10.0f * kPi / 180.0f);
}

TEST(RevisitView, FindAllocatesNothing) {
  Room room(3);
  Finder f;
  RevisitView view;
  float yaw = 0.0f;
  test::AllocationScope scope;
  EXPECT_EQ(f.finder.find(room.map, f.checker, {-2.0f, 0.0f, 1.0f}, f.rng, &view), Status::kOk);
  EXPECT_EQ(f.finder.park_yaw(room.map, {0.0f, 0.0f, 1.0f}, &yaw, nullptr), Status::kOk);
  EXPECT_EQ(scope.count(), 0u);
}

TEST(RevisitView, BadConfigOrStartIsRefused) {
  std::vector<unsigned char> buffer(4096);
  MemoryArena arena(buffer.data(), buffer.size());
  RevisitViewFinder finder;
  RevisitConfig c = finder_config();
  c.candidates = 0;
  EXPECT_EQ(finder.init(c, GainConfig{}, 0.1f, kBounds, arena), Status::kInvalidArgument);
  c = finder_config();
  c.min_mean_change_p = 1.5f;
  EXPECT_EQ(finder.init(c, GainConfig{}, 0.1f, kBounds, arena), Status::kInvalidArgument);
  Finder f;
  Room room(3);
  RevisitView view;
  EXPECT_EQ(f.finder.find(room.map, f.checker, {9.0f, 0.0f, 1.0f}, f.rng, &view),
            Status::kOutOfBounds);
  EXPECT_EQ(f.finder.find(room.map, f.checker, {NAN, 0.0f, 1.0f}, f.rng, &view),
            Status::kOutOfBounds);
}

}  // namespace
}  // namespace revisit::explore
