#include <gtest/gtest.h>

#include <vector>

#include "core/plan/node_tree.hpp"

namespace revisit::plan {
namespace {

struct TreeFixture : ::testing::Test {
  void SetUp() override {
    MemoryArena arena(buffer.data(), buffer.size());
    ASSERT_EQ(tree.init(16, arena), Status::kOk);
    ASSERT_EQ(tree.reset({0, 0, 0}, 0.0f), Status::kOk);
  }
  std::vector<std::uint8_t> buffer = std::vector<std::uint8_t>(NodeTree::required_bytes(16));
  NodeTree tree;
};

TEST_F(TreeFixture, LeafCostIsParentCostPlusEdgeLength) {
  const NodeIndex a = tree.add_leaf(tree.root(), {3, 0, 0});
  const NodeIndex b = tree.add_leaf(a, {3, 4, 0});
  EXPECT_FLOAT_EQ(tree.node(a).cost_m, 3.0f);
  EXPECT_FLOAT_EQ(tree.node(b).edge_m, 4.0f);
  EXPECT_FLOAT_EQ(tree.node(b).cost_m, 7.0f);
  EXPECT_EQ(tree.node(b).parent, a);
  EXPECT_EQ(tree.node(a).first_child, b);
}

TEST_F(TreeFixture, FullArenaRefusesNewLeaf) {
  for (int i = 1; i < 16; ++i) ASSERT_NE(tree.add_leaf(tree.root(), {float(i), 0, 0}), kNoNode);
  EXPECT_TRUE(tree.full());
  EXPECT_EQ(tree.add_leaf(tree.root(), {0, 1, 0}), kNoNode);
  EXPECT_EQ(tree.size(), 16u);
}

TEST_F(TreeFixture, RemovedLeafSlotIsReused) {
  const NodeIndex a = tree.add_leaf(tree.root(), {1, 0, 0});
  const NodeIndex b = tree.add_leaf(tree.root(), {2, 0, 0});
  ASSERT_EQ(tree.remove_leaf(a), Status::kOk);
  EXPECT_FALSE(tree.live(a));
  EXPECT_EQ(tree.node(tree.root()).first_child, b);
  EXPECT_EQ(tree.add_leaf(b, {3, 0, 0}), a);
}

TEST_F(TreeFixture, RemoveLeafRefusesRootAndInnerNodes) {
  const NodeIndex a = tree.add_leaf(tree.root(), {1, 0, 0});
  tree.add_leaf(a, {2, 0, 0});
  EXPECT_EQ(tree.remove_leaf(a), Status::kInvalidArgument);
  EXPECT_EQ(tree.remove_leaf(tree.root()), Status::kInvalidArgument);
  EXPECT_EQ(tree.size(), 3u);
}

TEST_F(TreeFixture, ReparentUpdatesCostsOfTheWholeSubtree) {
  const NodeIndex far = tree.add_leaf(tree.root(), {0, 10, 0});
  const NodeIndex a = tree.add_leaf(far, {1, 0, 0});
  const NodeIndex b = tree.add_leaf(a, {2, 0, 0});
  const NodeIndex c = tree.add_leaf(a, {1, 1, 0});
  ASSERT_EQ(tree.reparent(a, tree.root()), Status::kOk);
  EXPECT_FLOAT_EQ(tree.node(a).cost_m, 1.0f);
  EXPECT_FLOAT_EQ(tree.node(b).cost_m, 2.0f);
  EXPECT_FLOAT_EQ(tree.node(c).cost_m, 2.0f);
  EXPECT_EQ(tree.node(far).first_child, kNoNode);
}

TEST_F(TreeFixture, ReparentRefusesACycle) {
  const NodeIndex a = tree.add_leaf(tree.root(), {1, 0, 0});
  const NodeIndex b = tree.add_leaf(a, {2, 0, 0});
  EXPECT_EQ(tree.reparent(a, b), Status::kInvalidArgument);
  EXPECT_EQ(tree.node(b).parent, a);
  EXPECT_EQ(tree.node(a).parent, tree.root());
}

TEST_F(TreeFixture, BranchListsRootToNode) {
  const NodeIndex a = tree.add_leaf(tree.root(), {1, 0, 0});
  const NodeIndex b = tree.add_leaf(a, {2, 0, 0});
  NodeIndex out[4];
  ASSERT_EQ(tree.branch(b, out, 4), 3u);
  EXPECT_EQ(out[0], tree.root());
  EXPECT_EQ(out[1], a);
  EXPECT_EQ(out[2], b);
  EXPECT_EQ(tree.branch(b, out, 2), 0u);
}

TEST_F(TreeFixture, KeepBranchFreesEverythingElseAndRestartsCostsAtNewRoot) {
  const NodeIndex a = tree.add_leaf(tree.root(), {1, 0, 0});
  const NodeIndex b = tree.add_leaf(a, {2, 0, 0});
  const NodeIndex c = tree.add_leaf(b, {2, 2, 0});
  tree.add_leaf(a, {1, 5, 0});
  tree.add_leaf(tree.root(), {-1, 0, 0});
  tree.add_leaf(b, {3, 0, 0});
  ASSERT_EQ(tree.keep_branch(a, c), Status::kOk);
  EXPECT_EQ(tree.size(), 3u);
  EXPECT_EQ(tree.root(), a);
  EXPECT_EQ(tree.node(a).parent, kNoNode);
  EXPECT_FLOAT_EQ(tree.node(a).cost_m, 0.0f);
  EXPECT_FLOAT_EQ(tree.node(b).cost_m, 1.0f);
  EXPECT_FLOAT_EQ(tree.node(c).cost_m, 3.0f);
  EXPECT_EQ(tree.node(a).first_child, b);
  EXPECT_EQ(tree.node(b).next_sibling, kNoNode);
  EXPECT_EQ(tree.node(b).first_child, c);
}

TEST_F(TreeFixture, KeepBranchRefusesANodeOffTheBranch) {
  const NodeIndex a = tree.add_leaf(tree.root(), {1, 0, 0});
  const NodeIndex b = tree.add_leaf(tree.root(), {2, 0, 0});
  EXPECT_EQ(tree.keep_branch(a, b), Status::kInvalidArgument);
  EXPECT_EQ(tree.size(), 3u);
}

TEST_F(TreeFixture, RemoveSubtreeFreesNodeAndDescendantsOnly) {
  const NodeIndex a = tree.add_leaf(tree.root(), {1, 0, 0});
  const NodeIndex b = tree.add_leaf(a, {2, 0, 0});
  tree.add_leaf(b, {3, 0, 0});
  tree.add_leaf(a, {1, 1, 0});
  const NodeIndex other = tree.add_leaf(tree.root(), {-1, 0, 0});
  ASSERT_EQ(tree.remove_subtree(a), Status::kOk);
  EXPECT_EQ(tree.size(), 2u);
  EXPECT_TRUE(tree.live(other));
  EXPECT_EQ(tree.node(tree.root()).first_child, other);
}

TEST_F(TreeFixture, PreorderWalkVisitsEveryNodeOnceParentsFirst) {
  const NodeIndex a = tree.add_leaf(tree.root(), {1, 0, 0});
  const NodeIndex b = tree.add_leaf(a, {2, 0, 0});
  tree.add_leaf(b, {3, 0, 0});
  tree.add_leaf(a, {1, 1, 0});
  tree.add_leaf(tree.root(), {-1, 0, 0});
  std::vector<bool> seen(tree.slot_count(), false);
  std::uint32_t count = 0;
  for (NodeIndex i = tree.root(); i != kNoNode; i = tree.preorder_next(i)) {
    ASSERT_LT(count, tree.size());
    EXPECT_FALSE(seen[i]);
    if (i != tree.root()) {
      EXPECT_TRUE(seen[tree.node(i).parent]);
    }
    seen[i] = true;
    ++count;
  }
  EXPECT_EQ(count, tree.size());
}

TEST(NodeTree, InitRefusesZeroAndTooLargeCapacity) {
  std::vector<std::uint8_t> buffer(1024);
  MemoryArena arena(buffer.data(), buffer.size());
  NodeTree tree;
  EXPECT_EQ(tree.init(0, arena), Status::kInvalidArgument);
  EXPECT_EQ(tree.init(kMaxNodes + 1, arena), Status::kInvalidArgument);
  EXPECT_EQ(tree.init(1000, arena), Status::kCapacity);
  EXPECT_EQ(tree.reset({0, 0, 0}, 0.0f), Status::kNotInitialised);
}

}  // namespace
}  // namespace revisit::plan
