// revisit-bench-explore (times are thread CPU time): one replan (grow the RRT* to 450 nodes, gain
// at the best yaw of every node, scores) at the thesis configuration (115 x 60 deg, 7 m, 0.1 m
// voxels) on a partially explored four-rooms map. Last line: one JSON object.
#include <algorithm>
#include <chrono>
#include <cmath>
#include <cstdio>
#include <cstring>
#include <ctime>
#include <memory>
#include <string>
#include <vector>

#include "core/explore/explorer.hpp"
#include "core/plan/map_edge_checker.hpp"
#include "ports/linux/explore/mission_config.hpp"
#include "ports/linux/sim/builtin_worlds.hpp"
#include "ports/linux/sim/depth_camera.hpp"

namespace {

using namespace revisit;
// CPU time of this thread: what one core spends, whatever else the machine runs.
struct Clock {
  struct time_point {
    double us;
  };
  static time_point now() {
    timespec ts;
    clock_gettime(CLOCK_THREAD_CPUTIME_ID, &ts);
    return {double(ts.tv_sec) * 1e6 + double(ts.tv_nsec) * 1e-3};
  }
};
double ms_between(Clock::time_point a, Clock::time_point b) { return (b.us - a.us) * 1e-3; }
double us_between(Clock::time_point a, Clock::time_point b) { return b.us - a.us; }

double percentile(std::vector<double> v, double q) {
  if (v.empty()) return 0.0;
  std::sort(v.begin(), v.end());
  std::size_t k = static_cast<std::size_t>(std::ceil(q * double(v.size())));
  k = std::max<std::size_t>(1, std::min(k, v.size()));
  return v[k - 1];
}

// Scans from a pose into the map (camera at full thesis resolution).
void scan(map::DynamicMap& m, sim::DepthCamera& cam, float x, float y, float z, float yaw) {
  std::vector<hal::Vec3f> pts(cam.info().max_points());
  hal::Scan s;
  cam.capture_at(hal::Pose{{x, y, z}, yaw}, pts.data(), pts.size(), &s);
  const float o[3] = {s.origin.x, s.origin.y, s.origin.z};
  m.insert_scan(o, reinterpret_cast<const float*>(pts.data()), s.count, s.max_range_m);
}

}  // namespace

