// revisit-bench-plan: Revisit's RRT* beside OMPL's RRTstar on one 3D problem, in one run.
//
// Both planners solve the same problem (BoxWorld: 20 x 12 x 3 m, a cube robot of half size
// 0.3 m, start (1, 1, 1.5), goal (19, 11, 1.5) within 0.5 m, goal bias 0.05) with the same
// extension range and the same FIXED connection radius, for the same number of iterations, and
// ask the same exact collision function (BoxWorld::segment_free) about every edge, so the
// comparison measures the planners. OMPL settings, and why:
//   setRange(R)            extension range R (OMPL steers by at most R);
//   setKNearest(false)     radius-based neighbours instead of k-nearest;
//   setRewireFactor(1e6)   OMPL's radius is min(range, r_rrt * (log n / n)^(1/d)) with
//                          r_rrt = factor * r_rrt*; a huge factor makes it min(range, ...) = R
//                          from the first iteration on, i.e. a fixed radius equal to R;
//   setDelayCC(true)       (its default) lazy choose-parent in cost order, as Revisit does;
//   a MotionValidator calling BoxWorld::segment_free, a StateValidityChecker calling
//   BoxWorld::point_free, path length objective with cost threshold 0 (never "good enough",
//   so it runs every iteration), and a termination condition that counts iterations.
// Revisit: capacity above the iteration count (no pruning, so the same work), max_neighbours
// 1024 (does not bind here; the count of truncated iterations is printed).
//
// Usage: revisit-bench-plan [--tiny] [--seeds N] [--iterations a,b,c]
//        [--cells-per-radius K] [--only revisit|ompl|map]   (tuning and profiling aids)
// The last line of output is one JSON object (see the issue): medians over the seeds, except
// revisit_iter_us_max, the worst single iteration over all seeds (each iteration timed in three
// identical repeat runs, fastest repeat counted: its own work; revisit_iter_us_max_wall: one run,
// preemption included). Rates are per second of thread CPU time (ratio_wall: wall-clock rates).
#include <ompl/base/MotionValidator.h>
#include <ompl/base/ProblemDefinition.h>
#include <ompl/base/SpaceInformation.h>
#include <ompl/base/objectives/PathLengthOptimizationObjective.h>
#include <ompl/base/spaces/RealVectorStateSpace.h>
#include <ompl/geometric/planners/rrt/RRTstar.h>
#include <ompl/util/Console.h>
#include <ompl/util/RandomNumbers.h>

#include <algorithm>
#include <chrono>
#include <cmath>
#include <cstdio>
#include <cstdlib>
#include <cstring>
#include <ctime>
#include <limits>
#include <memory>
#include <string>
#include <vector>

#include "bench/plan/box_world.hpp"
#include "core/common/rng.hpp"
#include "core/plan/map_edge_checker.hpp"
#include "core/plan/rrt_star.hpp"
#include "tests/plan/dense_voxel_map.hpp"

namespace ob = ompl::base;
namespace og = ompl::geometric;
using revisit::bench::BoxWorld;
using Clock = std::chrono::steady_clock;

namespace {

constexpr double kRange_m = 1.5;
constexpr double kGoalTolerance_m = 0.5;
constexpr double kGoalBias = 0.05;
constexpr double kStart[3] = {1.0, 1.0, 1.5};
constexpr double kGoal[3] = {19.0, 11.0, 1.5};
constexpr float kMapRes_m = 0.1f;
unsigned g_cells_per_radius = 1;  // --cells-per-radius: grid tuning aid

struct RunResult {
  double iter_per_s = 0;       // per second of thread CPU time
  double iter_per_s_wall = 0;  // per second of wall time
  double iter_us_p99 = 0;
  double iter_us_max_wall = 0;  // worst iteration, wall clock (includes preemption)
  double cost = std::numeric_limits<double>::infinity();
  double iter_us_max = 0;  // worst iteration, fastest of the repeats (its own work)
  double iter_us_median = 0;
  double checks_per_iter = 0;
  std::size_t nodes = 0;
  std::uint64_t truncated = 0;
  unsigned iterations = 0;
};

// Thread CPU time: what one core spent on this thread, immune to preemption by other processes
// on a shared machine. (Too slow to read per iteration here: a syscall of several us.)
double thread_cpu_s() {
  timespec ts{};
  clock_gettime(CLOCK_THREAD_CPUTIME_ID, &ts);
  return double(ts.tv_sec) + 1e-9 * double(ts.tv_nsec);
}

double median(std::vector<double> v) {
  v.erase(std::remove_if(v.begin(), v.end(), [](double x) { return !std::isfinite(x); }), v.end());
  if (v.empty()) return std::numeric_limits<double>::infinity();
  std::sort(v.begin(), v.end());
  const std::size_t n = v.size();
  return n % 2 ? v[n / 2] : 0.5 * (v[n / 2 - 1] + v[n / 2]);
}

// The exact box world behind Revisit's EdgeChecker interface.
class BoxWorldChecker final : public revisit::plan::EdgeChecker {
 public:
  explicit BoxWorldChecker(const BoxWorld& w) : world_(w) {}
  bool edge_free(const revisit::plan::Vec3f& a, const revisit::plan::Vec3f& b) override {
    ++calls;
    const double pa[3] = {a.x, a.y, a.z}, pb[3] = {b.x, b.y, b.z};
    return world_.segment_free(pa, pb);
  }
  std::uint64_t calls = 0;

