#include "ports/common/scenario/scenario.hpp"

#include "core/common/memory_arena.hpp"
#include "core/common/rng.hpp"
#include "core/plan/map_edge_checker.hpp"
#include "core/plan/rrt_star.hpp"
#include "ports/common/scenario/box_world.hpp"
#include "ports/common/scenario/map_checksum.hpp"
#include "ports/common/text_line.hpp"

namespace revisit::scenario {
namespace {

using port::TextLine;

// The room: interior [0, 4] x [0, 4] x [0, 2.4] m inside 0.2 m walls, a pillar and a table.
constexpr Box kStaticBoxes[] = {
    {{-0.2f, -0.2f, -0.2f}, {4.2f, 4.2f, 0.0f}},  // floor
    {{-0.2f, -0.2f, 2.4f}, {4.2f, 4.2f, 2.6f}},   // ceiling
    {{-0.2f, -0.2f, 0.0f}, {0.0f, 4.2f, 2.4f}},   // walls
    {{4.0f, -0.2f, 0.0f}, {4.2f, 4.2f, 2.4f}},
    {{0.0f, -0.2f, 0.0f}, {4.0f, 0.0f, 2.4f}},
    {{0.0f, 4.0f, 0.0f}, {4.0f, 4.2f, 2.4f}},
    {{1.4f, 2.4f, 0.0f}, {1.8f, 2.8f, 2.4f}},  // pillar
    {{2.6f, 0.6f, 0.0f}, {3.4f, 1.2f, 0.8f}},  // table
};
constexpr std::size_t kStaticCount = sizeof kStaticBoxes / sizeof kStaticBoxes[0];
// Objects that change between sessions: a partition present in odd sessions, a crate present
// with probability 1/2 (drawn from the world's own Rng at the start of each session).
constexpr Box kPartition = {{2.0f, 0.0f, 0.0f}, {2.1f, 1.6f, 2.0f}};
constexpr Box kCrate = {{0.6f, 2.9f, 0.0f}, {1.1f, 3.4f, 0.5f}};

constexpr Vec3f kHome = {0.8f, 0.8f, 1.2f};

// The four camera headings, exact without trigonometry: +x, +y, -x, -y.
struct Heading {
  Vec3f forward;
  Vec3f left;
  float yaw_rad;
};
constexpr Heading kHeadings[4] = {
    {{1.0f, 0.0f, 0.0f}, {0.0f, 1.0f, 0.0f}, 0.0f},
    {{0.0f, 1.0f, 0.0f}, {-1.0f, 0.0f, 0.0f}, 1.57079637f},
    {{-1.0f, 0.0f, 0.0f}, {0.0f, -1.0f, 0.0f}, 3.14159274f},
    {{0.0f, -1.0f, 0.0f}, {1.0f, 0.0f, 0.0f}, -1.57079637f},
};

constexpr std::uint32_t kMaxCameraPoints = 64 * 48;

struct World {
  Box boxes[kStaticCount + 2];
  std::size_t count = 0;
  bool partition = false;
  bool crate = false;
};

World world_for_session(std::uint32_t session, Rng& world_rng) {
  World w;
  for (const Box& b : kStaticBoxes) w.boxes[w.count++] = b;
  w.partition = (session % 2) == 1;
  w.crate = world_rng.below(2) == 1;
  if (w.partition) w.boxes[w.count++] = kPartition;
  if (w.crate) w.boxes[w.count++] = kCrate;
  return w;
}

// A pinhole depth camera (90 x 67.5 degrees) looking along `h` from `origin`. Rays that hit
// nothing within range end just beyond max range (the map cuts them there, no hit).
std::uint32_t capture(const World& w, const Vec3f& origin, const Heading& h,
                      const ScenarioConfig& c, float* points_xyz) {
  const Vec3f up = {0.0f, 0.0f, 1.0f};
  std::uint32_t n = 0;
  for (std::uint32_t row = 0; row < c.camera_height; ++row) {
    const float v =
        0.75f *
        (2.0f * (static_cast<float>(row) + 0.5f) / static_cast<float>(c.camera_height) - 1.0f);
    for (std::uint32_t col = 0; col < c.camera_width; ++col) {
      const float u =
          2.0f * (static_cast<float>(col) + 0.5f) / static_cast<float>(c.camera_width) - 1.0f;
      const Vec3f d = h.forward + h.left * u + up * v;
      const float length = plan::norm(d);
      const float max_t = c.max_range_m / length;
      float t = 0.0f;
      if (!cast_ray(w.boxes, w.count, origin, d, max_t, &t)) t = (c.max_range_m + 0.5f) / length;
      const Vec3f p = origin + d * t;
      points_xyz[3 * n + 0] = p.x;
      points_xyz[3 * n + 1] = p.y;
      points_xyz[3 * n + 2] = p.z;
      ++n;
    }
  }
  return n;
}

// The drone's short-range proximity sensing: rays towards every point of an 11x11x11 lattice
// cube's surface (602 directions, about 9 degrees apart), all beyond the 0.8 m range, so that the
// space around the body (which the forward camera does not see above and below) becomes known free.
constexpr float kProximityRangeM = 0.8f;
std::uint32_t proximity_scan(const Vec3f& origin, float* points_xyz) {
  std::uint32_t n = 0;
  constexpr int kHalf = 5;
  for (int i = -kHalf; i <= kHalf; ++i) {
    for (int j = -kHalf; j <= kHalf; ++j) {
      for (int k = -kHalf; k <= kHalf; ++k) {
        const bool on_surface =
            i == -kHalf || i == kHalf || j == -kHalf || j == kHalf || k == -kHalf || k == kHalf;
        if (!on_surface) continue;
        const Vec3f d = {static_cast<float>(i), static_cast<float>(j), static_cast<float>(k)};
        const Vec3f p = origin + d * (1.0f / plan::norm(d));
        points_xyz[3 * n + 0] = p.x;
        points_xyz[3 * n + 1] = p.y;
        points_xyz[3 * n + 2] = p.z;
        ++n;
      }
    }
  }
  return n;
}

// Unknown space visible from p: per heading, probe rays of 2.5 m that end in an unknown voxel
// before any occupied one. Returns the total and the best heading.
std::uint32_t unknown_gain(const map::DynamicMap& m, const Vec3f& p, std::uint32_t* best_heading) {
  constexpr float kProbeM = 2.5f;
  const float spread[3] = {0.0f, 0.6f, -0.6f};
  const float lift[2] = {0.35f, -0.35f};
  std::uint32_t total = 0;
  std::uint32_t best = 0;
  *best_heading = 0;
  for (std::uint32_t h = 0; h < 4; ++h) {
    std::uint32_t hits = 0;
    for (float s : spread) {
      for (float l : lift) {
        const Vec3f d = kHeadings[h].forward + kHeadings[h].left * s + Vec3f{0.0f, 0.0f, l};
        const Vec3f end = p + d * (kProbeM / plan::norm(d));
        map::SegmentHit hit;
        const Eigen::Vector3f a(p.x, p.y, p.z);
        const Eigen::Vector3f b(end.x, end.y, end.z);
        if (m.first_blocking(a, b, true, hit) == Status::kOk && hit.found &&
            hit.state == map::VoxelState::kUnknown) {
          ++hits;
        }
      }
    }
    total += hits;
    if (hits > best) {
      best = hits;
      *best_heading = h;
    }
  }
  return total;
}

struct Choice {
  Vec3f position;
  float yaw_rad = 0.0f;
  std::uint32_t gain = 0;      // scenario gain (RRT* mode)
  float explorer_gain = 0.0f;  // explorer's best gain (explorer mode)
  std::uint32_t nodes = 0;
  bool found = false;
};

// Grows a fresh tree at `pose` and picks the node with the best gain / (1 + path length).
// *grow_instructions receives the cost of growing the tree (the rest is the gain evaluation).
Choice replan(plan::RrtStar& planner, const map::DynamicMap& m, const Vec3f& pose, Rng& rng,
              const ScenarioConfig& c, CostMeter* meter, std::uint64_t* grow_instructions) {
  Choice choice;
  if (planner.reset(pose) != Status::kOk) return choice;
  const std::uint64_t before = meter != nullptr ? meter->instructions() : 0;
  planner.grow_to(rng, c.tree_nodes, c.tree_iterations);
  if (meter != nullptr) *grow_instructions += meter->instructions() - before;
  const plan::NodeTree& tree = planner.tree();
  choice.nodes = tree.size();
  float best_score = 0.0f;
  for (std::uint32_t i = 0; i < tree.slot_count(); ++i) {
    const auto index = static_cast<plan::NodeIndex>(i);
    if (!tree.live(index) || index == tree.root()) continue;
    const plan::Node& node = tree.node(index);
    std::uint32_t heading = 0;
    const std::uint32_t gain = unknown_gain(m, node.position, &heading);
    const float score = static_cast<float>(gain) / (1.0f + node.cost_m);
    if (gain > 0 && (!choice.found || score > best_score)) {
      best_score = score;
      choice.found = true;
      choice.position = node.position;
      choice.yaw_rad = kHeadings[heading].yaw_rad;
      choice.gain = gain;
    }
  }
  return choice;
}

void print_pose(TextLine& line, const Vec3f& p, float yaw) {
  line.text("(").fixed(p.x, 3).text(",").fixed(p.y, 3).text(",").fixed(p.z, 3).text(",");
  line.fixed(yaw, 3).text(") bits=").bits(p.x).text(":").bits(p.y).text(":").bits(p.z);
  line.text(":").bits(yaw);
}

}  // namespace

map::MapConfig scenario_map_config() {
  map::MapConfig c;
  c.resolution_m = 0.1f;
  c.block_capacity = 256;  // 1 MiB of voxels; the room needs about 150 blocks
  c.hash_capacity = 512;
  c.scan_block_capacity = 128;
  c.block_cache_bits = 3;
  return c;
}

plan::PlannerConfig scenario_planner_config() {
  plan::PlannerConfig c;
  c.capacity = 512;
  c.bounds = {{0.3f, 0.3f, 0.4f}, {3.7f, 3.7f, 2.0f}};
  c.sampling_half_extents_m = {1.5f, 1.5f, 0.6f};
  c.extension_range_m = 0.6f;
  c.connection_radius_m = 0.8f;
  c.max_neighbours = 32;
  c.grid_buckets = 1024;
  return c;
}

explore::ExplorerConfig scenario_explorer_config(const ScenarioConfig& c) {
  explore::ExplorerConfig e;
  e.planner = scenario_planner_config();
  e.nodes_per_replan = c.tree_nodes;
  e.max_iterations_per_replan = c.tree_iterations;
  e.gain.range_m = c.max_range_m;
  e.gain.yaw_bins = 36;
  e.gain.ray_rows = 5;
  e.gain.bounds = {{0.0f, 0.0f, 0.0f}, {4.0f, 4.0f, 2.4f}};
  return e;
}

std::size_t scenario_arena_bytes(const ScenarioConfig& c) {
  const std::size_t planning =
      c.use_explorer ? explore::Explorer::required_bytes(scenario_explorer_config(c),
                                                         scenario_map_config().resolution_m)
                     : plan::RrtStar::required_bytes(scenario_planner_config());
  return map::DynamicMap::required_bytes(scenario_map_config()) + planning + 64;
}

Status run(const ScenarioConfig& c, void* memory, std::size_t bytes, LineSink& out,
           CostMeter* meter) {
  if (c.camera_width * c.camera_height > kMaxCameraPoints || c.camera_width == 0 ||
      c.camera_height == 0) {
    return Status::kInvalidArgument;
  }
  MemoryArena arena(memory, bytes);
  // Statics keep these objects off the 64 KiB firmware stack; their data is in the arena.
  static map::DynamicMap map;
  Status s = map.init(scenario_map_config(), arena);
  if (s != Status::kOk) return s;

  plan::MapCheckerConfig checker_config;
  checker_config.body.radius_m = 0.25f;
  checker_config.bounds = scenario_planner_config().bounds;
  static plan::MapEdgeChecker checker;
  s = checker.init(checker_config, &map);
  if (s != Status::kOk) return s;
  static plan::RrtStar planner;
  static explore::DynamicMapSource source;
  static explore::Explorer explorer;
  source.set_map(&map);
  checker.set_block_source(&source);
  s = c.use_explorer
          ? explorer.init(scenario_explorer_config(c), map.resolution_m(), arena, &checker, &source)
          : planner.init(scenario_planner_config(), arena, &checker);
  if (s != Status::kOk) return s;
  const plan::RrtStar& tree_planner = c.use_explorer ? explorer.planner() : planner;

  TextLine line;
  line.text("scenario planner=").text(c.use_explorer ? "explorer" : "rrt_star+unknown_gain");
  line.text(" arena_bytes=").dec(scenario_arena_bytes(c)).text(" map_bytes=");
  line.dec(map::DynamicMap::required_bytes(scenario_map_config())).text(" planning_bytes=");
  line.dec(scenario_arena_bytes(c) - 64 - map::DynamicMap::required_bytes(scenario_map_config()));
  out.line(line.c_str());

  static float points[3 * kMaxCameraPoints];
  Rng world_rng(c.seed ^ 0x5EED5EEDu);
  Rng planner_rng(c.seed);
  std::uint64_t insert_instructions = 0, insert_points = 0;
  std::uint64_t replan_instructions = 0, grow_instructions = 0, replans = 0;

  for (std::uint32_t session = 1; session <= c.sessions; ++session) {
    const World w = world_for_session(session, world_rng);
    s = map.begin_session();
    if (s != Status::kOk) return s;
    if (c.use_explorer) explorer.begin_session();
    Vec3f pose = kHome;
    float yaw = 0.0f;
    for (std::uint32_t view = 0; view < c.views_per_session; ++view) {
      for (std::uint32_t scan = 0; scan < 5; ++scan) {
        const bool camera = scan < 4;
        const std::uint32_t n =
            camera ? capture(w, pose, kHeadings[scan], c, points) : proximity_scan(pose, points);
        const float origin[3] = {pose.x, pose.y, pose.z};
        const std::uint64_t before = meter != nullptr ? meter->instructions() : 0;
        s = map.insert_scan(origin, points, n, camera ? c.max_range_m : kProximityRangeM);
        if (meter != nullptr) insert_instructions += meter->instructions() - before;
        insert_points += n;
        if (s != Status::kOk) return s;
      }
      const std::uint64_t before = meter != nullptr ? meter->instructions() : 0;
      Choice next;
      if (c.use_explorer) {
        explore::ReplanResult r;
        const Status rs = explorer.replan(pose, yaw, planner_rng, &r);
        next.nodes = r.nodes;
        next.explorer_gain = r.best_gain;
        if (rs == Status::kOk) {
          next.found = true;
          next.position = r.target_position;
          next.yaw_rad = r.target_yaw_rad;
          explorer.arrived();
        } else {
          explorer.abandon();
        }
      } else {
        next = replan(planner, map, pose, planner_rng, c, meter, &grow_instructions);
      }
      if (meter != nullptr) replan_instructions += meter->instructions() - before;
      ++replans;
      line.clear();
      line.text("replan session=").dec(session).text(" view=").dec(view).text(" nodes=");
      line.dec(next.nodes).text(" gain=");
      if (c.use_explorer) {
        line.fixed(next.explorer_gain, 2).text(":").bits(next.explorer_gain);
      } else {
        line.dec(next.gain);
      }
      line.text(" iterations=").dec(tree_planner.stats().iterations).text(" edges=");
      line.dec(checker.stats().edges_checked).text(" next=");
      print_pose(line, next.found ? next.position : pose, next.found ? next.yaw_rad : yaw);
      out.line(line.c_str());
      if (next.found) {
        pose = next.position;
        yaw = next.yaw_rad;
      }
    }
    s = map.end_session();
    if (s != Status::kOk) return s;
    const MapDigest d = digest(map);
    const map::MapStats stats = map.stats();
    line.clear();
    line.text("session ").dec(session).text(" partition=").dec(w.partition ? 1 : 0);
    line.text(" crate=").dec(w.crate ? 1 : 0).text(" crc=").hex32(d.crc).text(" known=");
    line.dec(d.known).text(" occupied=").dec(d.occupied).text(" free=").dec(d.free);
    line.text(" blocks=").dec(stats.blocks_used).text(" dropped=").dec(stats.dropped_updates);
    out.line(line.c_str());
  }

  if (meter != nullptr) {
    line.clear();
    line.text("cost points=").dec(insert_points).text(" insert_instructions=");
    line.dec(insert_instructions).text(" per_point=").dec(insert_instructions / insert_points);
    out.line(line.c_str());
    line.clear();
    line.text("cost replans=").dec(replans).text(" replan_instructions=").dec(replan_instructions);
    line.text(" per_replan=").dec(replan_instructions / replans);
    if (!c.use_explorer) {
      line.text(" tree_growth_per_replan=").dec(grow_instructions / replans);
      line.text(" gain_evaluation_per_replan=")
          .dec((replan_instructions - grow_instructions) / replans);
    }
    out.line(line.c_str());
  }
  return Status::kOk;
}

}  // namespace revisit::scenario