int main(int argc, char** argv) {
  bool tiny = false;
  int replans = 40;
  for (int i = 1; i < argc; ++i) {
    if (std::strcmp(argv[i], "--tiny") == 0) {
      tiny = true;
    } else if (std::strcmp(argv[i], "--replans") == 0 && i + 1 < argc) {
      replans = std::atoi(argv[++i]);
    } else {
      std::fprintf(stderr, "usage: revisit-bench-explore [--tiny] [--replans N]\n");
      return 2;
    }
  }
  explore_port::MissionConfig cfg = explore_port::default_mission_config();
  if (tiny) {
    cfg.explorer.nodes_per_replan = 20;
    replans = 3;
  }
  sim::WorldParseResult w = sim::load_world("four-rooms-dynamic");
  if (!w.ok) return 1;
  sim::World& world = w.world;
  world.reset_presence();

  std::vector<unsigned char> buffer(map::DynamicMap::required_bytes(cfg.map) +
                                    explore::Explorer::required_bytes(cfg.explorer, 0.1f) + 1024);
  MemoryArena arena(buffer.data(), buffer.size());
  auto dmap = std::make_unique<map::DynamicMap>();
  if (dmap->init(cfg.map, arena) != Status::kOk) return 1;

  // The map after two sessions: the centre room and the east and north rooms seen.
  sim::DepthCameraConfig cam_cfg;  // thesis camera: 115 x 60 deg, 7 m
  sim::DepthCamera cam(world, cam_cfg);
  const float pi = 3.14159265f;
  for (int session = 0; session < 2; ++session) {
    dmap->begin_session();
    for (int k = 0; k < 12; ++k) scan(*dmap, cam, 0.0f, 0.0f, 1.0f, float(k) * pi / 6.0f);
    // Through the east door (y 1.05..2.05) and, in session 2, the north door (x -1.95..-0.95).
    for (float x = 0.5f; x < 7.0f; x += 0.5f) scan(*dmap, cam, x, 1.55f, 1.1f, 0.0f);
    if (session == 1) {
      for (float y = 0.5f; y < 7.0f; y += 0.5f) scan(*dmap, cam, -1.45f, y, 1.2f, pi / 2.0f);
    }
    dmap->end_session();
  }
  dmap->begin_session();  // the replans happen inside session 3, just after the start
  for (int k = 0; k < 4; ++k) scan(*dmap, cam, 0.0f, 0.0f, 1.0f, float(k) * pi / 2.0f);

  Eigen::Vector3d lo, hi;
  world.bounds(&lo, &hi);
  cfg.explorer.planner.bounds = plan::Aabb{{float(lo.x()) + 0.3f, float(lo.y()) + 0.3f, 0.9f},
                                           {float(hi.x()) - 0.3f, float(hi.y()) - 0.3f, 1.6f}};
  cfg.explorer.gain.bounds = plan::Aabb{{float(lo.x()), float(lo.y()), float(lo.z())},
                                        {float(hi.x()), float(hi.y()), float(hi.z())}};
  plan::MapCheckerConfig cc;
  cc.body.shape = plan::BodyConfig::Shape::kCylinder;
  cc.body.radius_m = cfg.body_radius_m;
  cc.body.half_height_m = cfg.body_half_height_m;
  cc.bounds = cfg.explorer.planner.bounds;
  plan::MapEdgeChecker checker;
  if (checker.init(cc, dmap.get()) != Status::kOk) return 1;
  explore::DynamicMapSource source(dmap.get());
  checker.set_block_source(&source);
  std::vector<std::uint64_t> columns(
      plan::MapEdgeChecker::column_words(cc.bounds, cc.body, cc.margin_m, 0.1f));
  checker.set_column_memory(columns.data(), columns.size());
  explore::Explorer explorer;
  const Status s = explorer.init(cfg.explorer, 0.1f, arena, &checker, &source);
  if (s != Status::kOk) {
    std::fprintf(stderr, "explorer init: %s\n", status_name(s));
    return 1;
  }

  const plan::Vec3f starts[] = {{0.0f, 0.0f, 1.0f},
                                {1.0f, 0.5f, 1.2f},
                                {3.5f, 0.0f, 1.1f},
                                {0.0f, 3.5f, 1.2f},
                                {-1.0f, -1.0f, 1.0f}};
  // The drone has flown to each start, so the space its body occupies is known free (the mission's
  // session controller clears a 0.8 m sphere; dense rays here leave no gap): without this no edge
  // leaves the root.
  for (const plan::Vec3f& p : starts) {
    std::vector<float> pts;
    Rng dirs(7);
    for (int k = 0; k < 6000; ++k) {
      float d[3];
      float n2 = 0.0f;
      do {
        n2 = 0.0f;
        for (float& c : d) {
          c = dirs.uniform(-1.0f, 1.0f);
          n2 += c * c;
        }
      } while (n2 > 1.0f || n2 < 1e-4f);
      const float k_m = 1.6f / std::sqrt(n2);
      pts.insert(pts.end(), {p.x + d[0] * k_m, p.y + d[1] * k_m, p.z + d[2] * k_m});
    }
    const float o[3] = {p.x, p.y, p.z};
    dmap->insert_scan(o, pts.data(), pts.size() / 3, 0.8f);
  }

  Rng rng(42);
  std::vector<double> ms, gain_us;
  std::uint64_t nodes = 0, evaluations = 0;
  const std::uint64_t steps_before = explorer.gain().stats().voxel_steps;
  for (int i = 0; i < replans; ++i) {
    explorer.begin_session();  // fresh tree: every node's gain is computed
    explore::ReplanResult r;
    const auto t0 = Clock::now();
    explorer.replan(starts[i % 5], 0.0f, rng, &r);
    const auto t1 = Clock::now();
    ms.push_back(ms_between(t0, t1));
    if (i < 5) {
      std::printf("replan %d from start %d: %u nodes, %.1f ms\n", i, i % 5, r.nodes, ms.back());
    }
    nodes += r.nodes;
    evaluations += r.gains_evaluated;
  }
  // The gain alone, at the tree's nodes of the last replan.
  const plan::NodeTree& tree = explorer.planner().tree();
  explore::GainEvaluator& gain = const_cast<explore::GainEvaluator&>(explorer.gain());
  for (std::uint32_t k = 0; k < tree.slot_count(); ++k) {
    if (!tree.live(static_cast<plan::NodeIndex>(k))) continue;
    explore::GainResult g;
    const auto t0 = Clock::now();
    gain.evaluate(source, tree.node(static_cast<plan::NodeIndex>(k)).position, &g);
    gain_us.push_back(us_between(t0, Clock::now()));
  }
  const double steps = double(explorer.gain().stats().voxel_steps - steps_before);
  std::printf(
      "replans %d, nodes/replan %.0f, gains/replan %.0f, voxel steps/gain %.0f, "
      "map blocks %u\n",
      replans, double(nodes) / replans, double(evaluations) / replans,
      steps / double(std::max<std::uint64_t>(1, explorer.gain().stats().evaluations)),
      dmap->stats().blocks_used);
  std::printf(
      "{\"replan_ms_median\": %.3f, \"replan_ms_p99\": %.3f, \"replan_ms_max\": %.3f, "
      "\"nodes\": %.0f, \"gain_us_median\": %.2f, \"gain_us_max\": %.2f, "
      "\"replans\": %d, \"rays_per_gain\": %u}\n",
      percentile(ms, 0.5), percentile(ms, 0.99), percentile(ms, 1.0), double(nodes) / replans,
      percentile(gain_us, 0.5), percentile(gain_us, 1.0), replans, explorer.gain().ray_count());
  return 0;
}
