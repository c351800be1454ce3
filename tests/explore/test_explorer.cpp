// Explorer: score recursion, best branch, branch keeping, zero gain, blacklist, way home.
#include <gtest/gtest.h>

#include <cmath>
#include <vector>

#include "core/explore/explorer.hpp"
#include "tests/explore/scripted_hal.hpp"
#include "tests/explore/small_explorer_config.hpp"
#include "tests/explore/test_map.hpp"
#include "tests/support/alloc_counter.hpp"

namespace revisit::explore {
namespace {

ExplorerConfig small_config() { return test::small_explorer_config(60, 600, 400, 500); }

struct Fixture {
  explicit Fixture(const ExplorerConfig& c = small_config())
      : config(c), buffer(Explorer::required_bytes(c, 0.1f)), arena(buffer.data(), buffer.size()) {
    status = explorer.init(config, 0.1f, arena, &checker, &map);
  }
  ExplorerConfig config;
  test::HandMap map;  // all unknown unless a test fills it
  test::SwitchChecker checker;
  std::vector<unsigned char> buffer;
  MemoryArena arena;
  Explorer explorer;
  Status status;
  Rng rng{7};
};

TEST(Explorer, InitRejectsANodeBudgetAboveCapacity) {
  ExplorerConfig c = small_config();
  c.nodes_per_replan = c.planner.capacity + 1;
  Fixture f(c);
  EXPECT_EQ(f.status, Status::kInvalidArgument);
}

TEST(Explorer, ScoreIsParentScorePlusDiscountedGain) {
  Fixture f;
  ASSERT_EQ(f.status, Status::kOk);
  ReplanResult r;
  ASSERT_EQ(f.explorer.replan({0, 0, 1}, 0.0f, f.rng, &r), Status::kOk);
  const plan::NodeTree& t = f.explorer.planner().tree();
  EXPECT_EQ(r.nodes, 60u);
  EXPECT_EQ(t.node(t.root()).score, 0.0f);
  for (std::uint32_t i = 0; i < t.slot_count(); ++i) {
    const auto n = static_cast<plan::NodeIndex>(i);
    if (!t.live(n) || n == t.root()) continue;
    const plan::Node& node = t.node(n);
    const float expected = t.node(node.parent).score + node.gain * std::exp(-0.5f * node.edge_m);
    EXPECT_EQ(node.score, expected);
    EXPECT_GT(node.gain, 0.0f);  // unknown space everywhere
  }
}

TEST(Explorer, TargetIsTheFirstNodeOfTheBestBranch) {
  Fixture f;
  ReplanResult r;
  ASSERT_EQ(f.explorer.replan({0, 0, 1}, 0.0f, f.rng, &r), Status::kOk);
  const plan::NodeTree& t = f.explorer.planner().tree();
  for (std::uint32_t i = 0; i < t.slot_count(); ++i) {
    const auto n = static_cast<plan::NodeIndex>(i);
    if (t.live(n)) {
      EXPECT_LE(t.node(n).score, r.best_score);
    }
  }
  EXPECT_EQ(t.node(r.target).parent, t.root());
  EXPECT_TRUE(t.is_ancestor(r.target, r.best));
  EXPECT_EQ(r.target_position, t.node(r.target).position);
  EXPECT_EQ(r.target_yaw_rad, t.node(r.target).yaw_rad);
}

TEST(Explorer, ArrivalKeepsTheRestOfTheBestBranch) {
  Fixture f;
  ReplanResult first;
  ASSERT_EQ(f.explorer.replan({0, 0, 1}, 0.0f, f.rng, &first), Status::kOk);
  const plan::NodeTree& t = f.explorer.planner().tree();
  std::vector<plan::Vec3f> kept;
  for (plan::NodeIndex n = first.best; n != t.node(first.target).parent; n = t.node(n).parent) {
    kept.insert(kept.begin(), t.node(n).position);
  }
  f.explorer.arrived();
  ReplanResult second;
  ASSERT_EQ(f.explorer.replan(first.target_position, 0.0f, f.rng, &second), Status::kOk);
  EXPECT_EQ(second.kept_nodes, kept.size());
  // The new root is the old target, and every node of the old branch is still in the tree
  // (growing may have rewired them through cheaper parents).
  EXPECT_EQ(t.node(t.root()).position, kept[0]);
  for (std::size_t i = 1; i < kept.size(); ++i) {
    bool found = false;
    for (std::uint32_t k = 0; k < t.slot_count(); ++k) {
      const auto n = static_cast<plan::NodeIndex>(k);
      found = found || (t.live(n) && t.node(n).position == kept[i]);
    }
    EXPECT_TRUE(found) << "kept node " << i;
  }
  EXPECT_EQ(f.explorer.stats().rerooted, 1u);
}

TEST(Explorer, AbandonStartsAFreshTree) {
  Fixture f;
  ReplanResult r;
  ASSERT_EQ(f.explorer.replan({0, 0, 1}, 0.0f, f.rng, &r), Status::kOk);
  f.explorer.abandon();
  ASSERT_EQ(f.explorer.replan({0.5f, 0, 1}, 0.0f, f.rng, &r), Status::kOk);
  EXPECT_EQ(r.kept_nodes, 0u);
  EXPECT_EQ(f.explorer.stats().fresh_trees, 2u);
}

TEST(Explorer, NoPositiveGainIsNotFound) {
  Fixture f;
  f.map.set_session(3, true);
  for (int x = -60; x <= 60; ++x)
    for (int y = -60; y <= 60; ++y)
      for (int z = 0; z < 20; ++z) f.map.set({x, y, z}, false, 3);  // all seen this session
  ReplanResult r;
  EXPECT_EQ(f.explorer.replan({0, 0, 1}, 0.0f, f.rng, &r), Status::kNotFound);
  EXPECT_EQ(r.best_score, 0.0f);
  EXPECT_GT(r.nodes, 1u);
  EXPECT_EQ(f.explorer.stats().no_gain, 1u);
}

TEST(Explorer, BlacklistedPlacesGetNoGain) {
  ExplorerConfig c = small_config();
  c.blacklist_radius_m = 1.0f;
  Fixture f(c);
  ASSERT_EQ(f.explorer.blacklist({1, 0, 1}), Status::kOk);
  ReplanResult r;
  ASSERT_EQ(f.explorer.replan({0, 0, 1}, 0.0f, f.rng, &r), Status::kOk);
  const plan::NodeTree& t = f.explorer.planner().tree();
  int near = 0;
  for (std::uint32_t i = 0; i < t.slot_count(); ++i) {
    const auto n = static_cast<plan::NodeIndex>(i);
    if (!t.live(n) || plan::distance(t.node(n).position, {1, 0, 1}) > 1.0f) continue;
    EXPECT_EQ(t.node(n).gain, 0.0f);
    ++near;
  }
  EXPECT_GT(near, 0);
  f.explorer.begin_session();  // the blacklist does not outlive the session
  EXPECT_EQ(f.explorer.blacklist_size(), 0u);
}

TEST(Explorer, BlacklistIsBounded) {
  ExplorerConfig c = small_config();
  c.blacklist_capacity = 2;
  Fixture f(c);
  EXPECT_EQ(f.explorer.blacklist({1, 0, 1}), Status::kOk);
  EXPECT_EQ(f.explorer.blacklist({2, 0, 1}), Status::kOk);
  EXPECT_EQ(f.explorer.blacklist({3, 0, 1}), Status::kCapacity);
  EXPECT_EQ(f.explorer.stats().blacklist_full, 1u);
}

TEST(Explorer, WayHomeEndsAtHome) {
  Fixture f;
  plan::Vec3f path[64];
  std::uint32_t n = 0;
  ASSERT_EQ(f.explorer.plan_home({3, 2, 1}, {0, 0, 1}, f.rng, path, 64, &n), Status::kOk);
  ASSERT_GT(n, 0u);
  EXPECT_EQ(path[n - 1], (plan::Vec3f{0, 0, 1}));
}

TEST(Explorer, NoWayHomeIsNotFound) {
  Fixture f;
  f.checker.block_all = true;
  plan::Vec3f path[64];
  std::uint32_t n = 7;
  EXPECT_EQ(f.explorer.plan_home({3, 2, 1}, {0, 0, 1}, f.rng, path, 64, &n), Status::kNotFound);
  EXPECT_EQ(n, 0u);
  EXPECT_EQ(f.explorer.stats().home_not_found, 1u);
}

TEST(Explorer, ReplanNeverAllocates) {
  Fixture f;
  ReplanResult r;
  plan::Vec3f path[64];
  std::uint32_t n = 0;
  test::AllocationScope scope;
  for (int i = 0; i < 3; ++i) {
    f.explorer.replan(i == 0 ? plan::Vec3f{0, 0, 1} : r.target_position, 0.0f, f.rng, &r);
    f.explorer.arrived();
  }
  f.explorer.plan_home(r.target_position, {0, 0, 1}, f.rng, path, 64, &n);
  EXPECT_EQ(scope.count(), 0u);
}

}  // namespace
}  // namespace revisit::explore
