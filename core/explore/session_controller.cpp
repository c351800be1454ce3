#include "core/explore/session_controller.hpp"

#include <cmath>

namespace revisit::explore {
namespace {

constexpr std::size_t kPad = 16;
constexpr float kPi = 3.14159265358979f;
constexpr float kTwoPi = 6.28318530717959f;

static_assert(sizeof(hal::Vec3f) == 3 * sizeof(float), "scan points are packed x, y, z floats");

plan::Vec3f to_plan(const hal::Vec3f& v) { return {v.x, v.y, v.z}; }
hal::Vec3f to_hal(const plan::Vec3f& v) { return {v.x, v.y, v.z}; }

float wrap_pi(float a) {
  while (a > kPi) a -= kTwoPi;
  while (a <= -kPi) a += kTwoPi;
  return a;
}

float seconds(std::uint64_t from_us, std::uint64_t to_us) {
  return to_us >= from_us ? hal::seconds_between(from_us, to_us) : 0.0f;
}

}  // namespace

const char* session_state_name(SessionState s) {
  switch (s) {
    case SessionState::kIdle:
      return "idle";
    case SessionState::kSpinning:
      return "spinning";
    case SessionState::kExploring:
      return "exploring";
    case SessionState::kFlyingToTarget:
      return "flying to target";
    case SessionState::kRevisiting:
      return "revisiting";
    case SessionState::kPlanningHome:
      return "planning home";
    case SessionState::kReturning:
      return "returning";
    case SessionState::kDone:
      return "done";
    case SessionState::kFailed:
      return "failed";
  }
  return "?";
}

std::size_t SessionController::required_bytes(const SessionConfig& c, std::size_t max_points) {
  return sizeof(hal::Vec3f) * max_points + sizeof(plan::Vec3f) * (c.path_capacity + 1u) +
         sizeof(plan::Vec3f) * c.trail_capacity +
         (sizeof(plan::Vec3f) + sizeof(hal::Vec3f)) * c.clear_rays + 5 * kPad;
}

Status SessionController::init(const SessionConfig& config, const Hal& hal, map::DynamicMap* map,
                               Explorer* explorer, MemoryArena& arena) {
  if (hal.sensor == nullptr || hal.pose == nullptr || hal.motion == nullptr ||
      hal.clock == nullptr || map == nullptr || explorer == nullptr) {
    return Status::kInvalidArgument;
  }
  if (config.path_capacity < 1 || config.trail_capacity < 2 || !(config.scan_period_s >= 0.0f) ||
      !(config.budget_s >= 0.0f) || !(config.budget_m >= 0.0f) ||
      !(config.target_timeout_s > 0.0f) || !(config.waypoint_timeout_s > 0.0f) ||
      !(config.home_tolerance_m > 0.0f) || config.max_target_attempts < 1 ||
      config.home_search_attempts < 1 || config.max_replans < 1) {
    return Status::kInvalidArgument;
  }
  const std::size_t max_points = hal.sensor->info().max_points();
  if (max_points == 0) return Status::kInvalidArgument;
  scan_points_ = arena.take_array<hal::Vec3f>(max_points);
  path_ = arena.take_array<plan::Vec3f>(config.path_capacity + 1u);
  trail_ = arena.take_array<plan::Vec3f>(config.trail_capacity);
  if (scan_points_ == nullptr || path_ == nullptr || trail_ == nullptr) return Status::kCapacity;
  if (config.body_clear_radius_m > 0.0f && config.clear_rays > 0) {
    clear_dirs_ = arena.take_array<plan::Vec3f>(config.clear_rays);
    clear_points_ = arena.take_array<hal::Vec3f>(config.clear_rays);
    if (clear_dirs_ == nullptr || clear_points_ == nullptr) return Status::kCapacity;
    const float golden = 2.39996323f;  // pi * (3 - sqrt(5))
    const float n = static_cast<float>(config.clear_rays);
    for (std::uint32_t i = 0; i < config.clear_rays; ++i) {
      const float z = 1.0f - (2.0f * static_cast<float>(i) + 1.0f) / n;
      const float r = std::sqrt(1.0f - z * z);
      const float a = golden * static_cast<float>(i);
      clear_dirs_[i] = plan::Vec3f{r * std::cos(a), r * std::sin(a), z};
    }
  }
  scan_capacity_ = max_points;
  config_ = config;
  hal_ = hal;
  map_ = map;
  explorer_ = explorer;
  state_ = SessionState::kIdle;
  return Status::kOk;
}

void SessionController::log(hal::LogLevel level, const char* message) {
  if (hal_.log != nullptr) hal_.log->write(level, message);
}

Status SessionController::begin_session() {
  if (map_ == nullptr) return Status::kNotInitialised;
  if (in_session() || map_->in_session()) return Status::kWrongState;
  hal::Pose pose;
  if (hal_.pose->pose(&pose, nullptr) != Status::kOk) return Status::kWrongState;
  const plan::Vec3f p = to_plan(pose.position);
  if (plan::distance(p, to_plan(config_.home.position)) > config_.home_tolerance_m) {
    return Status::kWrongState;
  }
  const Status s = map_->begin_session();
  if (s != Status::kOk) return s;
  explorer_->begin_session();
  stats_ = SessionStats{};
  stats_.session = map_->current_session();
  last_replan_ = ReplanResult{};
  session_start_us_ = hal_.clock->now_us();
  scanned_ = false;
  last_position_ = p;
  trail_count_ = 0;
  push_trail(p);
  path_count_ = 0;
  path_index_ = 0;
  failed_attempts_ = 0;
  home_attempts_ = 0;
  spin_index_ = 0;
  spun_ = false;
  returning_ = false;
  revisit_pending_ = explorer_->revisit_enabled() && !explorer_->config().revisit.on_way_home;
  detour_pending_ = false;
  detouring_ = false;
  home_yaw_ = config_.home.yaw_rad;
  state_ = SessionState::kExploring;
  log(hal::LogLevel::kInfo, "session begins");
  return Status::kOk;
}

bool SessionController::scan_if_due(std::uint64_t now_us) {
  if (scanned_ && seconds(last_scan_us_, now_us) < config_.scan_period_s) return false;
  scanned_ = true;
  last_scan_us_ = now_us;
  hal::Scan scan;
  Status s = hal_.sensor->capture(scan_points_, scan_capacity_, &scan);
  ++stats_.scans;
  if (s != Status::kOk && s != Status::kCapacity) {
    ++stats_.scan_errors;
    return false;
  }
  const float origin[3] = {scan.origin.x, scan.origin.y, scan.origin.z};
  s = map_->insert_scan(origin, reinterpret_cast<const float*>(scan_points_), scan.count,
                        scan.max_range_m);
  if (s != Status::kOk) ++stats_.scan_errors;
  if (clear_dirs_ != nullptr) clear_around(origin);
  return true;
}

void SessionController::clear_around(const float origin[3]) {
  // Rays that meet a voxel the map holds occupied stop just before it (the body is not there,
  // the obstacle is); the others go as beyond-range points: free up to the radius, no hit.
  const float radius = config_.body_clear_radius_m;
  const float res = map_->resolution_m();
  const Eigen::Vector3f o(origin[0], origin[1], origin[2]);
  std::uint32_t n = 0;
  for (std::uint32_t i = 0; i < config_.clear_rays; ++i) {
    const Eigen::Vector3f d(clear_dirs_[i].x, clear_dirs_[i].y, clear_dirs_[i].z);
    map::SegmentHit hit;
    if (map_->first_blocking(o, o + d * radius, false, hit) != Status::kOk) continue;
    if (!hit.found) {
      const Eigen::Vector3f p = o + d * (2.0f * radius);
      clear_points_[n++] = hal::Vec3f{p.x(), p.y(), p.z()};
      continue;
    }
    const float reach = hit.distance_m - 0.5f * res;
    if (reach <= res) continue;
    const Eigen::Vector3f p = o + d * (2.0f * reach);
    const float xyz[3] = {p.x(), p.y(), p.z()};
    if (map_->insert_scan(origin, xyz, 1, reach) != Status::kOk) ++stats_.scan_errors;
  }
  if (n > 0 && map_->insert_scan(origin, reinterpret_cast<const float*>(clear_points_), n,
                                 radius) != Status::kOk) {
    ++stats_.scan_errors;
  }
}

bool SessionController::budget_spent(std::uint64_t now_us) const {
  if (config_.budget_s > 0.0f && seconds(session_start_us_, now_us) >= config_.budget_s) {
    return true;
  }
  return config_.budget_m > 0.0f && stats_.distance_m >= config_.budget_m;
}

void SessionController::push_trail(const plan::Vec3f& p) {
  if (trail_count_ > 0 && trail_[trail_count_ - 1] == p) return;
  if (trail_count_ < config_.trail_capacity) {
    trail_[trail_count_++] = p;
  } else {
    stats_.trail_full = true;
  }
}

SessionState SessionController::step(Rng& rng) {
  if (!in_session()) return state_;
  const std::uint64_t now = hal_.clock->now_us();
  hal::Pose pose;
  if (hal_.pose->pose(&pose, nullptr) != Status::kOk) return state_;
  const plan::Vec3f p = to_plan(pose.position);
  stats_.distance_m += plan::distance(p, last_position_);
  last_position_ = p;
  const bool scanned = scan_if_due(now);
  // A leg was planned on the map of its replan; what the scans since show may block it (an
  // object that appeared since the last session). Check the rest of the leg after every scan
  // and stop short of what blocks it. The trail back is not checked: it was flown.
  if (scanned && (state_ == SessionState::kFlyingToTarget || state_ == SessionState::kRevisiting ||
                  (state_ == SessionState::kReturning && !stats_.used_trail))) {
    const plan::Vec3f goal = state_ == SessionState::kFlyingToTarget ? target_ : path_[path_index_];
    if (!explorer_->leg_free(p, goal)) {
      hal_.motion->stop();
      push_trail(p);
      ++stats_.legs_blocked;
      if (detouring_) {
        end_detour();  // home from here: exploring is over
      } else if (state_ != SessionState::kReturning) {
        explorer_->abandon();
        state_ = SessionState::kExploring;
      } else {
        home_attempts_ = 0;
        state_ = SessionState::kPlanningHome;
      }
      return state_;
    }
  }

  switch (state_) {
    case SessionState::kSpinning: {
      if (hal_.motion->progress().reached) {
        if (++spin_index_ >= config_.spin_steps) {
          state_ = SessionState::kExploring;
        } else {
          spin_yaw_ = wrap_pi(spin_yaw_ + kTwoPi / static_cast<float>(config_.spin_steps));
          hal_.motion->command(hal::Pose{pose.position, spin_yaw_});
        }
      }
      break;
    }
    case SessionState::kExploring:
      if (budget_spent(now)) {
        start_return(pose, now);
      } else if (stats_.replans >= config_.max_replans) {
        stats_.hit_replan_limit = true;
        start_return(pose, now);
      } else if (trail_count_ + trail_reserve() >= config_.trail_capacity) {
        start_return(pose, now);  // keep room for the way home's legs
      } else if (!(revisit_pending_ && start_revisit(pose, now, rng))) {
        replan(pose, now, rng);
      }
      break;
    case SessionState::kFlyingToTarget:
      fly_to_target(pose, now);
      break;
    case SessionState::kRevisiting:
      if (budget_spent(now) && !detouring_) {
        hal_.motion->stop();
        push_trail(p);  // stopped partway along a straight leg
        start_return(pose, now);
      } else {
        follow_revisit(pose, now);
      }
      break;
    case SessionState::kPlanningHome:
      plan_home(pose, now, rng);
      break;
    case SessionState::kReturning:
      follow_path(pose, now);
      break;
    default:
      break;
  }
  return state_;
}

void SessionController::replan(const hal::Pose& pose, std::uint64_t now_us, Rng& rng) {
  const std::uint64_t t0 = hal_.cpu_clock != nullptr ? hal_.cpu_clock->now_us() : 0u;
  ReplanResult r;
  const Status s = explorer_->replan(to_plan(pose.position), pose.yaw_rad, rng, &r);
  if (hal_.cpu_clock != nullptr) {
    const std::uint64_t dt = hal_.cpu_clock->now_us() - t0;
    stats_.last_replan_us = dt > 0xFFFFFFFFu ? 0xFFFFFFFFu : static_cast<std::uint32_t>(dt);
    if (stats_.last_replan_us > stats_.max_replan_us) stats_.max_replan_us = stats_.last_replan_us;
  }
  ++stats_.replans;
  last_replan_ = r;
  if (s == Status::kOk) {
    target_ = r.target_position;
    target_yaw_ = r.target_yaw_rad;
    push_trail(to_plan(pose.position));
    if (hal_.motion->command(hal::Pose{to_hal(target_), target_yaw_}) != Status::kOk) {
      explorer_->abandon();
      start_return(pose, now_us);
      return;
    }
    leg_start_us_ = now_us;
    state_ = SessionState::kFlyingToTarget;
    return;
  }
  if (s == Status::kNotFound && r.nodes <= 1 && !spun_ && config_.spin_steps > 0) {
    // Nothing to grow into: look around once, then retry.
    spun_ = true;
    ++stats_.spins;
    spin_index_ = 0;
    spin_yaw_ = wrap_pi(pose.yaw_rad + kTwoPi / static_cast<float>(config_.spin_steps));
    hal_.motion->command(hal::Pose{pose.position, spin_yaw_});
    state_ = SessionState::kSpinning;
    return;
  }
  if (s == Status::kNotFound) {
    stats_.ended_no_gain = true;
    log(hal::LogLevel::kInfo, "no positive gain left: returning home early");
  } else {
    log(hal::LogLevel::kWarn, "replan failed: returning home");
  }
  start_return(pose, now_us);
}

void SessionController::fly_to_target(const hal::Pose& pose, std::uint64_t now_us) {
  const hal::MotionProgress progress = hal_.motion->progress();
  if (progress.reached) {
    ++stats_.targets_reached;
    push_trail(to_plan(pose.position));
    explorer_->arrived();
    failed_attempts_ = 0;
    state_ = SessionState::kExploring;
    return;
  }
  if (seconds(leg_start_us_, now_us) <= config_.target_timeout_s) return;
  // Not reached in time: stop where we are (the flown line stays on the trail).
  hal_.motion->stop();
  push_trail(to_plan(pose.position));
  ++stats_.targets_abandoned;
  explorer_->abandon();
  const float r = explorer_->config().blacklist_radius_m;
  if (failed_attempts_ > 0 && plan::distance(failed_target_, target_) <= r) {
    ++failed_attempts_;
  } else {
    failed_attempts_ = 1;
    failed_target_ = target_;
  }
  if (failed_attempts_ >= config_.max_target_attempts) {
    if (explorer_->blacklist(target_) == Status::kOk) ++stats_.blacklisted;
    failed_attempts_ = 0;
    log(hal::LogLevel::kWarn, "target blacklisted");
  }
  state_ = SessionState::kExploring;
}

bool SessionController::start_revisit(const hal::Pose& pose, std::uint64_t now_us, Rng& rng) {
  revisit_pending_ = false;
  const plan::Vec3f p = to_plan(pose.position);
  RevisitView view;
  const plan::Vec3f home = to_plan(config_.home.position);
  if (explorer_->find_revisit_view(p, rng, &view, returning_ ? &home : nullptr) != Status::kOk) {
    return false;
  }
  std::uint32_t count = 0;
  if (plan::distance(p, view.position) <= config_.home_tolerance_m &&
      explorer_->leg_free(p, view.position)) {
    path_[0] = view.position;  // the view is here: turn to it
    count = 1;
  } else if (explorer_->plan_path(p, view.position, rng, path_, config_.path_capacity, &count) !=
                 Status::kOk ||
             count == 0) {
    return false;
  }
  stats_.revisit_planned = true;
  stats_.revisit_expected_changes = view.expected_changes;
  path_count_ = count;
  path_index_ = 0;
  path_end_yaw_ = view.yaw_rad;
  push_trail(p);
  command_waypoint(pose, now_us);
  state_ = SessionState::kRevisiting;
  log(hal::LogLevel::kInfo, "flying to the revisit view");
  return true;
}

void SessionController::follow_revisit(const hal::Pose& pose, std::uint64_t now_us) {
  const bool reached = hal_.motion->progress().reached;
  if (!reached && seconds(leg_start_us_, now_us) <= config_.waypoint_timeout_s) return;
  push_trail(to_plan(pose.position));  // a flown leg (or the point a stuck one stopped at)
  if (reached && ++path_index_ < path_count_) {
    command_waypoint(pose, now_us);
    return;
  }
  if (!reached) hal_.motion->stop();
  if (reached) stats_.revisit_reached = true;
  if (detouring_) {
    end_detour();
    return;
  }
  state_ = SessionState::kExploring;  // the explorer starts a fresh tree here
}

void SessionController::start_return(const hal::Pose&, std::uint64_t now_us) {
  if (!returning_) {
    returning_ = true;
    stats_.explore_s = seconds(session_start_us_, now_us);
    detour_pending_ = explorer_->revisit_enabled() && explorer_->config().revisit.on_way_home;
    if (!detour_pending_) choose_home_yaw();  // else after the view, which may change it
  }
  home_attempts_ = 0;
  state_ = SessionState::kPlanningHome;
}

void SessionController::choose_home_yaw() {
  home_yaw_ = config_.home.yaw_rad;
  stats_.parked_facing_changes = false;
  float yaw = 0.0f;
  if (explorer_->revisit_park_yaw(to_plan(config_.home.position), &yaw) == Status::kOk) {
    home_yaw_ = yaw;
    stats_.parked_facing_changes = true;
  }
}

void SessionController::end_detour() {
  detouring_ = false;
  choose_home_yaw();  // what the view saw no longer needs the first look next session
  home_attempts_ = 0;
  state_ = SessionState::kPlanningHome;
}

void SessionController::plan_home(const hal::Pose& pose, std::uint64_t now_us, Rng& rng) {
  if (detour_pending_) {
    detour_pending_ = false;
    detouring_ = true;  // before the first waypoint is commanded: it ends at the view's yaw
    if (start_revisit(pose, now_us, rng)) return;
    detouring_ = false;
    choose_home_yaw();
  }
  const plan::Vec3f p = to_plan(pose.position);
  const plan::Vec3f home = to_plan(config_.home.position);
  if (plan::distance(p, home) <= config_.home_tolerance_m) {
    finish(SessionState::kDone, now_us);
    return;
  }
  ++home_attempts_;
  ++stats_.home_searches;
  std::uint32_t count = 0;
  const Status s = explorer_->plan_home(p, home, rng, path_, config_.path_capacity, &count);
  if (s == Status::kOk && count > 0) {
    path_count_ = count;
    path_index_ = 0;
    stats_.used_trail = false;
    command_waypoint(pose, now_us);
    state_ = SessionState::kReturning;
    return;
  }
  if (home_attempts_ < config_.home_search_attempts) return;  // retry next cycle
  // Fall back on the flown trail, backwards (every leg of it was flown, so it is free). A full
  // trail has lost legs: flying it could cut through a wall, so stop here instead.
  push_trail(p);
  if (stats_.trail_full) {
    log(hal::LogLevel::kError, "no path home found and the trail is incomplete: stopping");
    finish(SessionState::kFailed, now_us);
    return;
  }
  log(hal::LogLevel::kWarn, "no path home found: flying the trail back");
  path_count_ = 0;
  for (std::uint32_t i = trail_count_; i-- > 0 && path_count_ < config_.path_capacity;) {
    if (i + 1 == trail_count_ && trail_[i] == p) continue;
    path_[path_count_++] = trail_[i];
    trail_resume_ = i + 1;  // flown back to trail_[i]: the trail then ends there
  }
  if (path_count_ == 0) {
    finish(SessionState::kFailed, now_us);
    return;
  }
  path_index_ = 0;
  stats_.used_trail = true;
  command_waypoint(pose, now_us);
  state_ = SessionState::kReturning;
}

void SessionController::command_waypoint(const hal::Pose& pose, std::uint64_t now_us) {
  const plan::Vec3f w = path_[path_index_];
  const plan::Vec3f d = w - to_plan(pose.position);
  // Face the way we fly, so that the camera sees what lies ahead.
  float yaw = pose.yaw_rad;
  if (d.x * d.x + d.y * d.y > 0.01f) yaw = std::atan2(d.y, d.x);
  if (path_index_ + 1 == path_count_) {
    yaw = returning_ && !detouring_ ? home_yaw_ : path_end_yaw_;  // home, or the revisit view
  }
  hal_.motion->command(hal::Pose{to_hal(w), yaw});
  leg_start_us_ = now_us;
}

void SessionController::follow_path(const hal::Pose& pose, std::uint64_t now_us) {
  if (hal_.motion->progress().reached) {
    // A leg of a planned way home, which the trail may have to fly back; flying the trail back
    // retraces it instead.
    if (!stats_.used_trail) push_trail(to_plan(pose.position));
    ++path_index_;
    if (path_index_ < path_count_) {
      command_waypoint(pose, now_us);
      return;
    }
    // End of the path: home, or plan again from here (after a part of the trail, from where it
    // now ends).
    if (stats_.used_trail) trail_count_ = trail_resume_;
    const plan::Vec3f home = to_plan(config_.home.position);
    if (plan::distance(to_plan(pose.position), home) <= config_.home_tolerance_m) {
      finish(SessionState::kDone, now_us);
    } else {
      home_attempts_ = 0;
      state_ = SessionState::kPlanningHome;
    }
    return;
  }
  if (seconds(leg_start_us_, now_us) <= config_.waypoint_timeout_s) return;
  hal_.motion->stop();
  push_trail(to_plan(pose.position));  // stopped partway along a straight leg
  if (stats_.used_trail) {
    log(hal::LogLevel::kError, "stuck on the way home");
    finish(SessionState::kFailed, now_us);
  } else {
    state_ = SessionState::kPlanningHome;
  }
}

void SessionController::abort() {
  if (!in_session()) return;
  hal_.motion->stop();
  finish(SessionState::kFailed, hal_.clock->now_us());
}

void SessionController::finish(SessionState final_state, std::uint64_t now_us) {
  stats_.duration_s = seconds(session_start_us_, now_us);
  if (!returning_) stats_.explore_s = stats_.duration_s;
  stats_.returned_home = final_state == SessionState::kDone;
  if (map_->in_session()) map_->end_session();
  state_ = final_state;
  log(final_state == SessionState::kDone ? hal::LogLevel::kInfo : hal::LogLevel::kError,
      final_state == SessionState::kDone ? "session ends at home" : "session ends away from home");
}

}  // namespace revisit::explore
