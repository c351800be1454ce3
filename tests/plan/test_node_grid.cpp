#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>
#include <vector>

#include "core/common/rng.hpp"
#include "core/plan/node_grid.hpp"

namespace revisit::plan {
namespace {

// Brute-force references over the live nodes.
std::vector<NodeIndex> brute_within(const NodeTree& t, const Vec3f& p, float r) {
  std::vector<NodeIndex> out;
  for (std::uint32_t i = 0; i < t.slot_count(); ++i) {
    const auto n = static_cast<NodeIndex>(i);
    if (t.live(n) && squared_norm(t.node(n).position - p) <= r * r) out.push_back(n);
  }
  return out;
}

NodeIndex brute_nearest(const NodeTree& t, const Vec3f& p) {
  NodeIndex best = kNoNode;
  float best_d2 = 0;
  for (std::uint32_t i = 0; i < t.slot_count(); ++i) {
    const auto n = static_cast<NodeIndex>(i);
    if (!t.live(n)) continue;
    const float d2 = squared_norm(t.node(n).position - p);
    if (best == kNoNode || d2 < best_d2) best = n, best_d2 = d2;
  }
  return best;
}

const Aabb kBounds{{-8, -5, -1.5f}, {8, 5, 1.5f}};

struct GridFixture : ::testing::TestWithParam<std::uint32_t> {
  void build(std::uint32_t buckets, float cell) {
    buffer.resize(NodeTree::required_bytes(2000) +
                  NodeGrid::required_bytes(2000, buckets, cell, kBounds));
    MemoryArena arena(buffer.data(), buffer.size());
    ASSERT_EQ(tree.init(2000, arena), Status::kOk);
    ASSERT_EQ(grid.init(buckets, cell, kBounds, tree, arena), Status::kOk);
    ASSERT_EQ(tree.reset({0, 0, 0}, 0), Status::kOk);
    grid.insert(tree.root());
  }
  Vec3f random_point(Rng& rng) {
    return {rng.uniform(-8, 8), rng.uniform(-5, 5), rng.uniform(-1.5f, 1.5f)};
  }
  // Random inserts (as leaves of random nodes) and removals of random leaves.
  void churn(Rng& rng, int steps) {
    for (int s = 0; s < steps; ++s) {
      const auto pick = static_cast<NodeIndex>(rng.below(tree.slot_count()));
      if (!tree.live(pick)) continue;
      if (rng.below(4) == 0 && pick != tree.root() && tree.node(pick).first_child == kNoNode) {
        grid.remove(pick);
        ASSERT_EQ(tree.remove_leaf(pick), Status::kOk);
      } else {
        const NodeIndex n = tree.add_leaf(pick, random_point(rng));
        if (n != kNoNode) grid.insert(n);
      }
    }
  }
  std::vector<std::uint8_t> buffer;
  NodeTree tree;
  NodeGrid grid;
};

// Small trees are scanned, large ones searched by cells: both must match brute force.
TEST_P(GridFixture, WithinMatchesBruteForceAfterInsertsAndRemovals) {
  build(GetParam(), 1.0f);
  Rng rng(7);
  std::vector<NodeIndex> got(2000);
  std::vector<float> d2(2000);
  for (int steps : {20, 300, 3000}) {
    churn(rng, steps);
    for (int q = 0; q < 200; ++q) {
      const Vec3f p = random_point(rng);
      const float r = rng.uniform(0.05f, 2.5f);  // up to several cells
      bool truncated = true;
      const std::uint32_t n = grid.within(p, r, got.data(), d2.data(), 2000, &truncated);
      for (std::uint32_t k = 0; k < n; ++k) {
        EXPECT_EQ(d2[k], squared_norm(tree.node(got[k]).position - p));
      }
      std::vector<NodeIndex> a(got.begin(), got.begin() + n);
      std::sort(a.begin(), a.end());
      EXPECT_EQ(a, brute_within(tree, p, r));
      EXPECT_FALSE(truncated);
    }
  }
}

TEST_P(GridFixture, NearestMatchesBruteForce) {
  build(GetParam(), 1.0f);
  Rng rng(11);
  for (int round = 0; round < 4; ++round) {
    churn(rng, 400);
    for (int q = 0; q < 200; ++q) {
      const Vec3f p = rng.below(2) ? random_point(rng) : Vec3f{rng.uniform(-30, 30), 0, 20};
      const NodeIndex got = grid.nearest(p);
      const NodeIndex want = brute_nearest(tree, p);
      ASSERT_NE(got, kNoNode);
      EXPECT_EQ(squared_norm(tree.node(got).position - p),
                squared_norm(tree.node(want).position - p));
    }
  }
}

// within() also answers nearest(): from its hits when it has any, otherwise by a search.
TEST_P(GridFixture, WithinReportsTheNearestNode) {
  build(GetParam(), 1.0f);
  Rng rng(13);
  std::vector<NodeIndex> got(2000);
  std::vector<float> d2(2000);
  for (int steps : {20, 300, 3000}) {  // scans, then cell walks
    churn(rng, steps);
    for (int q = 0; q < 200; ++q) {
      const Vec3f p = rng.below(4) != 0 ? random_point(rng) : Vec3f{rng.uniform(-30, 30), 0, 20};
      const float r = rng.uniform(0.05f, 2.5f);
      const std::uint32_t cap = rng.below(3) == 0 ? 2u : 2000u;  // sometimes truncated
      NodeIndex nearest = kNoNode;
      grid.within(p, r, got.data(), d2.data(), cap, nullptr, &nearest);
      EXPECT_EQ(nearest, grid.nearest(p));
      const NodeIndex want = brute_nearest(tree, p);
      ASSERT_NE(nearest, kNoNode);
      EXPECT_EQ(squared_norm(tree.node(nearest).position - p),
                squared_norm(tree.node(want).position - p));
    }
  }
}

// Every cell holding one node and a few cells holding many: the block pool taken at init
// suffices, every node is found, and removing all nodes returns every block.
TEST_P(GridFixture, BlockPoolCoversTheWorstCase) {
  build(GetParam(), 1.0f);
  for (float x = -7.5f; x < 8.0f && !tree.full(); x += 1.0f) {
    for (float y = -4.5f; y < 5.0f && !tree.full(); y += 1.0f) {
      for (float z = -1.0f; z < 1.5f && !tree.full(); z += 1.0f) {
        grid.insert(tree.add_leaf(tree.root(), {x, y, z}));
      }
    }
  }
  Rng rng(3);
  while (!tree.full()) {  // the rest piles into a few cells
    const Vec3f p{rng.uniform(0.0f, 2.0f), rng.uniform(0.0f, 1.0f), rng.uniform(0.0f, 1.0f)};
    grid.insert(tree.add_leaf(tree.root(), p));
  }
  EXPECT_LE(grid.blocks_in_use(), grid.block_capacity());
  std::vector<NodeIndex> got(2000);
  for (std::uint32_t i = 0; i < tree.slot_count(); ++i) {
    const Vec3f p = tree.node(NodeIndex(i)).position;
    const std::uint32_t n = grid.within(p, 0.0f, got.data(), nullptr, 2000);
    EXPECT_NE(std::find(got.begin(), got.begin() + n, NodeIndex(i)), got.begin() + n) << i;
  }
  for (std::uint32_t i = 0; i < tree.slot_count(); ++i) {
    if (NodeIndex(i) != tree.root()) grid.remove(NodeIndex(i));
  }
  EXPECT_EQ(grid.blocks_in_use(), 1u);  // the root's
}

TEST_P(GridFixture, InsertingTwiceOrRemovingTwiceChangesNothing) {
  build(GetParam(), 1.0f);
  const NodeIndex a = tree.add_leaf(tree.root(), {1.0f, 1.0f, 0.0f});
  grid.insert(a);
  grid.insert(a);
  NodeIndex out[8];
  EXPECT_EQ(grid.within({1.0f, 1.0f, 0.0f}, 0.1f, out, nullptr, 8), 1u);
  grid.remove(a);
  grid.remove(a);
  EXPECT_EQ(grid.within({1.0f, 1.0f, 0.0f}, 0.1f, out, nullptr, 8), 0u);
  EXPECT_EQ(grid.within({0.0f, 0.0f, 0.0f}, 0.1f, out, nullptr, 8), 1u);  // the root stays
  EXPECT_EQ(grid.blocks_in_use(), 1u);
}

TEST_P(GridFixture, WithinANegativeOrNanRadiusFindsNothingButStillTheNearest) {
  build(GetParam(), 1.0f);
  grid.insert(tree.add_leaf(tree.root(), {0.5f, 0.0f, 0.0f}));
  NodeIndex out[8];
  float d2[8];
  for (const float r : {-1.0f, NAN}) {
    NodeIndex nearest = kNoNode;
    EXPECT_EQ(grid.within({0.4f, 0.0f, 0.0f}, r, out, d2, 8, nullptr, &nearest), 0u);
    EXPECT_EQ(nearest, grid.nearest({0.4f, 0.0f, 0.0f}));
  }
}

// 1 and 64 buckets: hashed, cells alias; 4096: one bucket per cell of the bounds (dense).
INSTANTIATE_TEST_SUITE_P(BucketCounts, GridFixture, ::testing::Values(1u, 64u, 4096u));

TEST_P(GridFixture, DenseModeIsUsedWhenTheBoundsFitTheBuckets) {
  build(GetParam(), 1.0f);
  EXPECT_EQ(grid.dense(), GetParam() >= 17u * 11u * 4u);
}

TEST(NodeGrid, WithinStopsAtCapacityAndSaysSo) {
  std::vector<std::uint8_t> buffer(NodeTree::required_bytes(64) +
                                   NodeGrid::required_bytes(64, 64, 1.0f, kBounds));
  MemoryArena arena(buffer.data(), buffer.size());
  NodeTree tree;
  NodeGrid grid;
  ASSERT_EQ(tree.init(64, arena), Status::kOk);
  ASSERT_EQ(grid.init(64, 1.0f, kBounds, tree, arena), Status::kOk);
  ASSERT_EQ(tree.reset({0, 0, 0}, 0), Status::kOk);
  grid.insert(tree.root());
  for (int i = 0; i < 20; ++i) grid.insert(tree.add_leaf(tree.root(), {0.01f * i, 0, 0}));
  NodeIndex out[8];
  bool truncated = false;
  EXPECT_EQ(grid.within({0, 0, 0}, 0.5f, out, nullptr, 8, &truncated), 8u);
  EXPECT_TRUE(truncated);
}

TEST(NodeGrid, InitRefusesBucketCountThatIsNotAPowerOfTwo) {
  std::vector<std::uint8_t> buffer(4096);
  MemoryArena arena(buffer.data(), buffer.size());
  NodeTree tree;
  NodeGrid grid;
  ASSERT_EQ(tree.init(8, arena), Status::kOk);
  EXPECT_EQ(grid.init(100, 1.0f, kBounds, tree, arena), Status::kInvalidArgument);
  EXPECT_EQ(grid.init(64, 0.0f, kBounds, tree, arena), Status::kInvalidArgument);
  EXPECT_EQ(grid.init(64, 1.0e-3f, {{-1e5f, 0, 0}, {0, 1, 1}}, tree, arena),
            Status::kInvalidArgument);
}

}  // namespace
}  // namespace revisit::plan
