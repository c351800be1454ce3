#include <gtest/gtest.h>

#include <cstdio>
#include <map>
#include <memory>
#include <vector>

#include "core/common/crc32.hpp"
#include "core/common/rng.hpp"
#include "core/plan/map_edge_checker.hpp"
#include "core/plan/rrt_star.hpp"
#include "tests/plan/dense_voxel_map.hpp"
#include "tests/support/alloc_counter.hpp"

namespace revisit::plan {
namespace {

using map::VoxelState;
using test::DenseVoxelMap;

constexpr float kRes = 0.2f;

// A 10 x 10 x 3 m world of known free voxels (unknown outside), a sphere robot, and a planner.
struct Scene {
  explicit Scene(std::uint32_t capacity = 800, std::uint32_t max_neighbours = 64)
      : map(kRes, {0, 0, 0}, {50, 50, 15}) {
    checker_config.body.radius_m = 0.25f;
    checker_config.bounds = {{0.4f, 0.4f, 0.4f}, {9.6f, 9.6f, 2.6f}};
    config.capacity = capacity;
    config.bounds = checker_config.bounds;
    config.sampling_half_extents_m = {20.0f, 20.0f, 20.0f};
    config.extension_range_m = 1.0f;
    config.connection_radius_m = 1.0f;
    config.max_neighbours = max_neighbours;
    config.grid_buckets = 1024;
  }
  void init() {
    ASSERT_EQ(checker.init(checker_config, &map), Status::kOk);
    buffer.resize(RrtStar::required_bytes(config));
    MemoryArena arena(buffer.data(), buffer.size());
    ASSERT_EQ(planner.init(config, arena, &checker), Status::kOk);
    ASSERT_EQ(planner.reset({1.0f, 1.0f, 1.0f}), Status::kOk);
  }
  void add_clutter(std::uint64_t seed) {
    // A wall at x = 5 with a door, plus pillars.
    map.fill_box({4.8f, 0.0f, 0.0f}, {5.2f, 10.0f, 3.0f}, VoxelState::kOccupied);
    map.fill_box({4.8f, 6.0f, 0.4f}, {5.2f, 7.2f, 2.4f}, VoxelState::kFree);
    Rng rng(seed);
    for (int i = 0; i < 12; ++i) {
      const float x = rng.uniform(1.5f, 9.0f), y = rng.uniform(1.5f, 9.0f);
      if (x > 4.0f && x < 6.0f) continue;
      map.fill_box({x, y, 0.0f}, {x + 0.4f, y + 0.4f, 3.0f}, VoxelState::kOccupied);
    }
  }
  std::vector<map::VoxelKey> blocked() const {
    auto keys = map.keys_in(VoxelState::kOccupied);
    const auto unknown = map.keys_in(VoxelState::kUnknown);
    keys.insert(keys.end(), unknown.begin(), unknown.end());
    return keys;
  }

