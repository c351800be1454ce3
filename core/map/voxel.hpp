#pragma once
#include <cstdint>

#include "core/map/map_types.hpp"

namespace revisit::map {

// One voxel, 6 bytes: three 16-bit words, so a block of 512 is 3 KiB and stays 2-byte aligned.
// Fields are read and written through the helpers below, never by hand.
//
//   occupancy   int16
//       bits  4-15  log-odds: occupancy & ~15 is the log-odds times kLogOddsScale (4096), always
//                   a multiple of kLogOddsStep = 16 (1/256 resolution), clamped to the params;
//                   occupancy == kUnknownOccupancy (INT16_MIN, bits 0-3 zero) = never observed
//       bits  2- 3  last_session bits 10-11
//       bits  0- 1  VoxelState at the start of session last_session (valid while it is open)
//   history     uint32 = history_lo | history_hi << 16
//       bits  0- 9  last_session bits 0-9. last_session: the session in which the voxel was last
//                   observed (0 = never, or only outside sessions); sessions run 1..4095
//       bits 10-15  n_free  observations (session ends) that started free      (max 63)
//       bits 16-20  n_fo    of those, ended occupied                           (max 31)
//       bits 21-26  n_occ   observations that started occupied                 (max 63)
//       bits 27-31  n_of    of those, ended free                               (max 31)
//
// The log-odds sign is the occupancy word's sign (bits 0-3 never make a negative value
// non-negative), so occupied = occupancy >= 0. Counters saturate: when an increment makes one
// reach its maximum, all four (the latest evidence included) are halved (ratios kept, older
// evidence weighs less). Visits get six bits and switches five (a switch count never exceeds its
// visit count), so a voxel that never changes keeps up to 63 sessions of evidence (p down to 1/65)
// and one that changes often the last 16-31 switches. The per-scan "touched" marks are not in the
// voxel (they live in per-block bit masks of the scan scratch, so they can never wrap).
struct Voxel {
  std::int16_t occupancy;
  std::uint16_t history_lo;
  std::uint16_t history_hi;
};
static_assert(sizeof(Voxel) == 6, "a voxel is exactly 6 bytes");
static_assert(alignof(Voxel) == 2, "a voxel needs only 2-byte alignment");

constexpr std::int16_t kUnknownOccupancy = INT16_MIN;
constexpr std::int32_t kLogOddsStep = 16;       // quantum of the stored log-odds, in 1/4096
constexpr std::int32_t kOccupancyLowMask = 15;  // the bits below the log-odds
constexpr std::int32_t kStartMask = 3;          // occupancy bits of the session-start state

constexpr std::uint32_t kSessionBits = 12;
constexpr std::uint32_t kMaxSessionNumber = (1u << kSessionBits) - 1u;  // 4095
constexpr std::uint32_t kSessionLowMask = (1u << 10) - 1u;              // the history's share of it
constexpr std::uint32_t kShiftFree = 10, kShiftFo = 16, kShiftOcc = 21, kShiftOf = 27;
constexpr std::uint32_t kVisitCounterMax = 63;                     // n_free, n_occ
constexpr std::uint32_t kSwitchCounterMax = 31;                    // n_fo, n_of
constexpr std::uint32_t kCounterTableSize = kVisitCounterMax + 1;  // any counter indexes it
static_assert(kShiftOf + 5 == 32, "the counters fill the history word");

constexpr Voxel kUnknownVoxel = {kUnknownOccupancy, 0, 0};

constexpr bool is_known(const Voxel& v) { return v.occupancy != kUnknownOccupancy; }
constexpr VoxelState state_of(const Voxel& v) {
  return v.occupancy == kUnknownOccupancy ? VoxelState::kUnknown
         : v.occupancy >= 0               ? VoxelState::kOccupied
                                          : VoxelState::kFree;
}
// Log-odds times kLogOddsScale (kUnknownOccupancy for an unknown voxel).
constexpr std::int32_t log_odds(const Voxel& v) {
  return static_cast<std::int32_t>(v.occupancy) & ~kOccupancyLowMask;
}
constexpr VoxelState session_start_state(const Voxel& v) {
  return static_cast<VoxelState>(static_cast<std::uint32_t>(v.occupancy) & 3u);
}
constexpr std::uint32_t history(const Voxel& v) {
  return std::uint32_t{v.history_lo} | (std::uint32_t{v.history_hi} << 16);
}
constexpr std::uint32_t last_session(const Voxel& v) {
  return (history(v) & kSessionLowMask) | ((static_cast<std::uint32_t>(v.occupancy) & 12u) << 8);
}
constexpr std::uint32_t n_free(const Voxel& v) { return (history(v) >> kShiftFree) & 63u; }
constexpr std::uint32_t n_fo(const Voxel& v) { return (history(v) >> kShiftFo) & 31u; }
constexpr std::uint32_t n_occ(const Voxel& v) { return (history(v) >> kShiftOcc) & 63u; }
constexpr std::uint32_t n_of(const Voxel& v) { return history(v) >> kShiftOf; }
// Whether counts (n_free, n_fo, n_occ, n_of) have reached a maximum (the halving rule).
constexpr bool counters_saturated(std::uint32_t free, std::uint32_t fo, std::uint32_t occ,
                                  std::uint32_t of) {
  return free >= kVisitCounterMax || fo >= kSwitchCounterMax || occ >= kVisitCounterMax ||
         of >= kSwitchCounterMax;
}

inline void set_history(Voxel& v, std::uint32_t h) {
  v.history_lo = static_cast<std::uint16_t>(h);
  v.history_hi = static_cast<std::uint16_t>(h >> 16);
}
// The counters packed as history bits (session bits zero); each must be within its maximum.
constexpr std::uint32_t pack_counters(std::uint32_t free, std::uint32_t fo, std::uint32_t occ,
                                      std::uint32_t of) {
  return (free << kShiftFree) | (fo << kShiftFo) | (occ << kShiftOcc) | (of << kShiftOf);
}
// Sets the counters, keeping everything else.
inline void set_counters(Voxel& v, std::uint32_t free, std::uint32_t fo, std::uint32_t occ,
                         std::uint32_t of) {
  set_history(v, (history(v) & kSessionLowMask) | pack_counters(free, fo, occ, of));
}
// Stamps the voxel as observed in `session` (<= kMaxSessionNumber) that started in `start`.
inline void set_session(Voxel& v, std::uint32_t session, VoxelState start) {
  const std::int32_t low =
      static_cast<std::int32_t>((session >> 8) & 12u) | static_cast<std::int32_t>(start);
  v.occupancy = static_cast<std::int16_t>((v.occupancy & ~kOccupancyLowMask) | low);
  set_history(v, (history(v) & ~kSessionLowMask) | (session & kSessionLowMask));
}
// A known voxel from its fields (tests, tools): log_odds_x4096 a multiple of kLogOddsStep,
// start state unknown (no session open).
inline Voxel make_voxel(std::int32_t log_odds_x4096, std::uint32_t last_session_number,
                        std::uint32_t counters) {
  Voxel v{};
  v.occupancy = static_cast<std::int16_t>(log_odds_x4096);
  set_history(v, counters);
  set_session(v, last_session_number, VoxelState::kUnknown);
  return v;
}

// Posterior means with a uniform prior: 1/2 before any evidence.
inline float p_fo(const Voxel& v) {
  return static_cast<float>(n_fo(v) + 1u) / static_cast<float>(n_free(v) + 2u);
}
inline float p_of(const Voxel& v) {
  return static_cast<float>(n_of(v) + 1u) / static_cast<float>(n_occ(v) + 2u);
}

}  // namespace revisit::map
