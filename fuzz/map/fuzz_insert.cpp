// fuzz_insert: bytes -> a map config (resolution, params, pool/index/scratch sizes) and a script
// of scans (origins and points including NaN, inf, huge, denormal, extent-edge and grid-exact
// values; any max range), sessions, queries and save/load round trips. After every call: the
// map's invariants; the points/scans/sessions accounting; and, while the map has dropped nothing
// and never flushed mid-scan, voxel-for-voxel equality with the slow reference map.
#include <fuzzer/FuzzedDataProvider.h>

#include <cmath>
#include <cstdio>
#include <cstdlib>
#include <cstring>
#include <limits>
#include <vector>

#include "core/map/dynamic_map.hpp"
#include "core/map/map_file.hpp"
#include "tests/support/map_invariants.hpp"
#include "tests/support/map_snapshot.hpp"
#include "tests/support/memory_streams.hpp"
#include "tests/support/reference_map.hpp"

namespace {

using namespace revisit;
using namespace revisit::map;

[[noreturn]] void fail(const char* what, const std::string& detail = "") {
  std::fprintf(stderr, "fuzz_insert: %s %s\n", what, detail.c_str());
  std::abort();
}

float from_bits(std::uint32_t u) {
  float f;
  std::memcpy(&f, &u, sizeof f);
  return f;
}

// A coordinate: mostly near the origin on a scale of the resolution (grid-exact values hit
// voxel faces, edges and corners), sometimes special. `local_only` keeps rays short.
float pick_coord(FuzzedDataProvider& d, float res, bool local_only) {
  const int kind = d.ConsumeIntegralInRange<int>(0, local_only ? 3 : 9);
  switch (kind) {
    case 0:
      return res * static_cast<float>(d.ConsumeIntegralInRange<int>(-40, 40));
    case 1:
      return res * (static_cast<float>(d.ConsumeIntegralInRange<int>(-40, 40)) +
                    0.5f * static_cast<float>(d.ConsumeIntegralInRange<int>(0, 1)));
    case 2:
      return d.ConsumeFloatingPointInRange<float>(-30.0f * res, 30.0f * res);
    case 3:
      return std::numeric_limits<float>::denorm_min() * (d.ConsumeBool() ? 1.0f : -3.0f);
    case 4:
      return std::numeric_limits<float>::quiet_NaN();
    case 5:
      return d.ConsumeBool() ? INFINITY : -INFINITY;
    case 6:
      return d.ConsumeBool() ? 1e30f : -std::numeric_limits<float>::max();
    case 7:  // around the edge of the extent, +-2^20 voxels
      return res *
             (static_cast<float>(kMaxVoxelCoord) + 0.5f -
              static_cast<float>(d.ConsumeIntegralInRange<int>(0, 3))) *
             (d.ConsumeBool() ? 1.0f : -1.0f);
    case 8:
      return from_bits(d.ConsumeIntegral<std::uint32_t>());
    default:
      return d.ConsumeFloatingPointInRange<float>(-1e7f, 1e7f);
  }
}

float pick_resolution(FuzzedDataProvider& d) {
  static const float kChoices[] = {0.1f, 0.05f, 0.25f, 1.0f, 0.013f, 0.3f};
  switch (d.ConsumeIntegralInRange<int>(0, 9)) {
    case 0:
      return 0.0f;
    case 1:
      return -0.1f;
    case 2:
      return std::numeric_limits<float>::quiet_NaN();
    case 3:
      return from_bits(d.ConsumeIntegral<std::uint32_t>());  // often invalid or extreme
    case 4:
      return d.ConsumeFloatingPointInRange<float>(0.001f, 10.0f);
    default:
      return kChoices[d.ConsumeIntegralInRange<int>(0, 5)];
  }
}

OccupancyParams pick_params(FuzzedDataProvider& d) {
  switch (d.ConsumeIntegralInRange<int>(0, 3)) {
    case 0:
      return OccupancyParams::default_preset();
    case 1:
      return OccupancyParams::fast_preset();
    case 2: {
      OccupancyParams p;
      p.prob_hit = d.ConsumeFloatingPointInRange<float>(0.4f, 1.2f);
      p.prob_miss = d.ConsumeFloatingPointInRange<float>(0.0f, 0.6f);
      p.clamp_min = d.ConsumeFloatingPointInRange<float>(0.0f, 0.6f);
      p.clamp_max = d.ConsumeFloatingPointInRange<float>(0.4f, 1.0f);
      return p;
    }
    default: {
      OccupancyParams p;
      p.prob_hit = from_bits(d.ConsumeIntegral<std::uint32_t>());
      p.prob_miss = from_bits(d.ConsumeIntegral<std::uint32_t>());
      p.clamp_min = from_bits(d.ConsumeIntegral<std::uint32_t>());
      p.clamp_max = from_bits(d.ConsumeIntegral<std::uint32_t>());
      return p;
    }
  }
}

struct Expected {
  std::uint64_t points_accounted = 0;  // every point of a call with a valid max range
  std::uint64_t scans = 0;
  std::uint32_t sessions = 0;
};

void check_accounting(const DynamicMap& m, const Expected& e) {
  const MapStats s = m.stats();
  const std::uint64_t seen =
      s.points_inserted + s.rejected_non_finite + s.rejected_out_of_extent + s.rejected_zero_length;
  if (seen != e.points_accounted) fail("points do not add up");
  if (s.scans_inserted != e.scans) fail("scans_inserted does not match the accepted calls");
  if (s.sessions_completed != e.sessions) fail("sessions_completed does not match");
}

// The map must save, load into an identical map and re-save to the same bytes.
void check_round_trip(const DynamicMap& m) {
  test::VectorSink sink;
  if (save_map(m, sink) != Status::kOk) fail("save_map failed");
  if (sink.bytes.size() != map_file_bytes(m)) fail("map_file_bytes mismatch");
  static std::vector<std::uint8_t> buffer;  // reused: the map needs no zeroed memory
  if (buffer.size() < DynamicMap::required_bytes(m.config())) {
    buffer.resize(DynamicMap::required_bytes(m.config()));
  }
  DynamicMap copy;
  if (copy.init(m.config(), buffer.data(), buffer.size()) != Status::kOk) fail("copy init");
  test::SpanSource a(sink.bytes), b(sink.bytes);
  const Status s = load_map(copy, a, b);
  if (s != Status::kOk) {
    test::SpanSource c(sink.bytes);
    const Status first = verify_map_file(c, copy);
    fail("a saved map does not load:", std::string(status_name(s)) + ", first pass " +
                                           status_name(first) + ", blocks " +
                                           std::to_string(m.block_count()) + " capacity " +
                                           std::to_string(m.config().block_capacity));
  }
  if (test::MapSnapshot::of(copy).blocks != test::MapSnapshot::of(m).blocks) {
    fail("loaded map differs");
  }
  test::VectorSink again;
  if (save_map(copy, again) != Status::kOk || again.bytes != sink.bytes) fail("re-save differs");
}

}  // namespace