  DenseVoxelMap map;
  MapCheckerConfig checker_config;
  PlannerConfig config;
  MapEdgeChecker checker;
  std::vector<std::uint8_t> buffer;
  RrtStar planner;
};

// Structural invariants: costs, links, no cycles, every node in bounds.
void expect_tree_valid(const RrtStar& p) {
  const NodeTree& t = p.tree();
  ASSERT_TRUE(t.live(t.root()));
  EXPECT_EQ(t.node(t.root()).parent, kNoNode);
  EXPECT_EQ(t.node(t.root()).cost_m, 0.0f);
  std::uint32_t live = 0;
  for (std::uint32_t s = 0; s < t.slot_count(); ++s) {
    const auto i = static_cast<NodeIndex>(s);
    if (!t.live(i)) continue;
    ++live;
    const Node& n = t.node(i);
    EXPECT_TRUE(p.config().bounds.contains(n.position));
    if (i == t.root()) continue;
    ASSERT_TRUE(t.live(n.parent)) << "node " << i;
    const Node& par = t.node(n.parent);
    EXPECT_EQ(n.edge_m, distance(par.position, n.position)) << "node " << i;
    EXPECT_EQ(n.cost_m, par.cost_m + n.edge_m) << "node " << i;
    // No cycle: the walk to the root ends within size() steps.
    std::uint32_t steps = 0;
    NodeIndex up = i;
    while (up != t.root() && steps <= t.size()) up = t.node(up).parent, ++steps;
    EXPECT_EQ(up, t.root()) << "cycle through node " << i;
    // The node is in its parent's child list.
    bool listed = false;
    for (NodeIndex c = par.first_child; c != kNoNode; c = t.node(c).next_sibling) {
      listed = listed || c == i;
    }
    EXPECT_TRUE(listed) << "node " << i;
  }
  EXPECT_EQ(live, t.size());
}

// Brute-force collision check of every edge, remembering edges already verified.
struct EdgeAudit {
  void check(const RrtStar& p, const Scene& s) {
    const NodeTree& t = p.tree();
    for (std::uint32_t k = 0; k < t.slot_count(); ++k) {
      const auto i = static_cast<NodeIndex>(k);
      if (!t.live(i) || i == t.root()) continue;
      const Vec3f a = t.node(t.node(i).parent).position, b = t.node(i).position;
      const auto key = std::make_pair(i, t.node(i).parent);
      auto it = verified.find(key);
      if (it != verified.end() && it->second.first == a && it->second.second == b) continue;
      EXPECT_FALSE(
          test::brute_force_edge_hits(s.checker_config.body, 0.0, blocked, kRes, a, b, 0.01))
          << "edge into node " << i << " collides";
      verified[key] = {a, b};
    }
  }
  std::vector<map::VoxelKey> blocked;
  std::map<std::pair<NodeIndex, NodeIndex>, std::pair<Vec3f, Vec3f>> verified;
};

TEST(RrtStar, TreeStaysValidAndCollisionFreeAfterEveryIteration) {
  for (std::uint64_t seed : {1u, 2u, 3u}) {
    Scene s(400);
    s.add_clutter(seed);
    s.init();
    EdgeAudit audit{s.blocked(), {}};
    Rng rng(seed);
    for (int it = 0; it < 300; ++it) {
      ASSERT_EQ(s.planner.iterate(rng), Status::kOk);
      expect_tree_valid(s.planner);
      audit.check(s.planner, s);
      if (HasFailure()) return;
    }
    EXPECT_GT(s.planner.tree().size(), 100u);
    EXPECT_GT(s.planner.stats().rewires, 0u);
    EXPECT_GT(s.planner.stats().steer_blocked, 0u);
  }
}

TEST(RrtStar, RewiringNeverIncreasesACost) {
  Scene s(1200);
  s.add_clutter(5);
  s.init();
  Rng rng(5);
  std::vector<float> before;
  for (int it = 0; it < 1000; ++it) {
    const NodeTree& t = s.planner.tree();
    before.assign(t.slot_count(), 0.0f);
    for (std::uint32_t i = 0; i < t.slot_count(); ++i) before[i] = t.node(NodeIndex(i)).cost_m;
    ASSERT_EQ(s.planner.iterate(rng), Status::kOk);
    for (std::uint32_t i = 0; i < before.size(); ++i) {
      ASSERT_LE(t.node(NodeIndex(i)).cost_m, before[i]) << "node " << i << " iteration " << it;
    }
  }
  EXPECT_EQ(s.planner.stats().leaves_pruned, 0u);
  EXPECT_GT(s.planner.stats().rewires, 10u);
}

TEST(RrtStar, RewiringShortensPathsInOpenSpace) {
  Scene s(1500);
  s.init();
  Rng rng(9);
  ASSERT_EQ(s.planner.grow(rng, 1400), Status::kOk);
  // Near-straight paths: every node's cost is close to its straight-line distance.
  const NodeTree& t = s.planner.tree();
  const Vec3f root = t.node(t.root()).position;
  double ratio_sum = 0;
  int n = 0;
  for (std::uint32_t i = 0; i < t.slot_count(); ++i) {
    const Node& node = t.node(NodeIndex(i));
    const float d = distance(node.position, root);
    if (!t.live(NodeIndex(i)) || d < 3.0f) continue;
    ratio_sum += node.cost_m / d;
    ++n;
  }
  ASSERT_GT(n, 100);
  EXPECT_LT(ratio_sum / n, 1.1);
}

TEST(RrtStar, RerootKeepsTheBranchWithConsistentCosts) {
  Scene s(600);
  s.init();
  Rng rng(3);
  ASSERT_EQ(s.planner.grow(rng, 500), Status::kOk);
  const NodeTree& t = s.planner.tree();
  const NodeIndex best = s.planner.best_node_near({9.0f, 9.0f, 2.0f}, 3.0f);
  ASSERT_NE(best, kNoNode);
  std::vector<NodeIndex> branch(t.capacity());
  const std::uint32_t len = s.planner.branch(best, branch.data(), t.capacity());
  ASSERT_GE(len, 4u);
  std::vector<Vec3f> positions;
  for (std::uint32_t k = 0; k < len; ++k) positions.push_back(t.node(branch[k]).position);
  NodeIndex kept = kNoNode;
  ASSERT_EQ(s.planner.reroot(branch[1], best, &kept), Status::kOk);
  EXPECT_EQ(kept, best);
  EXPECT_EQ(t.size(), len - 1);
  EXPECT_EQ(t.root(), branch[1]);
  EXPECT_EQ(s.planner.protected_node(), best);
  float cost = 0.0f;
  for (std::uint32_t k = 1; k < len; ++k) {
    const Node& n = t.node(branch[k]);
    EXPECT_EQ(n.position, positions[k]);
    if (k > 1) cost += distance(positions[k - 1], positions[k]);
    EXPECT_EQ(n.cost_m, cost);
  }
  expect_tree_valid(s.planner);
}

TEST(RrtStar, RerootCutsTheBranchAtTheFirstEdgeNowBlocked) {
  Scene s(600);
  s.init();
  Rng rng(4);
  ASSERT_EQ(s.planner.grow(rng, 500), Status::kOk);
  const NodeTree& t = s.planner.tree();
  const NodeIndex best = s.planner.best_node_near({9.0f, 9.0f, 2.0f}, 3.0f);
  ASSERT_NE(best, kNoNode);
  std::vector<NodeIndex> branch(t.capacity());
  const std::uint32_t len = s.planner.branch(best, branch.data(), t.capacity());
  ASSERT_GE(len, 5u);
  // An obstacle appears on the edge branch[3] -> branch[4].
  const Vec3f mid = (t.node(branch[3]).position + t.node(branch[4]).position) * 0.5f;
  s.map.fill_box(mid - Vec3f{0.05f, 0.05f, 0.05f}, mid + Vec3f{0.05f, 0.05f, 0.05f},
                 VoxelState::kOccupied);
  NodeIndex kept = kNoNode;
  ASSERT_EQ(s.planner.reroot(branch[1], best, &kept), Status::kOk);
  EXPECT_EQ(kept, branch[3]);
  EXPECT_EQ(t.size(), 3u);
  EXPECT_FALSE(t.live(branch[4]));
  EXPECT_EQ(s.planner.stats().reroot_cuts, 1u);
  expect_tree_valid(s.planner);
}

TEST(RrtStar, RerootRefusesANodeNotOnTheBranch) {
  Scene s(200);
  s.init();
  Rng rng(4);
  ASSERT_EQ(s.planner.grow(rng, 150), Status::kOk);
  const std::uint32_t size = s.planner.tree().size();
  const NodeIndex root = s.planner.tree().root();
  NodeIndex leaf = kNoNode;
  for (std::uint32_t i = 0; i < s.planner.tree().slot_count() && leaf == kNoNode; ++i) {
    if (s.planner.tree().node(NodeIndex(i)).first_child == kNoNode) leaf = NodeIndex(i);
  }
  ASSERT_NE(leaf, kNoNode);
  EXPECT_EQ(s.planner.reroot(leaf, root), Status::kInvalidArgument);
  EXPECT_EQ(s.planner.tree().size(), size);
}

TEST(RrtStar, FullArenaPrunesLeavesAndKeepsTheProtectedBranch) {
  Scene s(120);
  s.add_clutter(8);
  s.init();
  EdgeAudit audit{s.blocked(), {}};
  Rng rng(8);
  ASSERT_EQ(s.planner.grow_to(rng, 120, 5000), Status::kOk);
  ASSERT_TRUE(s.planner.tree().full());
  const NodeIndex best = s.planner.best_node_near({9.0f, 9.0f, 2.0f}, 20.0f);
  ASSERT_EQ(s.planner.set_protected(best), Status::kOk);
  const Vec3f best_position = s.planner.tree().node(best).position;
  for (int it = 0; it < 800; ++it) {
    ASSERT_EQ(s.planner.iterate(rng), Status::kOk);
    expect_tree_valid(s.planner);
    audit.check(s.planner, s);
    ASSERT_TRUE(s.planner.tree().live(best));
    ASSERT_EQ(s.planner.tree().node(best).position, best_position);
    if (HasFailure()) return;
  }
  EXPECT_EQ(s.planner.tree().size(), 120u);
  EXPECT_GT(s.planner.stats().leaves_pruned, 100u);
  EXPECT_EQ(s.planner.stats().capacity_failures, 0u);
}

TEST(RrtStar, NodesStayInsideTheSamplingBoxAroundTheRoot) {
  Scene s(300);
  s.config.sampling_half_extents_m = {2.0f, 1.5f, 0.5f};
  s.init();
  Rng rng(6);
  ASSERT_EQ(s.planner.grow(rng, 300), Status::kOk);
  const NodeTree& t = s.planner.tree();
  ASSERT_GT(t.size(), 100u);
  for (std::uint32_t i = 0; i < t.slot_count(); ++i) {
    const Vec3f p = t.node(NodeIndex(i)).position;
    EXPECT_LE(p.x, 3.0f);
    EXPECT_LE(p.y, 2.5f);
    EXPECT_LE(p.z, 1.5f);
    EXPECT_GE(p.z, 0.5f);
  }
}

TEST(RrtStar, NeighbourCapBoundsTheWorkAndKeepsTheTreeValid) {
  Scene s(600, 3);
  s.init();
  Rng rng(12);
  for (int it = 0; it < 500; ++it) ASSERT_EQ(s.planner.iterate(rng), Status::kOk);
  expect_tree_valid(s.planner);
  EXPECT_GT(s.planner.stats().neighbours_truncated, 0u);
  // Per iteration: one steer check plus at most max_neighbours + 1 more.
  EXPECT_LE(s.planner.stats().edges_checked, 500u * (1u + 2u * 4u));
}

void expect_path_found(Scene& s, std::uint64_t seed) {
  Rng rng(seed);
  GoalQuery q;
  q.goal = {9.0f, 9.0f, 2.0f};
  q.max_iterations = 4000;
  q.sampling_margin_m = 2.0f;
  NodeIndex reached = kNoNode;
  ASSERT_EQ(s.planner.find_path(q, rng, &reached), Status::kOk);
  const NodeTree& t = s.planner.tree();
  EXPECT_LE(distance(t.node(reached).position, q.goal), q.tolerance_m);
  std::vector<NodeIndex> branch(t.capacity());
  const std::uint32_t len = s.planner.branch(reached, branch.data(), t.capacity());
  ASSERT_GE(len, 2u);
  EXPECT_EQ(branch[0], t.root());
  const auto blocked = s.blocked();
  for (std::uint32_t k = 1; k < len; ++k) {
    EXPECT_FALSE(test::brute_force_edge_hits(s.checker_config.body, 0.0, blocked, kRes,
                                             t.node(branch[k - 1]).position,
                                             t.node(branch[k]).position, 0.01));
  }
}

TEST(RrtStar, FindsPathToGoalInOpenScene) {
  Scene s(2000);
  s.init();
  expect_path_found(s, 21);
}

TEST(RrtStar, FindsPathToGoalThroughADoorInClutter) {
  Scene s(4000);
  s.add_clutter(22);
  s.init();
  expect_path_found(s, 22);
}

TEST(RrtStar, ReportsNoPathOutOfASealedBox) {
  Scene s(600);
  // A closed shell around the start.
  s.map.fill_box({0.0f, 0.0f, 0.0f}, {2.6f, 2.6f, 2.6f}, VoxelState::kOccupied);
  s.map.fill_box({0.2f, 0.2f, 0.2f}, {2.4f, 2.4f, 2.4f}, VoxelState::kFree);
  s.init();
  Rng rng(23);
  GoalQuery q;
  q.goal = {9.0f, 9.0f, 2.0f};
  q.max_iterations = 500;
  NodeIndex reached = 7;
  EXPECT_EQ(s.planner.find_path(q, rng, &reached), Status::kNotFound);
  EXPECT_EQ(reached, kNoNode);
  for (std::uint32_t i = 0; i < s.planner.tree().slot_count(); ++i) {
    const Vec3f p = s.planner.tree().node(NodeIndex(i)).position;
    EXPECT_LT(p.x, 2.4f);
    EXPECT_LT(p.y, 2.4f);
  }
}

TEST(RrtStar, GoalOutsideBoundsIsRefused) {
  Scene s(100);
  s.init();
  Rng rng(1);
  GoalQuery q;
  q.goal = {20.0f, 1.0f, 1.0f};
  EXPECT_EQ(s.planner.find_path(q, rng, nullptr), Status::kOutOfBounds);
  q.goal = {NAN, 1.0f, 1.0f};
  EXPECT_EQ(s.planner.find_path(q, rng, nullptr), Status::kInvalidArgument);
}

TEST(RrtStar, NoAllocationAfterInit) {
  Scene s(300);
  s.add_clutter(30);
  s.init();
  Rng rng(30);
  std::size_t allocations = 0;
  {
    test::AllocationScope scope;
    ASSERT_EQ(s.planner.grow(rng, 600), Status::kOk);  // fills the arena, then prunes
    const NodeIndex best = s.planner.best_node_near({9.0f, 9.0f, 2.0f}, 20.0f);
    NodeIndex branch[300];
    const std::uint32_t len = s.planner.branch(best, branch, 300);
    NodeIndex kept = kNoNode;
    if (len >= 2) s.planner.reroot(branch[1], best, &kept);
    GoalQuery q;
    q.goal = {1.0f, 1.0f, 1.0f};
    NodeIndex home = kNoNode;
    s.planner.find_path(q, rng, &home);
    allocations = scope.count();
  }
  EXPECT_GT(s.planner.stats().leaves_pruned, 0u);
  EXPECT_EQ(allocations, 0u);
}

TEST(RrtStar, SameSeedGivesTheSameTree) {
  Scene a(500), b(500);
  a.add_clutter(40);
  b.add_clutter(40);
  a.init();
  b.init();
  Rng ra(77), rb(77);
  ASSERT_EQ(a.planner.grow(ra, 700), Status::kOk);
  ASSERT_EQ(b.planner.grow(rb, 700), Status::kOk);
  const NodeTree& ta = a.planner.tree();
  const NodeTree& tb = b.planner.tree();
  ASSERT_EQ(ta.slot_count(), tb.slot_count());
  ASSERT_EQ(ta.size(), tb.size());
  for (std::uint32_t i = 0; i < ta.slot_count(); ++i) {
    const Node& x = ta.node(NodeIndex(i));
    const Node& y = tb.node(NodeIndex(i));
    EXPECT_EQ(x.position, y.position) << i;
    EXPECT_EQ(x.parent, y.parent) << i;
    EXPECT_EQ(x.cost_m, y.cost_m) << i;
    EXPECT_EQ(x.first_child, y.first_child) << i;
    EXPECT_EQ(x.next_sibling, y.next_sibling) << i;
    EXPECT_EQ(x.flags, y.flags) << i;
  }
  EXPECT_EQ(ra.state(), rb.state());
  // The fingerprint is printed so that runs on different targets (host, aarch64 under qemu)
  // can be compared by eye; the issue asks for the same tree on both.
  std::uint32_t crc = 0;
  for (std::uint32_t i = 0; i < ta.slot_count(); ++i) {
    const Node& x = ta.node(NodeIndex(i));
    crc = crc32(&x.position, sizeof(x.position), crc);
    crc = crc32(&x.cost_m, sizeof(x.cost_m), crc);
    crc = crc32(&x.parent, sizeof(x.parent), crc);
  }
  std::printf("tree fingerprint (crc32 of positions, costs, parents): %08x\n", unsigned(crc));
}

TEST(RrtStar, InitRefusesBadConfigAndSmallArena) {
  Scene s(100);
  ASSERT_EQ(s.checker.init(s.checker_config, &s.map), Status::kOk);
  std::vector<std::uint8_t> buffer(RrtStar::required_bytes(s.config));
  PlannerConfig bad = s.config;
  bad.grid_buckets = 1000;
  MemoryArena arena(buffer.data(), buffer.size());
  EXPECT_EQ(s.planner.init(bad, arena, &s.checker), Status::kInvalidArgument);
  bad = s.config;
  bad.extension_range_m = NAN;
  EXPECT_EQ(s.planner.init(bad, arena, &s.checker), Status::kInvalidArgument);
  EXPECT_EQ(s.planner.init(s.config, arena, nullptr), Status::kInvalidArgument);
  MemoryArena small(buffer.data(), buffer.size() / 2);
  EXPECT_EQ(s.planner.init(s.config, small, &s.checker), Status::kCapacity);
}

TEST(RrtStar, CallsBeforeInitReportNotInitialised) {
  RrtStar planner;
  Rng rng(1);
  EXPECT_EQ(planner.iterate(rng), Status::kNotInitialised);
  EXPECT_EQ(planner.reset({0, 0, 0}), Status::kNotInitialised);
  EXPECT_EQ(planner.find_path(GoalQuery{}, rng, nullptr), Status::kNotInitialised);
}

TEST(RrtStar, RootOutsideBoundsIsRefused) {
  Scene s(100);
  s.init();
  EXPECT_EQ(s.planner.reset({-5.0f, 1.0f, 1.0f}), Status::kOutOfBounds);
  EXPECT_EQ(s.planner.reset({NAN, 1.0f, 1.0f}), Status::kInvalidArgument);
  EXPECT_EQ(s.planner.tree().size(), 1u);
}

TEST(RrtStar, ExplorerDataIsStoredPerNode) {
  Scene s(100);
  s.init();
  Rng rng(2);
  NodeIndex added = kNoNode;
  while (added == kNoNode) ASSERT_EQ(s.planner.iterate(rng, &added), Status::kOk);
  EXPECT_EQ(s.planner.tree().node(added).flags & Node::kGainCached, 0);
  ASSERT_EQ(s.planner.set_gain(added, 4.5f), Status::kOk);
  ASSERT_EQ(s.planner.set_score(added, 2.0f), Status::kOk);
  ASSERT_EQ(s.planner.set_yaw(added, 1.0f), Status::kOk);
  const Node& n = s.planner.tree().node(added);
  EXPECT_EQ(n.gain, 4.5f);
  EXPECT_EQ(n.score, 2.0f);
  EXPECT_EQ(n.yaw_rad, 1.0f);
  EXPECT_NE(n.flags & Node::kGainCached, 0);
  EXPECT_EQ(s.planner.set_gain(kNoNode, 1.0f), Status::kInvalidArgument);
}

}  // namespace
}  // namespace revisit::plan

