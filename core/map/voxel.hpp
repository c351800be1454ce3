#pragma once
#include <cstdint>

#include "core/map/map_types.hpp"

namespace revisit::map {

// One voxel, 8 bytes. Field layout (little or big endian alike, fields are accessed by name):
//
//   bytes 0-1  log_odds      int16, fixed point (raw / kLogOddsScale), clamped to the params;
//                            kUnknownLogOdds (INT16_MIN) = never observed.
//   bytes 2-3  last_session  uint16, session in which the voxel was last observed (0 = never,
//                            or only observed outside sessions).
//   bytes 4-7  markov        uint32:
//                 bits  0- 6 n_free  observations (session ends) that started free
//                 bits  7-13 n_fo    of those, ended occupied
//                 bits 14-20 n_occ   observations that started occupied
//                 bits 21-27 n_of    of those, ended free
//                 bits 28-29 start   VoxelState at the start of session last_session
//                                    (valid while that session is open)
//                 bits 30-31 zero    reserved
//
// Counters saturate at kCounterMax: when an increment makes one reach it, all four (the new
// evidence included) are halved, so 126 + 1 gives 63 (ratios kept, older evidence weighs less).
// The per-scan "touched" marks are not in the voxel (they live in per-block bit masks of the
// scan scratch, so they can never wrap).
struct Voxel {
  std::int16_t log_odds;
  std::uint16_t last_session;
  std::uint32_t markov;
};
static_assert(sizeof(Voxel) == 8, "a voxel is exactly 8 bytes");

constexpr std::int16_t kUnknownLogOdds = INT16_MIN;
constexpr std::uint32_t kCounterBits = 7;
constexpr std::uint32_t kCounterMax = (1u << kCounterBits) - 1u;  // 127
constexpr std::uint32_t kCounterMask = kCounterMax;
constexpr std::uint32_t kShiftFree = 0, kShiftFo = 7, kShiftOcc = 14, kShiftOf = 21,
                        kShiftStart = 28;

constexpr Voxel kUnknownVoxel = {kUnknownLogOdds, 0, 0};

constexpr bool is_known(const Voxel& v) { return v.log_odds != kUnknownLogOdds; }
constexpr VoxelState state_of(const Voxel& v) {
  return v.log_odds == kUnknownLogOdds ? VoxelState::kUnknown
         : v.log_odds >= 0             ? VoxelState::kOccupied
                                       : VoxelState::kFree;
}
constexpr std::uint32_t counter(const Voxel& v, std::uint32_t shift) {
  return (v.markov >> shift) & kCounterMask;
}
constexpr std::uint32_t n_free(const Voxel& v) { return counter(v, kShiftFree); }
constexpr std::uint32_t n_fo(const Voxel& v) { return counter(v, kShiftFo); }
constexpr std::uint32_t n_occ(const Voxel& v) { return counter(v, kShiftOcc); }
constexpr std::uint32_t n_of(const Voxel& v) { return counter(v, kShiftOf); }
constexpr VoxelState session_start_state(const Voxel& v) {
  return static_cast<VoxelState>((v.markov >> kShiftStart) & 3u);
}

// Posterior means with a uniform prior: 1/2 before any evidence.
inline float p_fo(const Voxel& v) {
  return static_cast<float>(n_fo(v) + 1u) / static_cast<float>(n_free(v) + 2u);
}
inline float p_of(const Voxel& v) {
  return static_cast<float>(n_of(v) + 1u) / static_cast<float>(n_occ(v) + 2u);
}

}  // namespace revisit::map
