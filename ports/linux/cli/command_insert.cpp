// revisit insert: integrate an OctoMap scan graph into a DynamicMap, report throughput and
// memory, and optionally export the map.
#include <time.h>

#include <algorithm>
#include <chrono>
#include <cmath>
#include <cstdio>
#include <memory>
#include <string>

#include "core/map/dynamic_map.hpp"
#include "ports/linux/cli/command.hpp"
#include "ports/linux/cli/progress.hpp"
#include "ports/linux/io/map_export.hpp"
#include "ports/linux/io/map_file_io.hpp"
#include "ports/linux/io/scan_graph_reader.hpp"

namespace revisit::cli {
namespace {

using Clock = std::chrono::steady_clock;

double seconds_since(Clock::time_point start) {
  return std::chrono::duration<double>(Clock::now() - start).count();
}

// This thread's CPU time: on a shared machine it shows the work apart from waiting.
double thread_cpu_s() {
  timespec ts{};
  clock_gettime(CLOCK_THREAD_CPUTIME_ID, &ts);
  return static_cast<double>(ts.tv_sec) + 1e-9 * static_cast<double>(ts.tv_nsec);
}

double mib(double bytes) { return bytes / (1024.0 * 1024.0); }

// Blocks of the box around every sensor origin grown by the max range: every voxel a scan can
// touch lies inside it. The pool memory is reserved, not touched, so an overestimate is cheap.
std::uint64_t blocks_for(const io::GraphLayout& layout, double res_m, double max_range_m) {
  const double block_m = res_m * map::kBlockDim;
  std::uint64_t blocks = 1;
  for (int a = 0; a < 3; ++a) {
    const double extent_m = layout.origin_max[a] - layout.origin_min[a] + 2.0 * max_range_m;
    blocks *= static_cast<std::uint64_t>(std::ceil(extent_m / block_m)) + 2;
  }
  return blocks;
}

void declare(FlagSet& flags) {
  flags.add_required_string("graph", "OctoMap binary scan graph (.graph) to integrate");
  flags.add_required_double("res", "voxel size in metres", 0.001, 100.0);
  flags.add_required_double("max-range",
                            "sensor max range in metres (a farther point: free up to it, no hit)",
                            0.001, 1.0e4);
  flags.add_enum("preset", "default", {"default", "fast"},
                 "sensor model preset (thesis Table 4.1)");
  flags.add_int("max-blocks", 0,
                "block pool capacity (8^3 voxels, 3 KiB each); 0 = the box around all sensor "
                "origins grown by max range, at most 1048576",
                0, 1 << 24);
  flags.add_output_file("out", "", "write the map (.rvm)");
  flags.add_output_file("export-bt", "", "write an OctoMap .bt (opens in octovis)");
  flags.add_output_file("export-ply", "", "write the occupied voxel centres as PLY");
  flags.add_bool("ascii-ply", false, "write the PLY as ASCII instead of binary");
}

int run(CommandContext& context) {
  const FlagSet& flags = context.flags;
  const std::string graph_path = flags.get_string("graph");
  const double res_m = flags.get_double("res");
  const double max_range_m = flags.get_double("max-range");

  // Validate the whole graph before touching anything.
  const Clock::time_point open_start = Clock::now();
  io::ScanGraphFile graph;
  io::GraphError graph_error;
  if (!graph.open(graph_path, &graph_error)) {
    return failure(context, graph_path + ": " + graph_error.text());
  }
  const io::GraphLayout& layout = graph.layout();
  std::printf("graph %s: %u scans, %llu points, %.1f MiB, validated in %.2f s\n",
              graph_path.c_str(), layout.node_count,
              static_cast<unsigned long long>(layout.total_points),
              mib(static_cast<double>(layout.file_bytes)), seconds_since(open_start));

  map::MapConfig config;
  config.resolution_m = static_cast<float>(res_m);
  config.params = flags.get_string("preset") == "fast" ? map::OccupancyParams::fast_preset()
                                                       : map::OccupancyParams::default_preset();
  const std::uint64_t wanted =
      flags.get_int("max-blocks") > 0
          ? static_cast<std::uint64_t>(flags.get_int("max-blocks"))
          : std::min<std::uint64_t>(blocks_for(layout, res_m, max_range_m), 1u << 20);
  config.block_capacity = static_cast<std::uint32_t>(std::max<std::uint64_t>(wanted, 1));
  // The dense per-scan grid (rays within max range of their origin trace without block
  // look-ups) when it costs at most 64 MiB more than the map without it.
  {
    map::MapConfig with_grid = config;
    with_grid.local_range_m = static_cast<float>(max_range_m);
    const std::size_t plain = map::DynamicMap::required_bytes(config);
    const std::size_t dense = map::DynamicMap::required_bytes(with_grid);
    if (plain != 0 && dense != 0 && dense - plain <= (std::size_t{64} << 20)) config = with_grid;
  }
  const std::size_t bytes = map::DynamicMap::required_bytes(config);
  if (bytes == 0) return failure(context, "invalid map configuration");
  std::unique_ptr<std::uint8_t[]> memory(new (std::nothrow) std::uint8_t[bytes]);
  if (memory == nullptr) {
    return failure(context, "cannot allocate " + std::to_string(bytes) +
                                " bytes for the map; lower --max-blocks");
  }
  map::DynamicMap map;
  const Status init = map.init(config, memory.get(), bytes);
  if (init != Status::kOk) {
    return failure(context, std::string("map init failed: ") + status_name(init));
  }
  std::printf("map: res %g m, preset %s, max range %g m, pool %u blocks (%.1f MiB reserved)\n",
              res_m, flags.get_string("preset").c_str(), max_range_m, config.block_capacity,
              mib(static_cast<double>(bytes)));

  std::fflush(stdout);
  Progress progress("insert", layout.node_count, "scans");
  io::Scan scan;
  double insert_s = 0.0;
  double insert_cpu_s = 0.0;
  std::uint64_t points = 0;
  std::uint32_t scans = 0;
  bool capacity_reported = false;
  const Clock::time_point run_start = Clock::now();
  while (graph.next(&scan, &graph_error)) {
    const Clock::time_point t0 = Clock::now();
    const double cpu0 = thread_cpu_s();
    const Status s = map.insert_scan(scan.origin, scan.points_xyz.data(), scan.point_count(),
                                     static_cast<float>(max_range_m));
    insert_cpu_s += thread_cpu_s() - cpu0;
    insert_s += seconds_since(t0);
    points += scan.point_count();
    ++scans;
    if (s == Status::kCapacity && !capacity_reported) {
      capacity_reported = true;
      std::fprintf(stderr,
                   "\nrevisit insert: scan %u: the block pool is full (%u blocks); further "
                   "updates outside the allocated blocks are dropped and counted\n",
                   scans - 1, config.block_capacity);
    } else if (s != Status::kOk && s != Status::kCapacity) {
      return failure(
          context, "scan " + std::to_string(scans - 1) + ": insert_scan failed: " + status_name(s));
    }
    progress.update(scans);
  }
  progress.finish();
  if (!graph_error.message.empty()) {
    return failure(context, graph_path + ": " + graph_error.text());
  }
  const double total_s = seconds_since(run_start);

  const map::MapStats st = map.stats();
  std::uint64_t occupied = 0;
  map.for_each_known_voxel([&](const map::VoxelKey&, const map::Voxel& v) {
    occupied += map::state_of(v) == map::VoxelState::kOccupied ? 1 : 0;
  });
  std::printf("integrated %u scans, %llu points in %.3f s of insert_scan (%.2f s with reading)\n",
              scans, static_cast<unsigned long long>(points), insert_s, total_s);
  std::printf(
      "throughput: %.1f scans/s, %.3f Mpoints/s (wall); %.1f scans/s, %.3f Mpoints/s "
      "(thread CPU time, %.3f s)\n",
      insert_s > 0 ? scans / insert_s : 0.0,
      insert_s > 0 ? static_cast<double>(points) / insert_s * 1e-6 : 0.0,
      insert_cpu_s > 0 ? scans / insert_cpu_s : 0.0,
      insert_cpu_s > 0 ? static_cast<double>(points) / insert_cpu_s * 1e-6 : 0.0, insert_cpu_s);
  std::printf("known voxels: %llu (%llu occupied, %llu free) in %u of %u blocks\n",
              static_cast<unsigned long long>(st.known_voxels),
              static_cast<unsigned long long>(occupied),
              static_cast<unsigned long long>(st.known_voxels - occupied), st.blocks_used,
              st.block_capacity);
  std::printf("memory: %.1f MiB in use (%.2f bytes per known voxel), %.1f MiB reserved\n",
              mib(static_cast<double>(st.bytes_in_use)),
              st.known_voxels > 0
                  ? static_cast<double>(st.bytes_in_use) / static_cast<double>(st.known_voxels)
                  : 0.0,
              mib(static_cast<double>(st.bytes_reserved)));
  std::printf(
      "rejected points: %llu non-finite, %llu out of extent, %llu zero length; "
      "dropped updates: %llu\n",
      static_cast<unsigned long long>(st.rejected_non_finite),
      static_cast<unsigned long long>(st.rejected_out_of_extent),
      static_cast<unsigned long long>(st.rejected_zero_length),
      static_cast<unsigned long long>(st.dropped_updates));

  std::string error;
  const std::string out_path = flags.get_string("out");
  if (!out_path.empty()) {
    if (!io::save_map_file(map, out_path, &error)) return failure(context, error);
    context.outputs.wrote(out_path, "Revisit map, " + std::to_string(st.blocks_used) + " blocks");
  }
  const std::string bt_path = flags.get_string("export-bt");
  if (!bt_path.empty()) {
    io::ExportCounts counts;
    if (!io::write_bt(map, bt_path, &counts, &error)) return failure(context, error);
    if (counts.voxels_outside_octomap > 0) {
      std::fprintf(stderr,
                   "revisit insert: %llu voxels lie beyond OctoMap's extent and are not "
                   "in %s\n",
                   static_cast<unsigned long long>(counts.voxels_outside_octomap), bt_path.c_str());
    }
    context.outputs.wrote(
        bt_path, "OctoMap tree, " + std::to_string(counts.voxels_written) + " known voxels");
  }
  const std::string ply_path = flags.get_string("export-ply");
  if (!ply_path.empty()) {
    std::uint64_t n = 0;
    if (!io::write_occupied_ply(map, ply_path, flags.get_bool("ascii-ply"), &n, &error)) {
      return failure(context, error);
    }
    context.outputs.wrote(ply_path, "PLY, " + std::to_string(n) + " occupied voxel centres");
  }

  if (st.dropped_updates > 0) {
    return failure(context, "the block pool was too small: " + std::to_string(st.dropped_updates) +
                                " voxel updates were dropped; rerun with a larger --max-blocks "
                                "(used " +
                                std::to_string(st.blocks_used) + ")");
  }
  return kExitOk;
}

}  // namespace

const Command& command_insert() {
  static const Command command{"insert", "integrate an OctoMap scan graph into a map", declare,
                               run};
  return command;
}

}  // namespace revisit::cli
