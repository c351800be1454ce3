#pragma once
#include <cstddef>
#include <cstdint>

#include "core/common/memory_arena.hpp"
#include "core/common/rng.hpp"
#include "core/common/status.hpp"
#include "core/explore/explorer.hpp"
#include "core/map/dynamic_map.hpp"
#include "hal/clock.hpp"
#include "hal/depth_sensor.hpp"
#include "hal/log.hpp"
#include "hal/motion.hpp"
#include "hal/pose_source.hpp"

namespace revisit::explore {

// Parameters of one exploration session (thesis §3.2, §4.2).
struct SessionConfig {
  hal::Pose home{{0.0f, 0.0f, 1.0f}, 0.0f};
  float budget_s = 20.0f;      // exploring time per session; 0 = no time limit
  float budget_m = 0.0f;       // exploring distance per session; 0 = no distance limit
  float scan_period_s = 0.2f;  // one depth scan into the map this often (during the whole session)
  // A target not reached within this time is abandoned; after `max_target_attempts` failures
  // near the same place it is blacklisted for the rest of the session.
  float target_timeout_s = 10.0f;
  std::uint32_t max_target_attempts = 2;
  std::uint32_t max_replans = 500;  // per session; then home (no endless replanning)
  // The way home: this many goal-biased searches, then the flown trail backwards.
  std::uint32_t home_search_attempts = 3;
  float home_tolerance_m = 0.3f;
  float waypoint_timeout_s = 20.0f;
  std::uint32_t path_capacity = 512;    // waypoints of a way home
  std::uint32_t trail_capacity = 2048;  // flown polyline; at 3/4 full, the session turns home
  // When the tree cannot grow (e.g. everything around is unknown), turn on the spot once per
  // session in this many steps to look around before giving up.
  std::uint32_t spin_steps = 4;
  // The robot's body occupies the space around it, so that space is free: every scan also
  // clears a sphere of this radius around the sensor (rays in `clear_rays` directions, each
  // stopping before a voxel the map holds occupied). A camera with a limited vertical FOV never
  // sees the voxels right above and below itself, and a planner that treats unknown space as
  // blocked could not move otherwise. 0 = off.
  float body_clear_radius_m = 0.8f;
  std::uint32_t clear_rays = 400;
};

enum class SessionState : std::uint8_t {
  kIdle = 0,   // no session open (before the first, or after a failure was handled)
  kSpinning,   // looking around on the spot
  kExploring,  // about to replan
  kFlyingToTarget,
  kRevisiting,  // flying a planned path to the session's revisit view
  kPlanningHome,
  kReturning,
  kDone,    // home reached, map session closed
  kFailed,  // could not get home (the session is still closed so the map stays consistent)
};
const char* session_state_name(SessionState s);

// What one session did.
struct SessionStats {
  std::uint32_t session = 0;
  float duration_s = 0.0f;  // begin_session() to kDone/kFailed
  float explore_s = 0.0f;   // until the turn home
  float distance_m = 0.0f;
  std::uint32_t replans = 0;
  std::uint32_t scans = 0;
  std::uint32_t scan_errors = 0;  // capture or insert that did not return kOk
  std::uint32_t targets_reached = 0;
  std::uint32_t targets_abandoned = 0;
  std::uint32_t blacklisted = 0;
  std::uint32_t legs_blocked = 0;  // flights stopped: a later scan showed the leg ahead blocked
  std::uint32_t home_searches = 0;
  std::uint32_t spins = 0;
  bool revisit_planned = false;  // a revisit view was found and a path to it flown
  bool revisit_reached = false;
  float revisit_expected_changes = 0.0f;  // what the view was expected to see
  bool parked_facing_changes = false;     // home is reached facing the likeliest changes
  bool returned_home = false;
  bool used_trail = false;     // the way home was the flown trail backwards
  bool ended_no_gain = false;  // turned home early: no positive gain left
  bool hit_replan_limit = false;
  bool trail_full = false;
  std::uint32_t last_replan_us = 0;  // compute time of the last replan (cpu clock)
  std::uint32_t max_replan_us = 0;
};

// The session state machine (thesis §4.2): begin at home -> explore (replan, fly to the first
// node of the best branch, repeat) until the time or distance budget -> plan home with the
// goal-biased search (bounded attempts; then fly the trail backwards) -> at home end_session().
// With the explorer's revisit on, a planned path to the view of the likeliest changes (when
// there is one) is flown first on the way home, past the spent budget; or, with
// revisit.on_way_home false, before exploring, within the budget.
// After every scan the rest of the leg being flown (to the target, or to the next waypoint of
// a planned way home) is checked against the updated map, and the flight stops where a new
// observation blocks it. The trail is every point the flight turned or stopped at, so each of
// its legs was flown; a trail that ran out of room is never flown back.
// It talks only to the HAL (sensor, pose, motion, clock, log), the map and the explorer; the
// port calls step() once per control cycle and changes the world between sessions.
// No allocation after init: scan buffer, path and trail come from the arena.
class SessionController {
 public:
  struct Hal {
    hal::DepthSensor* sensor = nullptr;
    const hal::PoseSource* pose = nullptr;
    hal::Motion* motion = nullptr;
    const hal::Clock* clock = nullptr;      // mission time (simulated or real)
    const hal::Clock* cpu_clock = nullptr;  // optional: measures replan compute time
    hal::Log* log = nullptr;                // optional
  };