 private:
  const BoxWorld& world_;
};

// The same function behind OMPL's MotionValidator interface.
class BoxWorldMotionValidator final : public ob::MotionValidator {
 public:
  BoxWorldMotionValidator(const ob::SpaceInformationPtr& si, const BoxWorld& w)
      : ob::MotionValidator(si), world_(w) {}
  bool checkMotion(const ob::State* s1, const ob::State* s2) const override {
    ++calls;
    const auto* a = s1->as<ob::RealVectorStateSpace::StateType>()->values;
    const auto* b = s2->as<ob::RealVectorStateSpace::StateType>()->values;
    return world_.segment_free(a, b);
  }
  bool checkMotion(const ob::State* s1, const ob::State* s2,
                   std::pair<ob::State*, double>& last_valid) const override {
    const bool ok = checkMotion(s1, s2);
    if (!ok) {
      si_->copyState(last_valid.first, s1);
      last_valid.second = 0.0;
    }
    return ok;
  }
  mutable std::uint64_t calls = 0;

 private:
  const BoxWorld& world_;
};

revisit::plan::PlannerConfig revisit_config(const BoxWorld& w, unsigned iterations) {
  double lo[3], hi[3];
  w.bounds(lo, hi);
  revisit::plan::PlannerConfig c;
  c.capacity = std::min<unsigned>(iterations + 16, revisit::plan::kMaxNodes);
  c.bounds = {{float(lo[0]), float(lo[1]), float(lo[2])},
              {float(hi[0]), float(hi[1]), float(hi[2])}};
  c.sampling_half_extents_m = {100.0f, 100.0f, 100.0f};
  c.extension_range_m = float(kRange_m);
  c.connection_radius_m = float(kRange_m);
  c.max_neighbours = 1024;
  c.grid_buckets = 4096;
  c.grid_cells_per_radius = g_cells_per_radius;
  return c;
}

RunResult run_revisit(const BoxWorld& w, revisit::plan::EdgeChecker& checker, std::uint64_t* checks,
                      unsigned iterations, std::uint64_t seed) {
  using namespace revisit::plan;
  const PlannerConfig config = revisit_config(w, iterations);
  std::vector<unsigned char> buffer(RrtStar::required_bytes(config));
  revisit::MemoryArena arena(buffer.data(), buffer.size());
  RrtStar planner;
  if (planner.init(config, arena, &checker) != revisit::Status::kOk ||
      planner.reset({float(kStart[0]), float(kStart[1]), float(kStart[2])}) !=
          revisit::Status::kOk) {
    std::fprintf(stderr, "revisit planner init failed\n");
    std::exit(1);
  }
  GoalQuery q;
  q.goal = {float(kGoal[0]), float(kGoal[1]), float(kGoal[2])};
  q.tolerance_m = float(kGoalTolerance_m);
  q.goal_bias = float(kGoalBias);
  q.max_iterations = iterations;
  q.stop_at_first = false;
  q.sampling_margin_m = 100.0f;
  // Pass 1: the rate, without per-iteration timers (a steady_clock read costs ~0.1 us here).
  revisit::Rng rng(seed);
  const std::uint64_t checks_before = *checks;
  if (planner.begin_goal_search(q) != revisit::Status::kOk) std::exit(1);
  const double cpu0 = thread_cpu_s();
  const auto wall0 = Clock::now();
  unsigned done = 0;
  while (done < iterations && planner.goal_search_step(rng) == revisit::Status::kOk) ++done;
  const double wall_s = std::chrono::duration<double>(Clock::now() - wall0).count();
  const double cpu_s = thread_cpu_s() - cpu0;
  NodeIndex reached = kNoNode;
  RunResult r;
  if (planner.finish_goal_search(&reached) == revisit::Status::kOk) {
    r.cost = planner.tree().node(reached).cost_m;
  }
  r.iterations = done;
  r.iter_per_s = done / cpu_s;
  r.iter_per_s_wall = done / wall_s;
  r.checks_per_iter = double(*checks - checks_before) / std::max(1u, done);
  r.nodes = planner.tree().size();
  r.truncated = planner.stats().neighbours_truncated;
  // Pass 2: the same run again (same seed, so the same tree, the same work) timing every
  // iteration, kRepeats times; per iteration the fastest repeat counts, so that a preemption
  // by another process (this machine is shared) does not pose as the planner's worst case.
  constexpr int kRepeats = 3;
  std::vector<double> us(done, std::numeric_limits<double>::infinity());
  for (int rep = 0; rep < kRepeats; ++rep) {
    if (planner.reset({float(kStart[0]), float(kStart[1]), float(kStart[2])}) !=
            revisit::Status::kOk ||
        planner.begin_goal_search(q) != revisit::Status::kOk) {
      std::exit(1);
    }
    revisit::Rng rng2(seed);
    for (unsigned i = 0; i < done; ++i) {
      const auto t0 = Clock::now();
      planner.goal_search_step(rng2);
      const double t = std::chrono::duration<double, std::micro>(Clock::now() - t0).count();
      us[i] = std::min(us[i], t);
      if (rep == 0) r.iter_us_max_wall = std::max(r.iter_us_max_wall, t);
    }
  }
  r.iter_us_max = us.empty() ? 0 : *std::max_element(us.begin(), us.end());
  r.iter_us_median = median(us);
  std::sort(us.begin(), us.end());
  r.iter_us_p99 = us.empty() ? 0 : us[std::min(us.size() - 1, us.size() * 99 / 100)];
  return r;
}

RunResult run_ompl(const BoxWorld& w, unsigned iterations) {
  auto space = std::make_shared<ob::RealVectorStateSpace>(3);
  double lo[3], hi[3];
  w.bounds(lo, hi);
  ob::RealVectorBounds bounds(3);
  for (int k = 0; k < 3; ++k) bounds.setLow(k, lo[k]), bounds.setHigh(k, hi[k]);
  space->setBounds(bounds);
  auto si = std::make_shared<ob::SpaceInformation>(space);
  si->setStateValidityChecker([&w](const ob::State* s) {
    return w.point_free(s->as<ob::RealVectorStateSpace::StateType>()->values);
  });
  auto validator = std::make_shared<BoxWorldMotionValidator>(si, w);
  si->setMotionValidator(validator);
  si->setup();
  ob::ScopedState<> start(space), goal(space);
  for (int k = 0; k < 3; ++k) start[k] = kStart[k], goal[k] = kGoal[k];
  auto pdef = std::make_shared<ob::ProblemDefinition>(si);
  pdef->setStartAndGoalStates(start, goal, kGoalTolerance_m);
  auto objective = std::make_shared<ob::PathLengthOptimizationObjective>(si);
  objective->setCostThreshold(ob::Cost(0.0));
  pdef->setOptimizationObjective(objective);
  auto planner = std::make_shared<og::RRTstar>(si);
  planner->setRange(kRange_m);
  planner->setKNearest(false);
  planner->setRewireFactor(1.0e6);
  planner->setGoalBias(kGoalBias);
  planner->setDelayCC(true);
  planner->setProblemDefinition(pdef);
  planner->setup();
  unsigned count = 0;
  ob::PlannerTerminationCondition ptc([&count, iterations] { return count++ >= iterations; });
  const double cpu0 = thread_cpu_s();
  const auto wall0 = Clock::now();
  planner->solve(ptc);
  const double wall_s = std::chrono::duration<double>(Clock::now() - wall0).count();
  const double cpu_s = thread_cpu_s() - cpu0;
  RunResult r;
  r.iterations = planner->numIterations();
  r.iter_per_s = r.iterations / cpu_s;
  r.iter_per_s_wall = r.iterations / wall_s;
  const double c = planner->bestCost().value();
  if (std::isfinite(c)) r.cost = c;
  r.checks_per_iter = double(validator->calls) / std::max(1u, r.iterations);
  ob::PlannerData data(si);
  planner->getPlannerData(data);
  r.nodes = data.numVertices();
  return r;
}

std::string json_number(double v) {
  if (!std::isfinite(v)) return "null";
  char buf[64];
  std::snprintf(buf, sizeof(buf), "%.6g", v);
  return buf;
}

}  // namespace

