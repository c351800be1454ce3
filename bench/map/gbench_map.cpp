// revisit-gbench-map: Google Benchmark of DynamicMap::insert_scan on a synthetic depth scan of a
// closed room (320 x 240 rays, 90 x 60 degrees, 6 m max range, like W1's camera). Reports the
// median over repetitions and the slowest single call (max_call_us), since the core promises a
// bounded worst case, not just a good average. Times are thread CPU time (manual time).
#include <benchmark/benchmark.h>
#include <time.h>

#include <algorithm>
#include <chrono>
#include <cmath>
#include <memory>
#include <vector>

#include "core/map/dynamic_map.hpp"

namespace {

struct SyntheticScan {
  float origin[3] = {0.03f, 0.02f, 1.41f};
  std::vector<float> points_xyz;
};

// Rays through the pixel centres of a 320 x 240 camera looking along +x with a slight yaw,
// ending on the walls of a 10 x 8 x 3 m room (so some points lie beyond 6 m).
SyntheticScan make_scan() {
  SyntheticScan scan;
  const double lo[3] = {-5.01, -4.02, -0.03}, hi[3] = {4.99, 3.98, 2.97};
  const int width = 320, height = 240;
  const double hfov = 90.0 * M_PI / 180.0, vfov = 60.0 * M_PI / 180.0, yaw = 0.2;
  const double fx = (width / 2.0) / std::tan(hfov / 2.0),
               fy = (height / 2.0) / std::tan(vfov / 2.0);
  for (int v = 0; v < height; ++v) {
    for (int u = 0; u < width; ++u) {
      const double ds[3] = {1.0, -((u + 0.5) - width / 2.0) / fx, -((v + 0.5) - height / 2.0) / fy};
      const double n = std::sqrt(ds[0] * ds[0] + ds[1] * ds[1] + ds[2] * ds[2]);
      const double d[3] = {(std::cos(yaw) * ds[0] - std::sin(yaw) * ds[1]) / n,
                           (std::sin(yaw) * ds[0] + std::cos(yaw) * ds[1]) / n, ds[2] / n};
      double t = 1e30;
      for (int a = 0; a < 3; ++a) {
        if (d[a] > 1e-12) t = std::min(t, (hi[a] - scan.origin[a]) / d[a]);
        if (d[a] < -1e-12) t = std::min(t, (lo[a] - scan.origin[a]) / d[a]);
      }
      for (int a = 0; a < 3; ++a)
        scan.points_xyz.push_back(static_cast<float>(scan.origin[a] + t * d[a]));
    }
  }
  return scan;
}

// The machine is shared: time is this thread's CPU time, not wall time.
double thread_cpu_s() {
  timespec ts{};
  clock_gettime(CLOCK_THREAD_CPUTIME_ID, &ts);
  return static_cast<double>(ts.tv_sec) + 1e-9 * static_cast<double>(ts.tv_nsec);
}

void BM_InsertScan(benchmark::State& state) {
  static const SyntheticScan scan = make_scan();
  const std::size_t count = scan.points_xyz.size() / 3;
  revisit::map::MapConfig config;
  config.resolution_m = static_cast<float>(state.range(0)) / 100.0f;
  config.block_capacity = 1u << 16;
  const std::size_t bytes = revisit::map::DynamicMap::required_bytes(config);
  std::unique_ptr<std::uint8_t[]> memory(new std::uint8_t[bytes]);
  revisit::map::DynamicMap map;
  if (map.init(config, memory.get(), bytes) != revisit::Status::kOk) {
    state.SkipWithError("init failed");
    return;
  }
  double max_call_s = 0.0;
  for (auto _ : state) {
    const double t0 = thread_cpu_s();
    const revisit::Status s = map.insert_scan(scan.origin, scan.points_xyz.data(), count, 6.0f);
    const double dt = thread_cpu_s() - t0;
    benchmark::DoNotOptimize(s);
    state.SetIterationTime(dt);
    max_call_s = std::max(max_call_s, dt);
  }
  state.SetItemsProcessed(static_cast<std::int64_t>(state.iterations()) *
                          static_cast<std::int64_t>(count));
  state.counters["max_call_us"] = benchmark::Counter(max_call_s * 1e6);
  state.counters["points"] = benchmark::Counter(static_cast<double>(count));
}

BENCHMARK(BM_InsertScan)
    ->Arg(10)  // resolution in cm
    ->Arg(5)
    ->UseManualTime()
    ->Unit(benchmark::kMillisecond)
    ->Repetitions(5)
    ->ComputeStatistics("max",
                        [](const std::vector<double>& v) {
                          return *std::max_element(v.begin(), v.end());
                        })
    ->ReportAggregatesOnly(true);

}  // namespace

BENCHMARK_MAIN();