namespace revisit::plan {
namespace {

TEST(RrtStar, StepwiseGoalSearchGivesTheSameResultAsFindPath) {
  Scene a(2000), b(2000);
  a.add_clutter(50);
  b.add_clutter(50);
  a.init();
  b.init();
  GoalQuery q;
  q.goal = {9.0f, 9.0f, 2.0f};
  q.max_iterations = 1500;
  q.stop_at_first = false;
  Rng ra(50), rb(50);
  NodeIndex whole = kNoNode, stepped = kNoNode;
  ASSERT_EQ(a.planner.find_path(q, ra, &whole), Status::kOk);
  ASSERT_EQ(b.planner.begin_goal_search(q), Status::kOk);
  std::uint32_t steps = 0;
  while (b.planner.goal_search_step(rb) == Status::kOk) ++steps;
  ASSERT_EQ(b.planner.finish_goal_search(&stepped), Status::kOk);
  EXPECT_EQ(steps, q.max_iterations);
  EXPECT_EQ(whole, stepped);
  EXPECT_EQ(a.planner.tree().node(whole).cost_m, b.planner.tree().node(stepped).cost_m);
}

TEST(RrtStar, GoalSearchStepWithoutBeginIsAWrongState) {
  Scene s(100);
  s.init();
  Rng rng(1);
  EXPECT_EQ(s.planner.goal_search_step(rng), Status::kWrongState);
  EXPECT_EQ(s.planner.finish_goal_search(nullptr), Status::kWrongState);
}

TEST(RrtStar, LongerGoalSearchNeverLengthensThePath) {
  Scene s(4000);
  s.add_clutter(51);
  s.init();
  GoalQuery q;
  q.goal = {9.0f, 9.0f, 2.0f};
  q.max_iterations = 3000;
  Rng rng(51);
  NodeIndex first = kNoNode;
  ASSERT_EQ(s.planner.find_path(q, rng, &first), Status::kOk);
  const float first_cost = s.planner.tree().node(first).cost_m;
  q.stop_at_first = false;
  q.max_iterations = 2000;
  NodeIndex better = kNoNode;
  ASSERT_EQ(s.planner.find_path(q, rng, &better), Status::kOk);
  EXPECT_LE(s.planner.tree().node(better).cost_m, first_cost);
}

}  // namespace
}  // namespace revisit::plan

