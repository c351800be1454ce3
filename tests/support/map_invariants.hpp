#pragma once
// Structural invariants of a DynamicMap, checked from its public API: every allocated block is
// reachable from the index (and only once), counters agree with the contents, every voxel holds
// values the model can produce. Returns "" when all hold, else the first violation.
// Header-only (tests and fuzzers).
#include <string>

#include "core/map/dynamic_map.hpp"

namespace revisit::test {

// The checker's own compares are not worth a fuzzer's coverage tracing (they dominated its time).
#if defined(__clang__)
#define REVISIT_NO_COVERAGE __attribute__((no_sanitize("coverage")))
#else
#define REVISIT_NO_COVERAGE
#endif

REVISIT_NO_COVERAGE inline std::string check_map_invariants(const map::DynamicMap& m) {
  using namespace revisit::map;
  if (!m.initialised()) return "map not initialised";
  const MapStats s = m.stats();
  const MapConfig& c = m.config();
  if (s.blocks_used != m.block_count()) return "stats.blocks_used != block_count()";
  if (s.blocks_used > c.block_capacity) return "more blocks than the capacity";
  if (s.block_capacity != c.block_capacity) return "stats.block_capacity != config";
  if (s.bytes_reserved != DynamicMap::required_bytes(c)) return "bytes_reserved != required_bytes";
  if (s.bytes_in_use > s.bytes_reserved) return "bytes_in_use > bytes_reserved";
  const FixedLogOdds& f = m.fixed_log_odds();
  const std::uint32_t session = m.current_session();
  std::uint64_t known = 0;
  for (std::uint32_t i = 0; i < m.block_count(); ++i) {
    const VoxelKey b = m.block_key(i);
    const VoxelKey probe{b.x * 8 + 1, b.y * 8 + 1, b.z * 8 + 1};  // inside the extent for any b
    const Voxel* v = m.block_voxels(i);
    if (m.find_voxel(probe) != v + local_index(probe)) {
      return "block " + std::to_string(i) + " is not reachable from the index";
    }
    for (std::uint32_t j = 0; j < kBlockVoxels; ++j) {
      const Voxel& x = v[j];
      const char* broken = nullptr;
      if (!is_known(x)) {
        if (history(x) != 0) broken = "unknown voxel carries data";
      } else {
        ++known;
        if (log_odds(x) < f.min || log_odds(x) > f.max)
          broken = "log-odds beyond the clamp";
        else if (last_session(x) > session)
          broken = "stamped with a future session";
        else if ((x.occupancy & kStartMask) == kStartMask)
          broken = "invalid start state";
        else if (counters_saturated(n_free(x), n_fo(x), n_occ(x), n_of(x)))
          broken = "counter saturated";
        else if (n_fo(x) > n_free(x) || n_of(x) > n_occ(x))
          broken = "more switches than visits";
      }
      if (broken != nullptr) {
        return "block " + std::to_string(i) + " voxel " + std::to_string(j) + ": " + broken;
      }
    }
  }
  if (known != s.known_voxels) {
    return "stats.known_voxels " + std::to_string(s.known_voxels) + " but " +
           std::to_string(known) + " known voxels in the blocks";
  }
  return "";
}

}  // namespace revisit::test