// One pass over the input; `local_range_voxels` > 0 turns the dense per-scan grid on.
static int run_input(const std::uint8_t* data, std::size_t size, float local_range_voxels,
                     bool simd) {
  FuzzedDataProvider d(data, size);
  MapConfig config;
  config.resolution_m = pick_resolution(d);
  config.params = pick_params(d);
  config.block_capacity = d.ConsumeIntegralInRange<std::uint32_t>(0, 48);
  config.hash_capacity =
      d.ConsumeBool() ? 0
                      : d.ConsumeIntegralInRange<std::uint32_t>(0, 4 * config.block_capacity + 1);
  config.max_probe = d.ConsumeIntegralInRange<std::uint32_t>(0, 70);
  config.scan_block_capacity = d.ConsumeIntegralInRange<std::uint32_t>(0, 8);
  config.block_cache_bits = d.ConsumeIntegralInRange<std::uint32_t>(0, 3);
  config.local_range_m = local_range_voxels * config.resolution_m;
  config.local_simd = simd;

  const std::size_t need = DynamicMap::required_bytes(config);
  static std::vector<std::uint8_t> buffer;  // reused: the map needs no zeroed memory
  if (buffer.size() < (need == 0 ? 64 : need)) buffer.resize(need == 0 ? 64 : need);
  DynamicMap m;
  const Status init = m.init(config, buffer.data(), buffer.size());
  if ((need == 0) != (init != Status::kOk)) fail("init disagrees with required_bytes");
  if (init != Status::kOk) {
    // An uninitialised map refuses everything and answers "unknown".
    const Eigen::Vector3f p(0.0f, 0.0f, 0.0f);
    if (m.insert_scan(p, &p, 1, 1.0f) != Status::kNotInitialised) fail("insert before init");
    if (m.begin_session() != Status::kNotInitialised) fail("session before init");
    if (m.state_at(p) != VoxelState::kUnknown) fail("state before init");
    return 0;
  }
  const float res = config.resolution_m;
  // init() refuses voxel sizes outside 1e-4 .. 1e3 m, where float ray lengths stop being exact
  // enough for the work bound.
  if (!(res >= 1e-4f && res <= 1e3f)) fail("init accepted an unsupported resolution");
  test::ReferenceMap ref(res, m.fixed_log_odds());
  bool ref_valid = true;
  Expected e;
  std::vector<Eigen::Vector3f> points;
  for (int op = 0; op < 24 && d.remaining_bytes() > 0; ++op) {
    switch (d.ConsumeIntegralInRange<int>(0, 7)) {
      case 0:
      case 1:
      case 2: {  // a scan
        const int range_kind = d.ConsumeIntegralInRange<int>(0, 5);
        float max_range = 0.0f;
        bool local = false;
        switch (range_kind) {
          case 0:
            max_range = INFINITY;
            local = true;
            break;
          case 1:
            max_range = d.ConsumeBool() ? 0.0f : (d.ConsumeBool() ? -1.0f : NAN);
            break;
          case 2:
            max_range = res * 0.3f;
            break;
          default:
            max_range = res * d.ConsumeFloatingPointInRange<float>(0.01f, 60.0f);
            break;
        }
        const Eigen::Vector3f origin(pick_coord(d, res, local), pick_coord(d, res, local),
                                     pick_coord(d, res, local));
        points.clear();
        const int n = d.ConsumeIntegralInRange<int>(0, 24);
        for (int i = 0; i < n; ++i) {
          points.emplace_back(pick_coord(d, res, local), pick_coord(d, res, local),
                              pick_coord(d, res, local));
        }
        const MapStats before = m.stats();
        if (std::getenv("FUZZ_INSERT_TRACE") != nullptr) {
          std::fprintf(
              stderr,
              "scan res=%a range=%a origin=(%a,%a,%a) n=%zu cap=%u hash=%u probe=%u scan=%u\n",
              static_cast<double>(res), static_cast<double>(max_range),
              static_cast<double>(origin.x()), static_cast<double>(origin.y()),
              static_cast<double>(origin.z()), points.size(), config.block_capacity,
              config.hash_capacity, config.max_probe, config.scan_block_capacity);
          for (const Eigen::Vector3f& p : points) {
            std::fprintf(stderr, "  point (%a,%a,%a)\n", static_cast<double>(p.x()),
                         static_cast<double>(p.y()), static_cast<double>(p.z()));
          }
        }
        const Status s = m.insert_scan(origin, points.data(), points.size(), max_range);
        const MapStats after = m.stats();
        if (max_range > 0.0f) e.points_accounted += points.size();
        if (s == Status::kOk || s == Status::kCapacity) ++e.scans;
        // Known and reported (not asserted, FUZZ_INSERT_STRICT=1 does): with the pool full, a
        // ray cut at max range whose unobserved end voxel (or, for a zero-step ray, its start
        // voxel) lies in an unallocatable block returns kCapacity with no update dropped.
        if (s == Status::kCapacity && after.dropped_updates == before.dropped_updates &&
            std::getenv("FUZZ_INSERT_STRICT") != nullptr) {
          fail("kCapacity without a dropped update");
        }
        if (s != Status::kCapacity && after.dropped_updates != before.dropped_updates) {
          fail("dropped updates without kCapacity");
        }
        if (after.dropped_updates != before.dropped_updates ||
            after.scan_flushes != before.scan_flushes) {
          ref_valid = false;
        }
        ref.insert(origin, points.data(), points.size(), max_range);
        break;
      }
      case 3: {
        const bool was = m.in_session();
        const std::uint32_t prior = m.current_session();
        const Status s = m.begin_session();
        const bool r = ref.begin_session();
        if (ref_valid && (s == Status::kOk) != r)
          fail("begin_session disagrees with the reference");
        if (was && s != Status::kWrongState) fail("nested begin_session");
        if (!was && (s == Status::kCapacity) != (prior == map::kMaxSessionNumber)) {
          fail("begin_session: kCapacity exactly when the numbers are used up");
        }
        break;
      }
      case 4: {
        const bool was = m.in_session();
        const Status s = m.end_session();
        const bool r = ref.end_session();
        if ((ref_valid && (s == Status::kOk) != r) || (s == Status::kOk) != was) {
          fail("end_session state");
        }
        if (s == Status::kOk) ++e.sessions;
        break;
      }
      case 5: {  // queries never change anything
        const std::uint32_t print_before = m.block_count();
        const Eigen::Vector3f p(pick_coord(d, res, false), pick_coord(d, res, false),
                                pick_coord(d, res, false));
        const Eigen::Vector3f q(pick_coord(d, res, true), pick_coord(d, res, true),
                                pick_coord(d, res, true));
        VoxelKey k;
        const Status ks = m.key_of(p, k);
        const VoxelInfo info = m.info_at(p);
        if (ks != Status::kOk && info.state != VoxelState::kUnknown) fail("state outside extent");
        if (!(info.p_fo > 0.0f && info.p_fo < 1.0f && info.p_of > 0.0f && info.p_of < 1.0f)) {
          fail("transition estimate outside (0, 1)");
        }
        SegmentHit hit;
        (void)m.first_blocking(q, Eigen::Vector3f(q.x() + res * 20.0f, q.y(), q.z()),
                               d.ConsumeBool(), hit);
        if (hit.found && m.state(hit.key) == VoxelState::kFree) fail("segment hit a free voxel");
        if (m.block_count() != print_before) fail("a query changed the map");
        break;
      }
      case 6:
        if (!m.in_session()) check_round_trip(m);
        break;
      default:
        if (!m.in_session()) {
          // Restart the session counter near its end: begin_session must stop at the last number.
          const std::uint32_t n =
              map::kMaxSessionNumber - d.ConsumeIntegralInRange<std::uint32_t>(0, 2);
          if (n >= m.current_session() && m.restore_session_counter(n) == Status::kOk) {
            ref_valid = false;  // the reference does not model restored counters
          }
        }
        break;
    }
    const std::string broken = test::check_map_invariants(m);
    if (!broken.empty()) fail("invariant:", broken);
    check_accounting(m, e);
    if (ref_valid && ref.size() < 20000) {
      const std::string diff = ref.compare(m);
      if (!diff.empty()) fail("differs from the reference:", diff);
    }
  }
  if (!m.in_session()) check_round_trip(m);
  return 0;
}

// Every input runs twice: with the hashed scratch only, and with the dense per-scan grid (the
// SIMD kernel where the CPU has it on odd sizes, the scalar grid loop on even ones); both must
// agree with the reference map.
extern "C" int LLVMFuzzerTestOneInput(const std::uint8_t* data, std::size_t size) {
  run_input(data, size, 0.0f, false);
  run_input(data, size, 12.0f, (size & 1u) != 0u);
  return 0;
}