namespace revisit::plan {
namespace {

// Two trees grown from the same seed are the same node for node.
void expect_same_tree(const NodeTree& a, const NodeTree& b) {
  ASSERT_EQ(a.slot_count(), b.slot_count());
  for (std::uint32_t i = 0; i < a.slot_count(); ++i) {
    EXPECT_EQ(a.node(NodeIndex(i)).position, b.node(NodeIndex(i)).position) << i;
    EXPECT_EQ(a.node(NodeIndex(i)).parent, b.node(NodeIndex(i)).parent) << i;
    EXPECT_EQ(a.node(NodeIndex(i)).cost_m, b.node(NodeIndex(i)).cost_m) << i;
  }
}

// The eight-lane and the portable scan passes compute the same distances bit for bit.
TEST(RrtStar, WideAndPortableScansGrowTheSameTree) {
  Scene wide(1500), portable(1500);
  portable.config.grid_wide_scans = false;
  wide.add_clutter(60);
  portable.add_clutter(60);
  wide.init();
  portable.init();
  ASSERT_FALSE(portable.planner.grid().wide_scans());
  Rng ra(61), rb(61);
  ASSERT_EQ(wide.planner.grow(ra, 1400), Status::kOk);
  ASSERT_EQ(portable.planner.grow(rb, 1400), Status::kOk);
  expect_same_tree(wide.planner.tree(), portable.planner.tree());
}

// The grid's two modes answer every query identically (same sets, same order), so the trees
// they grow must be identical too.
TEST(RrtStar, HashedAndDenseGridsGrowTheSameTree) {
  Scene dense(1500), hashed(1500);
  dense.config.grid_buckets = 4096;  // holds every cell of the bounds: dense
  hashed.config.grid_buckets = 64;   // far fewer buckets than cells: hashed, heavily aliased
  dense.config.grid_cells_per_radius = hashed.config.grid_cells_per_radius = 2;
  dense.add_clutter(60);
  hashed.add_clutter(60);
  dense.init();
  hashed.init();
  ASSERT_TRUE(dense.planner.grid().dense());
  ASSERT_FALSE(hashed.planner.grid().dense());
  Rng ra(60), rb(60);
  ASSERT_EQ(dense.planner.grow(ra, 1400), Status::kOk);
  ASSERT_EQ(hashed.planner.grow(rb, 1400), Status::kOk);
  ASSERT_GT(dense.planner.tree().size(), 600u);  // large enough for the cell search, not only scans
  expect_same_tree(dense.planner.tree(), hashed.planner.tree());
}

}  // namespace
}  // namespace revisit::plan

