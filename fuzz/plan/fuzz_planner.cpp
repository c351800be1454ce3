// fuzz_planner: bytes -> a small voxel world (16 x 16 x 8 cells of free/occupied/unknown), a
// robot body, planner parameters, and a script of resets, iterations, re-rootings, goal searches
// and protected nodes. After every call the tree's invariants hold (links, costs exact, bounds,
// every edge collision-free per the checker, protected node alive), no iteration makes more edge
// checks than its bound, and the neighbour grid's nearest() equals a brute-force nearest.
#include <fuzzer/FuzzedDataProvider.h>

#include <cmath>
#include <cstdio>
#include <cstdlib>
#include <string>
#include <vector>

#include "core/common/memory_arena.hpp"
#include "core/common/rng.hpp"
#include "core/map/map_types.hpp"
#include "core/plan/map_edge_checker.hpp"
#include "core/plan/rrt_star.hpp"

namespace {

using namespace revisit;
using namespace revisit::plan;

[[noreturn]] void fail(const char* what, const std::string& detail = "") {
  std::fprintf(stderr, "fuzz_planner: %s %s\n", what, detail.c_str());
  std::abort();
}

// A hand-built map: cells [0,16) x [0,16) x [0,8) from the input, everything else `outside`.
class GridWorld final : public map::OccupancyQuery {
 public:
  static constexpr int kX = 16, kY = 16, kZ = 8;
  float res = 0.25f;
  map::VoxelState outside = map::VoxelState::kFree;
  std::uint8_t cells[kX * kY * kZ] = {};
  float resolution_m() const override { return res; }
  map::VoxelState state(const map::VoxelKey& k) const override {
    if (k.x < 0 || k.y < 0 || k.z < 0 || k.x >= kX || k.y >= kY || k.z >= kZ) return outside;
    return static_cast<map::VoxelState>(cells[k.x + kX * (k.y + kY * k.z)] % 3);
  }
};

float dist(const Vec3f& a, const Vec3f& b) {
  const float dx = a.x - b.x, dy = a.y - b.y, dz = a.z - b.z;
  return std::sqrt(dx * dx + dy * dy + dz * dz);
}

void check_tree(const RrtStar& p, EdgeChecker& checker) {
  const NodeTree& t = p.tree();
  const Aabb& bounds = p.config().bounds;
  std::uint32_t live = 0;
  for (NodeIndex i = 0; i < t.slot_count(); ++i) {
    if (!t.live(i)) continue;
    ++live;
    const Node& n = t.node(i);
    if (!bounds.contains(n.position)) fail("node outside the bounds");
    std::uint32_t children = 0;
    for (NodeIndex c = n.first_child; c != kNoNode; c = t.node(c).next_sibling) {
      if (!t.live(c) || t.node(c).parent != i) fail("child list inconsistent");
      if (++children > t.size()) fail("child list loops");
    }
    if (i == t.root()) {
      if (n.parent != kNoNode || n.cost_m != 0.0f) fail("root has a parent or a cost");
      continue;
    }
    if (n.parent == kNoNode || !t.live(n.parent)) fail("a live node without a live parent");
    const Node& parent = t.node(n.parent);
    if (n.cost_m != parent.cost_m + n.edge_m) fail("cost != parent cost + edge");
    const float d = dist(parent.position, n.position);
    if (!(std::fabs(n.edge_m - d) <= 1e-5f * (1.0f + d))) fail("edge length != distance");
    std::uint32_t steps = 0;
    for (NodeIndex a = i; a != t.root(); a = t.node(a).parent) {
      if (++steps > t.size()) fail("a parent chain does not reach the root");
    }
    if (!checker.edge_free(parent.position, n.position)) fail("an edge of the tree is blocked");
  }
  if (live != t.size()) fail("size != live nodes");
  if (p.protected_node() != kNoNode && !t.live(p.protected_node())) fail("protected node freed");
  // The neighbour grid against brute force.
  if (t.root() != kNoNode) {
    const Vec3f q = t.node(t.root()).position + Vec3f{0.37f, -0.21f, 0.05f};
    NodeIndex best = kNoNode;
    float best_d2 = 0.0f;
    for (NodeIndex i = 0; i < t.slot_count(); ++i) {
      if (!t.live(i)) continue;
      const Vec3f v = t.node(i).position - q;
      const float d2 = v.x * v.x + v.y * v.y + v.z * v.z;
      if (best == kNoNode || d2 < best_d2) best = i, best_d2 = d2;
    }
    const NodeIndex got = p.grid().nearest(q);
    if (got == kNoNode || !t.live(got)) fail("nearest() found no live node");
    const Vec3f v = t.node(got).position - q;
    if (v.x * v.x + v.y * v.y + v.z * v.z != best_d2) fail("nearest() is not the nearest");
  }
}

// Invalid lengths only on inputs that ask for them (one in four), so most inputs reach the
// planner with a valid config.
bool g_invalid_lengths = false;

float pick_length(FuzzedDataProvider& d, float lo, float hi) {
  if (!g_invalid_lengths) return d.ConsumeFloatingPointInRange<float>(lo, hi);
  switch (d.ConsumeIntegralInRange<int>(0, 7)) {
    case 0:
      return 0.0f;
    case 1:
      return -1.0f;
    case 2:
      return NAN;
    default:
      return d.ConsumeFloatingPointInRange<float>(lo, hi);
  }
}

Vec3f pick_point(FuzzedDataProvider& d) {
  return {d.ConsumeFloatingPointInRange<float>(-1.0f, 5.0f),
          d.ConsumeFloatingPointInRange<float>(-1.0f, 5.0f),
          d.ConsumeFloatingPointInRange<float>(-0.5f, 2.5f)};
}

}  // namespace

