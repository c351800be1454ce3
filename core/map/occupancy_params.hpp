#pragma once
#include <cstdint>

#include "core/common/status.hpp"

namespace revisit::map {

// Occupancy update model as probabilities (thesis Table 4.1). A voxel is occupied when its clamped
// probability is >= 0.5 (OctoMap's isNodeOccupied convention), free below, unknown if never
// observed. prob_hit >= 1 means "jump to clamp_max" (the fast preset). Validated by
// DynamicMap::init: 0 < prob_miss < 0.5 < prob_hit, 0 < clamp_min < 0.5 < clamp_max < 1 and
// |logit(clamp)| < 7.9 (the fixed-point range).
struct OccupancyParams {
  float prob_hit = 0.7f;
  float prob_miss = 0.4f;
  float clamp_min = 0.1192f;
  float clamp_max = 0.971f;

  // OctoMap's defaults; the setting of every shared benchmark.
  static constexpr OccupancyParams default_preset() { return {0.7f, 0.4f, 0.1192f, 0.971f}; }
  // Reacts within one observation: a hit jumps straight to clamp_max.
  static constexpr OccupancyParams fast_preset() { return {1.0f, 0.3f, 0.32f, 0.87f}; }
};

// Log-odds are stored as int16 fixed point: value = raw / kLogOddsScale, raw a multiple of 16
// (the voxel keeps four other bits below them; see voxel.hpp).
constexpr float kLogOddsScale = 4096.0f;

// The parameters converted once to fixed-point log-odds (what the voxels actually add); every
// field is a multiple of 16.
struct FixedLogOdds {
  std::int32_t hit = 0;   // added on a hit (clamp_max - clamp_min when prob_hit >= 1)
  std::int32_t miss = 0;  // added on a miss (negative)
  std::int32_t min = 0;   // clamp_min as log-odds (fits int16)
  std::int32_t max = 0;   // clamp_max as log-odds (fits int16)
};

// Validates params (see OccupancyParams) and converts them; kInvalidArgument leaves out as it was.
Status to_fixed_log_odds(const OccupancyParams& params, FixedLogOdds& out);

}  // namespace revisit::map
