#include "ports/linux/explore/mission.hpp"

#include <algorithm>
#include <chrono>
#include <cmath>
#include <cstdio>
#include <cstdlib>
#include <ctime>
#include <memory>

#include "core/explore/explorer.hpp"
#include "core/explore/session_controller.hpp"
#include "core/plan/map_edge_checker.hpp"
#include "ports/linux/cli/flags.hpp"
#include "ports/linux/sim/depth_camera.hpp"
#include "ports/linux/sim/kinematic_drone.hpp"
#include "ports/linux/sim/sim_clock.hpp"

namespace revisit::explore_port {
namespace {

// CPU time of this thread in microseconds, for replan timing: what one core spends on a replan,
// however busy the machine is with other work.
class ThreadCpuClock final : public hal::Clock {
 public:
  std::uint64_t now_us() const override {
    timespec ts;
    clock_gettime(CLOCK_THREAD_CPUTIME_ID, &ts);
    return static_cast<std::uint64_t>(ts.tv_sec) * 1000000u +
           static_cast<std::uint64_t>(ts.tv_nsec) / 1000u;
  }
};

std::size_t align_up(std::size_t n) { return (n + 63) & ~std::size_t{63}; }

// The rules between the parameters and the world (its box and home), each naming what breaks.
bool fits_world(const MissionConfig& cfg, const sim::World& world, const Eigen::Vector3d& lo,
                const Eigen::Vector3d& hi, std::string* error) {
  const plan::Aabb& b = cfg.explorer.planner.bounds;
  const std::string box = " of world " + world.name + " (x " + cli::format_double(lo.x()) + ".." +
                          cli::format_double(hi.x()) + ", y " + cli::format_double(lo.y()) + ".." +
                          cli::format_double(hi.y()) + ", z " + cli::format_double(lo.z()) + ".." +
                          cli::format_double(hi.z()) + ")";
  if (!(b.min.x < b.max.x && b.min.y < b.max.y)) {
    *error = "planner.margin_m = " + cli::format_float(cfg.plan_margin_m) +
             " leaves no planning space inside the box" + box;
    return false;
  }
  if (!(cfg.plan_z_min_m >= lo.z() && cfg.plan_z_max_m <= hi.z())) {
    *error = "planner.z_min_m..planner.z_max_m (" + cli::format_float(cfg.plan_z_min_m) + ".." +
             cli::format_float(cfg.plan_z_max_m) + ") is not inside the box" + box;
    return false;
  }
  const plan::Vec3f home{float(world.home.x()), float(world.home.y()), float(world.home.z())};
  if (!(home.x >= b.min.x && home.x <= b.max.x && home.y >= b.min.y && home.y <= b.max.y &&
        home.z >= b.min.z && home.z <= b.max.z)) {
    *error = "home (" + cli::format_float(home.x) + ", " + cli::format_float(home.y) + ", " +
             cli::format_float(home.z) + ") of world " + world.name +
             " is outside the planning bounds (planner.margin_m, planner.z_min_m, planner.z_max_m)";
    return false;
  }
  if (!(cfg.slice_z_m >= lo.z() && cfg.slice_z_m <= hi.z())) {
    *error =
        "metrics.slice_z_m = " + cli::format_double(cfg.slice_z_m) + " is outside the box" + box;
    return false;
  }
  return true;
}

}  // namespace

bool run_mission(MissionConfig& cfg, sim::World world, MissionResult* result,
                 const std::function<void(int)>& progress, std::string* error) {
  const auto wall_start = std::chrono::steady_clock::now();
  *result = MissionResult{};
  result->world = world.name;
  result->sessions = cfg.sessions;

  // Bounds: planning inside the world, gain rays stop at the world's box.
  Eigen::Vector3d lo, hi;
  world.bounds(&lo, &hi);
  const float m = cfg.plan_margin_m;
  cfg.explorer.planner.bounds =
      plan::Aabb{{float(lo.x()) + m, float(lo.y()) + m, cfg.plan_z_min_m},
                 {float(hi.x()) - m, float(hi.y()) - m, cfg.plan_z_max_m}};
  cfg.explorer.gain.bounds = plan::Aabb{{float(lo.x()), float(lo.y()), float(lo.z())},
                                        {float(hi.x()), float(hi.y()), float(hi.z())}};
  if (!validate_mission_config(cfg, error) || !fits_world(cfg, world, lo, hi, error)) {
    return false;
  }
  cfg.session.home =
      hal::Pose{{float(world.home.x()), float(world.home.y()), float(world.home.z())}, 0.0f};
  cfg.camera.voxel_size_m = cfg.map.resolution_m;
  cfg.camera.sensor_noise_ratio = cfg.sensor_noise_ratio;
  cfg.camera.localisation_noise_ratio = cfg.localisation_noise_ratio;
  cfg.camera.noise_seed = cfg.seed * 7919u + 17u;
  cfg.explorer.gain.range_m = std::min(cfg.explorer.gain.range_m, float(cfg.camera.max_range_m));

  // Core objects, all memory from one buffer.
  const std::size_t map_bytes = map::DynamicMap::required_bytes(cfg.map);
  const std::size_t explorer_bytes =
      explore::Explorer::required_bytes(cfg.explorer, cfg.map.resolution_m);
  const std::size_t points = std::size_t(cfg.camera.width_px) * cfg.camera.height_px;
  const std::size_t session_bytes = explore::SessionController::required_bytes(cfg.session, points);
  if (map_bytes == 0 || explorer_bytes == 0) {
    *error = "invalid map or planner configuration";
    return false;
  }
  const std::size_t total =
      align_up(map_bytes) + align_up(explorer_bytes) + align_up(session_bytes) + 256;
  std::unique_ptr<unsigned char[]> buffer(new unsigned char[total]);
  MemoryArena arena(buffer.get(), total);
  auto dmap = std::make_unique<map::DynamicMap>();
  if (dmap->init(cfg.map, arena) != Status::kOk) {
    *error = "map init failed";
    return false;
  }
  explore::DynamicMapSource source(dmap.get());
  plan::MapCheckerConfig checker_cfg;
  checker_cfg.body.shape = plan::BodyConfig::Shape::kCylinder;
  checker_cfg.body.radius_m = cfg.body_radius_m;
  checker_cfg.body.half_height_m = cfg.body_half_height_m;
  checker_cfg.bounds = cfg.explorer.planner.bounds;
  checker_cfg.unknown_traversable = false;
  auto checker = std::make_unique<plan::MapEdgeChecker>();
  if (checker->init(checker_cfg, dmap.get()) != Status::kOk) {
    *error = "edge checker init failed";
    return false;
  }
  checker->set_block_source(&source);
  // Columns of blocked voxels over the planning bounds, filled at each replan.
  std::vector<std::uint64_t> columns(plan::MapEdgeChecker::column_words(
      checker_cfg.bounds, checker_cfg.body, checker_cfg.margin_m, cfg.map.resolution_m));
  checker->set_column_memory(columns.data(), columns.size());
  auto explorer = std::make_unique<explore::Explorer>();
  Status s = explorer->init(cfg.explorer, cfg.map.resolution_m, arena, checker.get(), &source);
  if (s != Status::kOk) {
    *error = std::string("explorer init failed: ") + status_name(s);
    return false;
  }

  sim::SimClock clock;
  if (world.present.size() != world.boxes.size()) world.reset_presence();
  sim::KinematicDrone drone(world, cfg.drone, cfg.session.home, &clock);
  sim::DepthCamera camera(world, cfg.camera, &drone, &clock);
  ThreadCpuClock cpu;
  explore::SessionController::Hal hal;
  hal.sensor = &camera;
  hal.pose = &drone;
  hal.motion = &drone;
  hal.clock = &clock;
  hal.cpu_clock = &cpu;
  auto controller = std::make_unique<explore::SessionController>();
  s = controller->init(cfg.session, hal, dmap.get(), explorer.get(), arena);
  if (s != Status::kOk) {
    *error = std::string("session controller init failed: ") + status_name(s);
    return false;
  }

  MissionMetrics metrics(world, cfg.map.resolution_m, cfg.region_visited_share,
                         cfg.box_observed_share);
  Rng world_rng(cfg.seed * 2654435761u + 1u);
  Rng plan_rng(cfg.seed * 40503u + 7u);
  unsigned collisions_before = 0;
  unsigned returned = 0;
  for (int session = 1; session <= cfg.sessions; ++session) {
    if (cfg.static_objects) {
      world.reset_presence();
    } else {
      world.redraw_dynamic(world_rng);
    }
    metrics.session_start(*dmap, world, session);
    SessionRecord rec;
    rec.session = session;
    rec.staleness = metrics.per_session().back().staleness;
    if (controller->begin_session() != Status::kOk) {
      drone.teleport(cfg.session.home);
      if (controller->begin_session() != Status::kOk) {
        *error = "cannot begin session " + std::to_string(session);
        return false;
      }
    }
    const double start_s = clock.now_s();
    unsigned replans_seen = 0;
    unsigned scans_seen = 0;
    while (controller->in_session()) {
      controller->step(plan_rng);
      const explore::SessionStats& st = controller->stats();
      if (st.scans != scans_seen) {
        scans_seen = st.scans;
        metrics.session_progress(*dmap, session, clock.now_s() - start_s);
      }
      if (st.replans != replans_seen) {
        replans_seen = st.replans;
        result->replan_ms.push_back(st.last_replan_us * 1e-3);
      }
      if (!controller->in_session()) break;
      if (clock.now_s() - start_s > cfg.session_timeout_s) {
        rec.timed_out = true;
        break;
      }
      drone.step(cfg.sim_step_s);
    }
    if (controller->in_session()) controller->abort();  // watchdog: closes the map session
    const explore::SessionStats& st = controller->stats();
    rec.duration_s = clock.now_s() - start_s;
    rec.explore_s = st.explore_s;
    rec.distance_m = st.distance_m;
    rec.replans = st.replans;
    rec.scans = st.scans;
    rec.targets_reached = st.targets_reached;
    rec.targets_abandoned = st.targets_abandoned;
    rec.blacklisted = st.blacklisted;
    rec.home_searches = st.home_searches;
    rec.spins = st.spins;
    rec.returned_home = st.returned_home && !rec.timed_out;
    rec.used_trail = st.used_trail;
    rec.legs_blocked = st.legs_blocked;
    rec.revisit_planned = st.revisit_planned;
    rec.revisit_reached = st.revisit_reached;
    rec.parked_facing_changes = st.parked_facing_changes;
    rec.revisit_expected_changes = st.revisit_expected_changes;
    rec.ended_no_gain = st.ended_no_gain;
    rec.state = rec.timed_out ? "timed out" : explore::session_state_name(controller->state());
    rec.collisions = drone.stats().collisions - collisions_before;
    collisions_before = drone.stats().collisions;
    metrics.session_end(*dmap, session, rec.duration_s);
    rec.known_voxels = dmap->stats().known_voxels;
    rec.explored_m3 = double(rec.known_voxels) * std::pow(double(cfg.map.resolution_m), 3);
    rec.observed_voxels = metrics.per_session().back().observed;
    rec.regions_visited = metrics.per_session().back().regions_visited;
    if (rec.returned_home) ++returned;
    if (!rec.returned_home) drone.teleport(cfg.session.home);  // next session starts at home
    result->records.push_back(rec);
    if (progress) progress(session);
  }
  result->collisions = drone.stats().collisions;
  result->return_home_rate = cfg.sessions ? double(returned) / cfg.sessions : 0.0;
  result->regions = metrics.region_rates();
  result->region_voxel_rates = metrics.region_voxel_rates();
  result->dynamic_region = metrics.dynamic_region();
  result->latencies = metrics.latencies();
  result->latencies_whole = metrics.latencies_whole();
  result->latencies_by_box = metrics.latencies_by_box();
  result->unresolved_changes = metrics.unresolved_changes();
  result->staleness_mean = metrics.staleness_mean();
  result->brier_fo = metrics.brier_fo();
  result->brier_of = metrics.brier_of();
  result->brier_fo_count = metrics.brier_fo_count();
  result->brier_of_count = metrics.brier_of_count();
  result->slice = metrics.slice(*dmap, cfg.slice_z_m, cfg.sessions);
  const explore::GainStats& gs = explorer->gain().stats();
  result->gain_voxel_steps_per_eval =
      gs.evaluations ? double(gs.voxel_steps) / double(gs.evaluations) : 0.0;
  result->term_grids_built = gs.term_grids_built;
  result->term_grid_too_small = gs.term_grid_too_small;
  result->wall_time_s =
      std::chrono::duration<double>(std::chrono::steady_clock::now() - wall_start).count();
  return true;
}

SessionMeans session_means(const std::vector<SessionRecord>& records) {
  SessionMeans m;
  for (const SessionRecord& s : records) {
    m.duration_s += s.duration_s;
    m.explore_s += s.explore_s;
    m.distance_m += s.distance_m;
  }
  if (!records.empty()) {
    const double n = double(records.size());
    m.duration_s /= n;
    m.explore_s /= n;
    m.distance_m /= n;
  }
  return m;
}

}  // namespace revisit::explore_port