extern "C" int LLVMFuzzerTestOneInput(const std::uint8_t* data, std::size_t size) {
  FuzzedDataProvider d(data, size);
  g_invalid_lengths = d.ConsumeIntegralInRange<int>(0, 3) == 0;
  GridWorld world;
  world.res = d.ConsumeBool() ? 0.25f : d.ConsumeFloatingPointInRange<float>(0.1f, 0.5f);
  world.outside = static_cast<map::VoxelState>(d.ConsumeIntegralInRange<int>(0, 2));
  // Mostly free cells: occupied and unknown ones from the input.
  for (std::uint8_t& c : world.cells) c = 1;
  const int obstacles = d.ConsumeIntegralInRange<int>(0, 200);
  for (int i = 0; i < obstacles; ++i) {
    world.cells[d.ConsumeIntegralInRange<int>(0, sizeof(world.cells) - 1)] =
        d.ConsumeBool() ? 2 : 0;
  }

  MapCheckerConfig cc;
  cc.body.shape = static_cast<BodyConfig::Shape>(d.ConsumeIntegralInRange<int>(0, 2));
  cc.body.radius_m = pick_length(d, 0.01f, 0.4f);
  cc.body.half_height_m = pick_length(d, 0.01f, 0.4f);
  cc.body.half_extents_m = {pick_length(d, 0.01f, 0.4f), pick_length(d, 0.01f, 0.4f),
                            pick_length(d, 0.01f, 0.4f)};
  cc.unknown_traversable = d.ConsumeBool();
  MapEdgeChecker checker;
  if (checker.init(cc, &world) != Status::kOk) return 0;

  PlannerConfig pc;
  pc.capacity = d.ConsumeIntegralInRange<std::uint32_t>(0, 48);
  const Vec3f lo{d.ConsumeFloatingPointInRange<float>(-1.0f, 1.0f),
                 d.ConsumeFloatingPointInRange<float>(-1.0f, 1.0f),
                 d.ConsumeFloatingPointInRange<float>(-0.5f, 0.5f)};
  pc.bounds = {lo, lo + Vec3f{pick_length(d, 0.2f, 5.0f), pick_length(d, 0.2f, 5.0f),
                              pick_length(d, 0.2f, 2.0f)}};
  pc.sampling_shape =
      d.ConsumeBool() ? PlannerConfig::SamplingShape::kBox : PlannerConfig::SamplingShape::kSphere;
  pc.sampling_half_extents_m = {pick_length(d, 0.1f, 3.0f), pick_length(d, 0.1f, 3.0f),
                                pick_length(d, 0.1f, 2.0f)};
  pc.sampling_radius_m = pick_length(d, 0.1f, 3.0f);
  pc.sphere_sample_attempts = d.ConsumeIntegralInRange<std::uint32_t>(0, 20);
  pc.extension_range_m = pick_length(d, 0.05f, 2.0f);
  pc.connection_radius_m = pick_length(d, 0.05f, 2.0f);
  pc.max_neighbours = d.ConsumeIntegralInRange<std::uint32_t>(0, 12);
  pc.grid_buckets = 1u << d.ConsumeIntegralInRange<int>(0, 10);
  if (d.ConsumeIntegralInRange<int>(0, 15) == 0) pc.grid_buckets += 1;  // not a power of two
  pc.grid_cells_per_radius = d.ConsumeIntegralInRange<std::uint32_t>(0, 9);
  pc.min_rewire_gain_m = d.ConsumeBool() ? 1e-5f : pick_length(d, 0.0f, 0.5f);
  pc.min_step_m = d.ConsumeBool() ? 1e-4f : pick_length(d, 0.0f, 0.5f);

  const bool valid = RrtStar::config_valid(pc);
  static std::vector<std::uint8_t> buffer;
  const std::size_t need = valid ? RrtStar::required_bytes(pc) : 0;
  if (buffer.size() < need + 64) buffer.resize(need + 64);
  MemoryArena arena(buffer.data(), buffer.size());
  RrtStar planner;
  const Status init = planner.init(pc, arena, &checker);
  if (valid != (init == Status::kOk)) fail("init disagrees with config_valid:", status_name(init));
  if (init != Status::kOk) return 0;
  if (std::getenv("FUZZ_PLANNER_TRACE") != nullptr) std::fprintf(stderr, "planner initialised\n");
  // Before a reset there is no tree to grow.
  Rng rng(d.ConsumeIntegral<std::uint64_t>());
  if (planner.iterate(rng) != Status::kNotInitialised) fail("iterate before reset");

  std::vector<NodeIndex> branch(pc.capacity);
  for (int op = 0; op < 40 && d.remaining_bytes() > 0; ++op) {
    const NodeTree& t = planner.tree();
    switch (d.ConsumeIntegralInRange<int>(0, 7)) {
      case 0: {
        const Vec3f root = pick_point(d);
        const Status s = planner.reset(root);
        if ((s == Status::kOk) != pc.bounds.contains(root)) fail("reset vs bounds");
        break;
      }
      case 1:
      case 2: {
        const std::uint32_t n = d.ConsumeIntegralInRange<std::uint32_t>(1, 20);
        for (std::uint32_t i = 0; i < n; ++i) {
          const std::uint64_t checks = planner.stats().edges_checked;
          const Status s = planner.iterate(rng);
          if (s != Status::kOk && s != Status::kCapacity && s != Status::kNotInitialised) {
            fail("iterate:", status_name(s));
          }
          if (planner.stats().edges_checked - checks > 2u * pc.max_neighbours + 1u) {
            fail("an iteration exceeded its edge-check bound");
          }
        }
        break;
      }
      case 3: {  // re-root onto a random ancestor of a random live node
        if (t.root() == kNoNode || t.slot_count() == 0) break;
        NodeIndex end =
            static_cast<NodeIndex>(d.ConsumeIntegralInRange<std::uint32_t>(0, t.slot_count() - 1));
        if (!t.live(end)) break;
        const std::uint32_t len = planner.branch(end, branch.data(), pc.capacity);
        if (len == 0) fail("branch of a live node is empty");
        const NodeIndex new_root = branch[d.ConsumeIntegralInRange<std::uint32_t>(0, len - 1)];
        NodeIndex kept = kNoNode;
        const Status s = planner.reroot(new_root, end, &kept);
        if (s != Status::kOk) fail("reroot:", status_name(s));
        if (planner.tree().root() != new_root || !planner.tree().live(kept)) fail("reroot result");
        break;
      }
      case 4: {
        if (t.root() == kNoNode) break;
        GoalQuery q;
        q.goal = pick_point(d);
        q.tolerance_m = d.ConsumeFloatingPointInRange<float>(0.05f, 1.0f);
        q.goal_bias = d.ConsumeFloatingPointInRange<float>(0.0f, 1.0f);
        q.max_iterations = d.ConsumeIntegralInRange<std::uint32_t>(0, 60);
        q.stop_at_first = d.ConsumeBool();
        NodeIndex reached = kNoNode;
        const Status s = planner.find_path(q, rng, &reached);
        if (s == Status::kOk) {
          if (!planner.tree().live(reached)) fail("find_path reached a dead node");
          if (!(dist(planner.tree().node(reached).position, q.goal) <= q.tolerance_m)) {
            fail("find_path reached a node outside the tolerance");
          }
        }
        break;
      }
      case 5: {
        if (t.slot_count() == 0) break;
        const NodeIndex n =
            static_cast<NodeIndex>(d.ConsumeIntegralInRange<std::uint32_t>(0, t.slot_count() - 1));
        const Status s = planner.set_protected(t.live(n) ? n : kNoNode);
        if (s != Status::kOk) fail("set_protected:", status_name(s));
        break;
      }
      case 6: {
        const Vec3f g = pick_point(d);
        const float tol = d.ConsumeFloatingPointInRange<float>(0.0f, 2.0f);
        const NodeIndex n = planner.best_node_near(g, tol);
        if (n != kNoNode && (!t.live(n) || !(dist(t.node(n).position, g) <= tol))) {
          fail("best_node_near returned a node outside the tolerance");
        }
        break;
      }
      default: {
        const std::uint32_t target = d.ConsumeIntegralInRange<std::uint32_t>(0, pc.capacity + 4);
        (void)planner.grow_to(rng, target, 50);
        break;
      }
    }
    check_tree(planner, checker);
  }
  if (std::getenv("FUZZ_PLANNER_TRACE") != nullptr) {
    std::fprintf(stderr, "tree size %u pruned %llu rewires %llu\n", planner.tree().size(),
                 static_cast<unsigned long long>(planner.stats().leaves_pruned),
                 static_cast<unsigned long long>(planner.stats().rewires));
  }
  return 0;
}