  static std::size_t required_bytes(const SessionConfig& config, std::size_t max_scan_points);
  Status init(const SessionConfig& config, const Hal& hal, map::DynamicMap* map, Explorer* explorer,
              MemoryArena& arena);

  // Opens a map session; the robot must be within tolerance of home and no session open
  // (kWrongState otherwise).
  Status begin_session();
  // One control cycle: scans when due, advances the state machine. Returns the state after it.
  SessionState step(Rng& rng);
  // Ends an open session where the robot is (e.g. the port's watchdog fired): stops the motion,
  // closes the map session and leaves the state kFailed.
  void abort();

  SessionState state() const { return state_; }
  bool in_session() const {
    return state_ != SessionState::kIdle && state_ != SessionState::kDone &&
           state_ != SessionState::kFailed;
  }
  const SessionStats& stats() const { return stats_; }
  const SessionConfig& config() const { return config_; }
  const ReplanResult& last_replan() const { return last_replan_; }
  // The flown polyline of the current session (starts at home).
  const plan::Vec3f* trail() const { return trail_; }
  std::uint32_t trail_size() const { return trail_count_; }

 private:
  bool scan_if_due(std::uint64_t now_us);
  void clear_around(const float origin[3]);
  void replan(const hal::Pose& pose, std::uint64_t now_us, Rng& rng);
  void fly_to_target(const hal::Pose& pose, std::uint64_t now_us);
  void plan_home(const hal::Pose& pose, std::uint64_t now_us, Rng& rng);
  void follow_path(const hal::Pose& pose, std::uint64_t now_us);
  // Plans the way to the revisit view; false (explore instead) when there is none.
  bool start_revisit(const hal::Pose& pose, std::uint64_t now_us, Rng& rng);
  void follow_revisit(const hal::Pose& pose, std::uint64_t now_us);
  void start_return(const hal::Pose& pose, std::uint64_t now_us);
  void choose_home_yaw();
  void end_detour();  // the view on the way home is behind: plan the rest of the way home
  void command_waypoint(const hal::Pose& pose, std::uint64_t now_us);
  void finish(SessionState final_state, std::uint64_t now_us);
  void push_trail(const plan::Vec3f& p);
  // Trail points kept free while exploring for the legs of the way home.
  std::uint32_t trail_reserve() const { return config_.trail_capacity / 4; }
  bool budget_spent(std::uint64_t now_us) const;
  void log(hal::LogLevel level, const char* message);

  SessionConfig config_{};
  Hal hal_{};
  map::DynamicMap* map_ = nullptr;
  Explorer* explorer_ = nullptr;

  hal::Vec3f* scan_points_ = nullptr;
  plan::Vec3f* clear_dirs_ = nullptr;  // unit directions (Fibonacci sphere)
  hal::Vec3f* clear_points_ = nullptr;
  std::size_t scan_capacity_ = 0;
  plan::Vec3f* path_ = nullptr;
  std::uint32_t path_count_ = 0;
  std::uint32_t path_index_ = 0;
  plan::Vec3f* trail_ = nullptr;
  std::uint32_t trail_count_ = 0;
  std::uint32_t trail_resume_ = 0;  // trail length once the trail flown back is at its end

  SessionState state_ = SessionState::kIdle;
  SessionStats stats_{};
  ReplanResult last_replan_{};
  std::uint64_t session_start_us_ = 0;
  std::uint64_t last_scan_us_ = 0;
  bool scanned_ = false;
  std::uint64_t leg_start_us_ = 0;  // when the current target / waypoint was commanded
  plan::Vec3f last_position_{};
  plan::Vec3f target_{};
  float target_yaw_ = 0.0f;
  plan::Vec3f failed_target_{};
  std::uint32_t failed_attempts_ = 0;
  std::uint32_t home_attempts_ = 0;
  std::uint32_t spin_index_ = 0;
  float spin_yaw_ = 0.0f;
  bool spun_ = false;
  bool returning_ = false;
  bool revisit_pending_ = false;  // the session's first replan looks for a revisit view first
  bool detour_pending_ = false;   // the way home looks for a revisit view first
  bool detouring_ = false;        // flying to a revisit view on the way home
  float path_end_yaw_ = 0.0f;     // heading at the planned path's last waypoint
  float home_yaw_ = 0.0f;         // heading to arrive home with (revisit: facing the changes)
};

}  // namespace revisit::explore