namespace revisit::plan {
namespace {

// A random mix of every mutating operation (growth into a full arena with pruning, goal
// searches, re-rooting, obstacles appearing followed by re-rooting); after each one the tree's
// invariants hold and every edge passes the brute-force collision check against the map as it
// is now.
TEST(RrtStar, RandomMixOfOperationsKeepsTheTreeValid) {
  Scene s(100);
  s.add_clutter(70);
  s.init();
  Rng rng(70);
  EdgeAudit audit{s.blocked(), {}};
  std::vector<NodeIndex> branch(100);
  int reroots = 0, obstacles = 0, searches = 0;
  for (int round = 0; round < 80; ++round) {
    const std::uint32_t op = rng.below(5);
    if (op <= 1) {
      ASSERT_EQ(s.planner.grow(rng, 150), Status::kOk);
    } else if (op == 2) {
      GoalQuery q;
      q.goal = {rng.uniform(0.5f, 9.5f), rng.uniform(0.5f, 9.5f), rng.uniform(0.5f, 2.5f)};
      q.max_iterations = 60;
      q.stop_at_first = rng.below(2) == 0;
      const Status st = s.planner.find_path(q, rng, nullptr);
      ASSERT_TRUE(st == Status::kOk || st == Status::kNotFound);
      ++searches;
    } else {
      if (op == 4) {  // an obstacle appears somewhere (not on the root), then we must re-root
        const Vec3f root = s.planner.tree().node(s.planner.tree().root()).position;
        const Vec3f c{rng.uniform(0.5f, 9.5f), rng.uniform(0.5f, 9.5f), rng.uniform(0.5f, 2.5f)};
        if (distance(c, root) > 1.0f) {
          s.map.fill_box(c - Vec3f{0.2f, 0.2f, 0.2f}, c + Vec3f{0.2f, 0.2f, 0.2f},
                         VoxelState::kOccupied);
          audit = EdgeAudit{s.blocked(), {}};
          ++obstacles;
        }
      }
      const NodeTree& t = s.planner.tree();
      NodeIndex pick = kNoNode;
      for (std::uint32_t tries = 0; tries < 50 && pick == kNoNode; ++tries) {
        const auto i = static_cast<NodeIndex>(rng.below(t.slot_count()));
        if (t.live(i)) pick = i;
      }
      if (pick == kNoNode) pick = t.root();
      const std::uint32_t len = s.planner.branch(pick, branch.data(), 100);
      ASSERT_GE(len, 1u);
      ASSERT_EQ(s.planner.reroot(branch[len >= 2 ? 1 : 0], pick), Status::kOk);
      ++reroots;
    }
    expect_tree_valid(s.planner);
    audit.check(s.planner, s);
    if (HasFailure()) return;
  }
  EXPECT_GT(reroots, 5);
  EXPECT_GT(obstacles, 2);
  EXPECT_GT(searches, 5);
  EXPECT_GT(s.planner.stats().leaves_pruned, 0u);
}

}  // namespace
}  // namespace revisit::plan