int main(int argc, char** argv) {
  std::vector<unsigned> iteration_counts = {450, 2000, 10000};
  unsigned seeds = 10;
  std::string only;  // profiling aid: run one planner only (revisit, ompl or map)
  for (int i = 1; i < argc; ++i) {
    if (!std::strcmp(argv[i], "--tiny")) {
      iteration_counts = {60};
      seeds = 1;
    } else if (!std::strcmp(argv[i], "--seeds") && i + 1 < argc) {
      seeds = unsigned(std::atoi(argv[++i]));
    } else if (!std::strcmp(argv[i], "--cells-per-radius") && i + 1 < argc) {
      g_cells_per_radius = unsigned(std::atoi(argv[++i]));
    } else if (!std::strcmp(argv[i], "--only") && i + 1 < argc) {
      only = argv[++i];
    } else if (!std::strcmp(argv[i], "--iterations") && i + 1 < argc) {
      iteration_counts.clear();
      for (char* tok = std::strtok(argv[++i], ","); tok; tok = std::strtok(nullptr, ",")) {
        iteration_counts.push_back(unsigned(std::atoi(tok)));
      }
    } else {
      std::fprintf(stderr, "usage: %s [--tiny] [--seeds N] [--iterations a,b,c]\n", argv[0]);
      return 2;
    }
  }
  if (seeds == 0 || iteration_counts.empty()) return 2;
  ompl::msg::setLogLevel(ompl::msg::LOG_WARN);
  ompl::RNG::setSeed(1);

  const BoxWorld world;
  BoxWorldChecker analytic(world);

  // The same world as a voxel map (every voxel overlapping a box occupied), for the map section.
  using revisit::map::VoxelState;
  revisit::test::DenseVoxelMap map(kMapRes_m, {0, 0, 0}, {200, 120, 30}, VoxelState::kFree,
                                   VoxelState::kFree);
  for (const auto& b : world.boxes()) {
    map.fill_box({float(b.min[0]), float(b.min[1]), float(b.min[2])},
                 {float(b.max[0]), float(b.max[1]), float(b.max[2])}, VoxelState::kOccupied);
  }
  revisit::plan::MapCheckerConfig mc;
  mc.body.shape = revisit::plan::BodyConfig::Shape::kBox;
  mc.body.half_extents_m = {float(BoxWorld::kRobotHalf_m), float(BoxWorld::kRobotHalf_m),
                            float(BoxWorld::kRobotHalf_m)};
  mc.bounds = revisit_config(world, 1).bounds;
  revisit::plan::MapEdgeChecker map_checker;
  if (map_checker.init(mc, &map) != revisit::Status::kOk) return 1;

  std::printf(
      "revisit-bench-plan: %u seed(s); world 20x12x3 m, %zu boxes, cube robot %.1f m;"
      " range = radius = %.1f m, goal within %.1f m, goal bias %.2f\n",
      seeds, world.boxes().size(), 2 * BoxWorld::kRobotHalf_m, kRange_m, kGoalTolerance_m,
      kGoalBias);
  struct Series {
    std::vector<double> rate, wall_rate, cost, us_median, us_p99, checks, nodes;
    double us_max = 0, us_max_wall = 0;
    std::uint64_t truncated = 0;
    void add(const RunResult& r) {
      rate.push_back(r.iter_per_s);
      wall_rate.push_back(r.iter_per_s_wall);
      cost.push_back(r.cost);
      us_median.push_back(r.iter_us_median);
      us_p99.push_back(r.iter_us_p99);
      checks.push_back(r.checks_per_iter);
      nodes.push_back(double(r.nodes));
      us_max = std::max(us_max, r.iter_us_max);
      us_max_wall = std::max(us_max_wall, r.iter_us_max_wall);
      truncated += r.truncated;
    }
  };
  std::vector<Series> rv_all, om_all, mp_all;
  for (const unsigned n : iteration_counts) {
    Series rv, om, mp;
    for (unsigned s = 0; s < seeds; ++s) {
      if (only.empty() || only == "revisit") {
        rv.add(run_revisit(world, analytic, &analytic.calls, n, 1000 + s));
      }
      if (only.empty() || only == "ompl") om.add(run_ompl(world, n));
      if (only.empty() || only == "map") {
        std::uint64_t map_checks = 0;
        mp.add(run_revisit(world, map_checker, &map_checks, n, 1000 + s));
      }
    }
    rv_all.push_back(rv);
    om_all.push_back(om);
    mp_all.push_back(mp);
  }
  if (!only.empty()) {  // one planner: its median rate and per-iteration median only
    for (std::size_t i = 0; i < iteration_counts.size(); ++i) {
      const Series& s = only == "ompl" ? om_all[i] : (only == "map" ? mp_all[i] : rv_all[i]);
      std::printf("%s %u: %.0f it/s, median iteration %.3f us\n", only.c_str(), iteration_counts[i],
                  median(s.rate), s.us_median.empty() ? 0.0 : median(s.us_median));
    }
    return 0;
  }

  std::printf(
      "\nSame problem, same exact box-world collision function (rates per second of "
      "thread CPU time; wall-clock in brackets):\n");
  std::printf("%6s | %12s %12s %6s | %12s %12s | %8s %8s %6s | %11s | %13s\n", "iters",
              "revisit it/s", "ompl it/s", "ratio", "[rv wall]", "[om wall]", "rv cost", "om cost",
              "diff", "checks/it", "nodes rv/om");
  for (std::size_t i = 0; i < iteration_counts.size(); ++i) {
    const Series &rv = rv_all[i], &om = om_all[i];
    const double rc = median(rv.cost), oc = median(om.cost);
    std::printf(
        "%6u | %12.0f %12.0f %6.2f | %12.0f %12.0f | %8.3f %8.3f %5.1f%% | %5.2f/%5.2f |"
        " %6.0f/%6.0f\n",
        iteration_counts[i], median(rv.rate), median(om.rate), median(rv.rate) / median(om.rate),
        median(rv.wall_rate), median(om.wall_rate), rc, oc, 100.0 * (rc - oc) / oc,
        median(rv.checks), median(om.checks), median(rv.nodes), median(om.nodes));
  }
  std::printf(
      "\nRevisit, one iteration (wall clock; each iteration timed in 3 identical repeat runs and "
      "the fastest counted, so preemption by other processes drops out; max over all seeds; "
      "[max wall]: the first repeat alone, preemption included):\n");
  std::printf("%6s | %10s %10s %12s %12s | %s\n", "iters", "median us", "p99 us", "max us",
              "[max wall]", "iterations that hit max_neighbours");
  for (std::size_t i = 0; i < iteration_counts.size(); ++i) {
    const Series& rv = rv_all[i];
    std::printf("%6u | %10.2f %10.2f %12.1f %12.1f | %llu\n", iteration_counts[i],
                median(rv.us_median), median(rv.us_p99), rv.us_max, rv.us_max_wall,
                static_cast<unsigned long long>(rv.truncated));
  }
  std::printf(
      "\nRevisit with its own map-based checking (MapEdgeChecker: libccd GJK, cube body, "
      "on a %.1f m voxel map of the same world):\n",
      double(kMapRes_m));
  std::printf("%6s | %12s %8s | %10s %10s %12s %12s\n", "iters", "it/s", "cost", "median us",
              "p99 us", "max us", "[max wall]");
  for (std::size_t i = 0; i < iteration_counts.size(); ++i) {
    const Series& mp = mp_all[i];
    std::printf("%6u | %12.0f %8.3f | %10.2f %10.2f %12.1f %12.1f\n", iteration_counts[i],
                median(mp.rate), median(mp.cost), median(mp.us_median), median(mp.us_p99),
                mp.us_max, mp.us_max_wall);
  }
  std::printf("cost: best path length to the goal, median over seeds (null/inf: no path yet)\n");

  std::string json = "{\"runs\":[";
  for (std::size_t i = 0; i < iteration_counts.size(); ++i) {
    const Series &rv = rv_all[i], &om = om_all[i], &mp = mp_all[i];
    json += std::string(i ? "," : "") + "{\"iterations\":" + std::to_string(iteration_counts[i]) +
            ",\"revisit_iter_per_s\":" + json_number(median(rv.rate)) +
            ",\"ompl_iter_per_s\":" + json_number(median(om.rate)) +
            ",\"ratio\":" + json_number(median(rv.rate) / median(om.rate)) +
            ",\"revisit_cost\":" + json_number(median(rv.cost)) +
            ",\"ompl_cost\":" + json_number(median(om.cost)) +
            ",\"revisit_iter_us_max\":" + json_number(rv.us_max) +
            ",\"revisit_iter_us_median\":" + json_number(median(rv.us_median)) +
            ",\"revisit_iter_us_p99\":" + json_number(median(rv.us_p99)) +
            ",\"revisit_iter_us_max_wall\":" + json_number(rv.us_max_wall) +
            ",\"ratio_wall\":" + json_number(median(rv.wall_rate) / median(om.wall_rate)) +
            ",\"revisit_map_iter_per_s\":" + json_number(median(mp.rate)) +
            ",\"revisit_map_cost\":" + json_number(median(mp.cost)) +
            ",\"revisit_map_iter_us_max\":" + json_number(mp.us_max) + "}";
  }
  json += "]}";
  std::printf("%s\n", json.c_str());
  return 0;
}
