// revisit-bench-map: Revisit's DynamicMap and OctoMap (Debian liboctomap, default insertion)
// integrate the same pre-loaded scans in one run, on one core. Prints one human-readable line
// per workload and, as the last line, one JSON object (see bench/map/README.md).
#include <octomap/OcTree.h>
#include <octomap/ScanGraph.h>
#include <time.h>

#include <algorithm>
#include <chrono>
#include <cmath>
#include <cstdio>
#include <filesystem>
#include <memory>
#include <string>
#include <vector>

#include "bench/map/workloads.hpp"
#include "core/map/dynamic_map.hpp"
#include "ports/linux/cli/flags.hpp"
#include "ports/linux/io/scan_graph_reader.hpp"
#include "ports/linux/io/voxel_sets.hpp"

#ifndef REVISIT_WORKLOAD_DIR
#define REVISIT_WORKLOAD_DIR "bench-workloads"
#endif

namespace revisit::bench {
namespace {

// CPU time of this thread (robust against other processes on a shared machine) and wall time.
struct Timer {
  double cpu0 = cpu_now();
  std::chrono::steady_clock::time_point wall0 = std::chrono::steady_clock::now();
  static double cpu_now() {
    timespec ts{};
    clock_gettime(CLOCK_THREAD_CPUTIME_ID, &ts);
    return static_cast<double>(ts.tv_sec) + 1e-9 * static_cast<double>(ts.tv_nsec);
  }
  double cpu_s() const { return cpu_now() - cpu0; }
  double wall_s() const {
    return std::chrono::duration<double>(std::chrono::steady_clock::now() - wall0).count();
  }
};

// The scans of one graph, in memory twice: as packed floats for Revisit and as world-frame
// octomap::Pointcloud for OctoMap (same float values), so that neither timing includes loading.
struct LoadedGraph {
  std::string name;
  std::vector<io::Scan> scans;
  std::vector<octomap::Pointcloud> clouds;
  std::uint64_t points = 0;
};

struct Run {
  std::string name;
  double res_m = 0.0;
  double max_range_m = 0.0;
};

struct Result {
  Run run;
  std::uint64_t points = 0;
  double revisit_cpu_s = 0.0, revisit_wall_s = 0.0;
  double octomap_cpu_s = 0.0, octomap_wall_s = 0.0;
  bool have_octomap = false;
  double jaccard_occupied = 0.0, jaccard_free = 0.0;
  std::uint64_t revisit_occupied = 0, revisit_free = 0, octomap_occupied = 0, octomap_free = 0;
  double bytes_per_known_voxel = 0.0;
  map::MapStats stats;
  int simd_lanes = 0;
};

bool load_graph(const std::string& name, const std::string& path, LoadedGraph* out,
                std::string* error) {
  io::GraphError graph_error;
  io::GraphLayout layout;
  out->name = name;
  if (!io::read_scan_graph_file(path, &out->scans, &layout, &graph_error)) {
    *error = path + ": " + graph_error.text();
    return false;
  }
  out->clouds.clear();
  out->clouds.resize(out->scans.size());
  out->points = 0;
  for (std::size_t i = 0; i < out->scans.size(); ++i) {
    const io::Scan& s = out->scans[i];
    octomap::Pointcloud& cloud = out->clouds[i];
    cloud.reserve(s.point_count());
    for (std::size_t j = 0; j < s.point_count(); ++j) {
      cloud.push_back(s.points_xyz[3 * j], s.points_xyz[3 * j + 1], s.points_xyz[3 * j + 2]);
    }
    out->points += s.point_count();
  }
  return true;
}

// Blocks of the bounding box of every voxel the scans can touch (origins and endpoints cut at
// max range): an exact upper bound, so the pool cannot run out.
std::uint32_t blocks_for(const LoadedGraph& graph, double res_m, double max_range_m) {
  double lo[3] = {1e30, 1e30, 1e30}, hi[3] = {-1e30, -1e30, -1e30};
  auto grow = [&](double x, double y, double z) {
    const double p[3] = {x, y, z};
    for (int a = 0; a < 3; ++a) {
      lo[a] = std::min(lo[a], p[a]);
      hi[a] = std::max(hi[a], p[a]);
    }
  };
  for (const io::Scan& s : graph.scans) {
    const double o[3] = {s.origin[0], s.origin[1], s.origin[2]};
    grow(o[0], o[1], o[2]);
    for (std::size_t j = 0; j < s.point_count(); ++j) {
      double d[3] = {s.points_xyz[3 * j] - o[0], s.points_xyz[3 * j + 1] - o[1],
                     s.points_xyz[3 * j + 2] - o[2]};
      const double len = std::sqrt(d[0] * d[0] + d[1] * d[1] + d[2] * d[2]);
      if (!std::isfinite(len)) continue;
      const double scale = len > max_range_m ? max_range_m / len : 1.0;
      grow(o[0] + d[0] * scale, o[1] + d[1] * scale, o[2] + d[2] * scale);
    }
  }
  const double block_m = res_m * map::kBlockDim;
  std::uint64_t blocks = 1;
  for (int a = 0; a < 3; ++a) {
    blocks *=
        static_cast<std::uint64_t>(std::floor(hi[a] / block_m) - std::floor(lo[a] / block_m)) +
        3;  // +1 for the inclusive range, +2 for rounding at the faces
  }
  return static_cast<std::uint32_t>(std::min<std::uint64_t>(blocks, 1u << 24));
}

double median(std::vector<double> v) {
  std::sort(v.begin(), v.end());
  return v[v.size() / 2];
}

std::unique_ptr<octomap::OcTree> make_octree(double res_m) {
  auto tree = std::make_unique<octomap::OcTree>(res_m);
  tree->setProbHit(0.7);
  tree->setProbMiss(0.4);
  tree->setClampingThresMin(0.1192);
  tree->setClampingThresMax(0.971);
  tree->setOccupancyThres(0.5);
  return tree;
}

// Integrates every scan into a fresh DynamicMap and (with_octomap) a fresh OcTree, `repeat`
// times. The libraries alternate scan by scan, each call timed on its own, so that a change in
// the machine's load during the run affects both alike (the machine is shared); this costs
// each library its cache state at every scan, a small handicap that falls on both.
bool run_both(const LoadedGraph& graph, const Run& run, int repeat, bool with_octomap,
              bool local_grid, bool simd, std::uint32_t max_lanes, Result* result,
              map::DynamicMap* map, std::unique_ptr<std::uint8_t[]>* memory,
              std::unique_ptr<octomap::OcTree>* tree, std::string* error) {
  map::MapConfig config;
  config.resolution_m = static_cast<float>(run.res_m);
  config.params = map::OccupancyParams::default_preset();
  config.block_capacity = blocks_for(graph, run.res_m, run.max_range_m);
  // The dense per-scan grid covers every ray of the workload (cut at its max range).
  // The hashed scratch and its block cache then only serve rays the grid cannot take (none
  // here), and the index needs no more slots than the pool (one probe per block and scan).
  config.local_range_m = local_grid ? static_cast<float>(run.max_range_m) : 0.0f;
  if (local_grid) {
    config.scan_block_capacity = 64;
    config.block_cache_bits = 0;
    config.hash_capacity = config.block_capacity;
    config.local_simd = simd;
    config.local_simd_max_lanes = max_lanes;
  }
  const std::size_t bytes = map::DynamicMap::required_bytes(config);
  memory->reset(new std::uint8_t[bytes]);
  const float max_range = static_cast<float>(run.max_range_m);
  std::vector<double> revisit_cpu, revisit_wall, octomap_cpu, octomap_wall;
  for (int r = 0; r < repeat; ++r) {
    const Status init = map->init(config, memory->get(), bytes);
    if (init != Status::kOk) {
      *error = std::string("DynamicMap::init: ") + status_name(init);
      return false;
    }
    if (with_octomap) *tree = make_octree(run.res_m);
    double rc = 0, rw = 0, oc = 0, ow = 0;
    for (std::size_t i = 0; i < graph.scans.size(); ++i) {
      const io::Scan& s = graph.scans[i];
      const Timer revisit_timer;
      const Status st = map->insert_scan(s.origin, s.points_xyz.data(), s.point_count(), max_range);
      rc += revisit_timer.cpu_s();
      rw += revisit_timer.wall_s();
      if (st != Status::kOk) {
        *error = std::string("insert_scan: ") + status_name(st);
        return false;
      }
      if (with_octomap) {
        const Timer octomap_timer;
        // Default insertion: lazy_eval = false, discretize = false.
        (*tree)->insertPointCloud(graph.clouds[i],
                                  octomap::point3d(s.origin[0], s.origin[1], s.origin[2]),
                                  run.max_range_m);
        oc += octomap_timer.cpu_s();
        ow += octomap_timer.wall_s();
      }
    }
    revisit_cpu.push_back(rc);
    revisit_wall.push_back(rw);
    octomap_cpu.push_back(oc);
    octomap_wall.push_back(ow);
  }
  result->revisit_cpu_s = median(revisit_cpu);
  result->revisit_wall_s = median(revisit_wall);
  result->stats = map->stats();
  result->simd_lanes = map->simd_lanes();
  if (with_octomap) {
    result->octomap_cpu_s = median(octomap_cpu);
    result->octomap_wall_s = median(octomap_wall);
    result->have_octomap = true;
  }
  return true;
}

// Two scans of a closed 8 x 6 x 3 m room from a yawed sensor, written with liboctomap: a graph
// that exercises the whole pipeline (transforms, max-range cuts, both libraries) in a second.
bool write_synthetic_graph(const std::string& path, std::string* error) {
  octomap::ScanGraph graph;
  const double room_lo[3] = {-4.01, -3.02, -0.03}, room_hi[3] = {3.99, 2.98, 2.97};
  for (int scan = 0; scan < 2; ++scan) {
    const double o[3] = {0.03 + 0.9 * scan, 0.02 - 0.4 * scan, 1.41};
    const double yaw = 0.3 + 1.2 * scan;
    const double c = std::cos(yaw), s = std::sin(yaw);
    auto* cloud = new octomap::Pointcloud();
    for (int i = 0; i < 96; ++i) {
      for (int j = 0; j < 48; ++j) {
        const double az = -M_PI + (i + 0.5) * (2 * M_PI / 96);
        const double el = -1.2 + (j + 0.5) * (2.4 / 48);
        const double ds[3] = {std::cos(el) * std::cos(az), std::cos(el) * std::sin(az),
                              std::sin(el)};
        const double dw[3] = {c * ds[0] - s * ds[1], s * ds[0] + c * ds[1], ds[2]};
        double t = 1e30;
        for (int a = 0; a < 3; ++a) {
          if (dw[a] > 1e-12) t = std::min(t, (room_hi[a] - o[a]) / dw[a]);
          if (dw[a] < -1e-12) t = std::min(t, (room_lo[a] - o[a]) / dw[a]);
        }
        cloud->push_back(static_cast<float>(t * ds[0]), static_cast<float>(t * ds[1]),
                         static_cast<float>(t * ds[2]));
      }
    }
    graph.addNode(cloud, octomap::pose6d(static_cast<float>(o[0]), static_cast<float>(o[1]),
                                         static_cast<float>(o[2]), 0.0, 0.0, yaw));
    graph.connectPrevious();
  }
  if (!graph.writeBinary(path)) {
    *error = "cannot write " + path;
    return false;
  }
  return true;
}

std::string json_number(double v, const char* format) {
  if (!std::isfinite(v)) return "null";
  char buffer[64];
  std::snprintf(buffer, sizeof(buffer), format, v);
  return buffer;
}

int bench_main(int argc, char** argv) {
  cli::FlagSet flags("bench-map",
                     "Revisit vs OctoMap (default insertion) on the shared workloads, one core");
  flags.add_string("workloads-dir", REVISIT_WORKLOAD_DIR,
                   "where the .graph workloads are found or generated");
  flags.add_bool("small", false, "only W1-small at 0.1 m (for callgrind instruction counts)");
  flags.add_bool("synthetic", false, "only a 2-scan synthetic graph (a smoke test)");
  flags.add_bool("no-octomap", false, "skip OctoMap (no ratio, no Jaccard)");
  flags.add_bool("no-local-grid", false,
                 "trace every ray in the hashed scratch (MapConfig::local_range_m = 0)");
  flags.add_bool("no-simd", false,
                 "the dense grid's scalar loop only (MapConfig::local_simd = false)");
  flags.add_int("simd-lanes", 0,
                "at most this many SIMD lanes: 4 (AVX2), 8 or 16 (AVX-512: one or two register "
                "sets); 0 = all",
                0, 16);
  flags.add_int("repeat", 1, "runs per library and workload; the median is reported", 1, 99);
  std::string error;
  bool help = false;
  if (!flags.parse(std::vector<std::string>(argv + 1, argv + argc), &error, &help)) {
    std::fprintf(stderr, "%s\n", error.c_str());
    return 2;
  }
  if (help) {
    std::fputs(flags.help_text().c_str(), stdout);
    return 0;
  }
  const std::string dir = flags.get_string("workloads-dir");
  const bool with_octomap = !flags.get_bool("no-octomap");
  const int repeat = static_cast<int>(flags.get_int("repeat"));
  const bool local_grid = !flags.get_bool("no-local-grid");
  const bool simd = !flags.get_bool("no-simd");
  const std::uint32_t max_lanes = static_cast<std::uint32_t>(flags.get_int("simd-lanes"));
  if (max_lanes != 0 && max_lanes != 4 && max_lanes != 8 && max_lanes != 16) {
    std::fprintf(stderr, "bench-map: --simd-lanes: 0, 4, 8 or 16, not %u\n", max_lanes);
    return 2;
  }

  std::vector<Run> runs;
  if (flags.get_bool("synthetic")) {
    runs = {{"synthetic", 0.1, 5.0}};
  } else if (flags.get_bool("small")) {
    runs = {{"W1-small", 0.1, 6.0}};
  } else {
    runs = {{"W1", 0.1, 6.0}, {"W1", 0.05, 6.0}, {"W2", 0.2, 30.0}};
  }

  std::vector<Result> results;
  LoadedGraph graph;
  for (const Run& run : runs) {
    if (graph.name != run.name) {
      std::string path;
      if (run.name == "synthetic") {
        std::filesystem::create_directories(dir);
        path = (std::filesystem::path(dir) / "synthetic.graph").string();
        if (!write_synthetic_graph(path, &error)) {
          std::fprintf(stderr, "revisit-bench-map: %s\n", error.c_str());
          return 1;
        }
      } else if (!ensure_workload(*find_workload(run.name), dir, &path, &error)) {
        std::fprintf(stderr, "revisit-bench-map: %s\n", error.c_str());
        return 1;
      }
      Timer load;
      graph = LoadedGraph{};
      if (!load_graph(run.name, path, &graph, &error)) {
        std::fprintf(stderr, "revisit-bench-map: %s\n", error.c_str());
        return 1;
      }
      std::printf("%s: %zu scans, %llu points loaded in %.1f s (not timed)\n", run.name.c_str(),
                  graph.scans.size(), static_cast<unsigned long long>(graph.points), load.wall_s());
      std::fflush(stdout);
    }

    Result result;
    result.run = run;
    result.points = graph.points;
    map::DynamicMap map;
    std::unique_ptr<std::uint8_t[]> memory;
    std::unique_ptr<octomap::OcTree> tree;
    if (!run_both(graph, run, repeat, with_octomap, local_grid, simd, max_lanes, &result, &map,
                  &memory, &tree, &error)) {
      std::fprintf(stderr, "revisit-bench-map: %s %g m: %s\n", run.name.c_str(), run.res_m,
                   error.c_str());
      return 1;
    }
    const io::VoxelSets ours = io::map_voxel_sets(map);
    result.revisit_occupied = ours.occupied.size();
    result.revisit_free = ours.free.size();
    result.bytes_per_known_voxel =
        static_cast<double>(result.stats.bytes_in_use) /
        static_cast<double>(std::max<std::uint64_t>(result.stats.known_voxels, 1));
    if (with_octomap) {
      const io::VoxelSets theirs = io::octree_voxel_sets(*tree);
      result.octomap_occupied = theirs.occupied.size();
      result.octomap_free = theirs.free.size();
      result.jaccard_occupied = io::jaccard(ours.occupied, theirs.occupied);
      result.jaccard_free = io::jaccard(ours.free, theirs.free);
    }

    const double pts = static_cast<double>(result.points);
    std::printf("%s %g m: revisit %.3f Mpts/s (cpu %.3f s, wall %.3f s)", run.name.c_str(),
                run.res_m, pts / result.revisit_cpu_s * 1e-6, result.revisit_cpu_s,
                result.revisit_wall_s);
    if (result.have_octomap) {
      std::printf(", octomap %.3f Mpts/s (cpu %.3f s, wall %.3f s), ratio %.2fx",
                  pts / result.octomap_cpu_s * 1e-6, result.octomap_cpu_s, result.octomap_wall_s,
                  result.octomap_cpu_s / result.revisit_cpu_s);
    }
    std::printf(
        "\n  revisit: %llu occupied, %llu free, %u of %u blocks, %.2f bytes/known voxel, "
        "rejected %llu, dropped %llu, scan scratch peak %u blocks, %llu flushes, %llu rays in "
        "the dense grid (SIMD lanes: %d)\n",
        static_cast<unsigned long long>(result.revisit_occupied),
        static_cast<unsigned long long>(result.revisit_free), result.stats.blocks_used,
        result.stats.block_capacity, result.bytes_per_known_voxel,
        static_cast<unsigned long long>(result.stats.rejected_non_finite +
                                        result.stats.rejected_out_of_extent +
                                        result.stats.rejected_zero_length),
        static_cast<unsigned long long>(result.stats.dropped_updates),
        result.stats.scan_blocks_peak, static_cast<unsigned long long>(result.stats.scan_flushes),
        static_cast<unsigned long long>(result.stats.local_rays), result.simd_lanes);
    if (result.have_octomap) {
      std::printf("  octomap: %llu occupied, %llu free; jaccard occupied %.5f, free %.5f\n",
                  static_cast<unsigned long long>(result.octomap_occupied),
                  static_cast<unsigned long long>(result.octomap_free), result.jaccard_occupied,
                  result.jaccard_free);
    }
    std::fflush(stdout);
    results.push_back(result);
  }

  std::string json = "{\"workloads\":[";
  for (std::size_t i = 0; i < results.size(); ++i) {
    const Result& r = results[i];
    const double pts = static_cast<double>(r.points);
    const double nan = std::nan("");
    json += i == 0 ? "{" : ",{";
    json += "\"name\":\"" + r.run.name + "\"";
    json += ",\"res\":" + json_number(r.run.res_m, "%g");
    json += ",\"revisit_pts_per_s\":" + json_number(pts / r.revisit_cpu_s, "%.0f");
    json += ",\"octomap_pts_per_s\":" +
            json_number(r.have_octomap ? pts / r.octomap_cpu_s : nan, "%.0f");
    json += ",\"ratio\":" +
            json_number(r.have_octomap ? r.octomap_cpu_s / r.revisit_cpu_s : nan, "%.3f");
    json +=
        ",\"jaccard_occupied\":" + json_number(r.have_octomap ? r.jaccard_occupied : nan, "%.5f");
    json += ",\"jaccard_free\":" + json_number(r.have_octomap ? r.jaccard_free : nan, "%.5f");
    json += ",\"bytes_per_known_voxel\":" + json_number(r.bytes_per_known_voxel, "%.3f");
    json += "}";
  }
  json += "]}";
  std::printf("%s\n", json.c_str());
  return 0;
}

}  // namespace
}  // namespace revisit::bench

int main(int argc, char** argv) { return revisit::bench::bench_main(argc, argv); }
