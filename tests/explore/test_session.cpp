// SessionController with a scripted HAL: the state machine's transitions and failure paths.
#include <gtest/gtest.h>

#include <memory>
#include <vector>

#include "core/explore/session_controller.hpp"
#include "tests/explore/scripted_hal.hpp"
#include "tests/explore/small_explorer_config.hpp"
#include "tests/explore/test_map.hpp"
#include "tests/support/alloc_counter.hpp"

namespace revisit::explore {
namespace {

ExplorerConfig explorer_config() { return test::small_explorer_config(40, 400, 300, 300); }

// Everything a session needs, with a blind sensor and a teleporting (or stuck) motion. The
// explorer's gain looks at a hand-built map (all unknown: always something to see).
struct Rig {
  // revisit: the revisit view before exploring, or with on_way_home after it.
  explicit Rig(SessionConfig sc = {}, bool revisit = false, bool park = true,
               bool on_way_home = false)
      : motion(sc.home), sensor(&motion) {
    map::MapConfig mc;
    mc.block_capacity = 64;
    ec = explorer_config();
    if (revisit) {
      ec.revisit.enabled = true;
      ec.revisit.park_facing_changes = park;
      ec.revisit.on_way_home = on_way_home;
      ec.revisit.candidates = 48;
      ec.revisit.lambda = 0.0f;
      ec.revisit.min_expected_changes = 5.0f;
    }
    buffer.resize(map::DynamicMap::required_bytes(mc) + Explorer::required_bytes(ec, 0.1f) +
                  SessionController::required_bytes(sc, sensor.info().max_points()) + 1024);
    MemoryArena arena(buffer.data(), buffer.size());
    EXPECT_EQ(dmap.init(mc, arena), Status::kOk);
    EXPECT_EQ(explorer.init(ec, 0.1f, arena, &checker, &gain_map), Status::kOk);
    SessionController::Hal hal;
    hal.sensor = &sensor;
    hal.pose = &motion;
    hal.motion = &motion;
    hal.clock = &clock;
    EXPECT_EQ(controller.init(sc, hal, &dmap, &explorer, arena), Status::kOk);
  }
  // Steps until the session is over (or max_steps); records every state seen.
  void run(int max_steps = 5000) {
    for (int i = 0; i < max_steps && controller.in_session(); ++i) {
      states.push_back(controller.step(rng));
      clock.advance_s(0.1);
      if (on_step) on_step(*this);
    }
  }
  bool saw(SessionState s) const {
    for (SessionState x : states)
      if (x == s) return true;
    return false;
  }

  ExplorerConfig ec;
  test::ManualClock clock;
  test::ScriptedMotion motion;
  test::BlindSensor sensor;
  test::SwitchChecker checker;
  test::HandMap gain_map;
  std::vector<unsigned char> buffer;
  map::DynamicMap dmap;
  Explorer explorer;
  SessionController controller;
  int counter = 0;  // for on_step's own use
  int mark = 0;
  std::vector<plan::Vec3f> saved_trail;
  Rng rng{3};
  std::vector<SessionState> states;
  void (*on_step)(Rig&) = nullptr;
};

SessionConfig short_session() {
  SessionConfig c;
  c.budget_s = 2.0f;
  c.scan_period_s = 0.2f;
  c.target_timeout_s = 0.5f;
  c.waypoint_timeout_s = 0.5f;
  c.body_clear_radius_m = 0.0f;
  return c;
}

TEST(Session, ExploresThenReturnsHomeAndClosesTheMapSession) {
  Rig rig(short_session());
  ASSERT_EQ(rig.controller.begin_session(), Status::kOk);
  EXPECT_TRUE(rig.dmap.in_session());
  rig.run();
  EXPECT_EQ(rig.controller.state(), SessionState::kDone);
  EXPECT_TRUE(rig.saw(SessionState::kFlyingToTarget));
  EXPECT_TRUE(rig.saw(SessionState::kReturning));
  const SessionStats& s = rig.controller.stats();
  EXPECT_TRUE(s.returned_home);
  EXPECT_GT(s.replans, 1u);
  EXPECT_GT(s.targets_reached, 0u);
  EXPECT_GE(s.explore_s, 2.0f);
  EXPECT_GT(s.scans, 5u);
  EXPECT_FALSE(rig.dmap.in_session());
  EXPECT_EQ(rig.dmap.stats().sessions_completed, 1u);
  hal::Pose p;
  rig.motion.pose(&p, nullptr);
  EXPECT_LE(std::hypot(p.position.x, p.position.y, p.position.z - 1.0f), 0.3f);
  // The next session can begin.
  EXPECT_EQ(rig.controller.begin_session(), Status::kOk);
}

TEST(Session, BeginAwayFromHomeIsRefused) {
  Rig rig(short_session());
  rig.motion.place(hal::Pose{{3, 0, 1}, 0});
  EXPECT_EQ(rig.controller.begin_session(), Status::kWrongState);
  EXPECT_FALSE(rig.dmap.in_session());
}

TEST(Session, BeginTwiceIsRefused) {
  Rig rig(short_session());
  ASSERT_EQ(rig.controller.begin_session(), Status::kOk);
  EXPECT_EQ(rig.controller.begin_session(), Status::kWrongState);
}

TEST(Session, NoPositiveGainReturnsHomeEarly) {
  Rig rig(short_session());
  rig.gain_map.set_session(1, true);
  for (int x = -60; x <= 60; ++x)
    for (int y = -60; y <= 60; ++y)
      for (int z = 0; z < 20; ++z) rig.gain_map.set({x, y, z}, false, 1);
  ASSERT_EQ(rig.controller.begin_session(), Status::kOk);
  rig.run();
  EXPECT_EQ(rig.controller.state(), SessionState::kDone);
  EXPECT_TRUE(rig.controller.stats().ended_no_gain);
  EXPECT_EQ(rig.controller.stats().replans, 1u);
  EXPECT_LT(rig.controller.stats().explore_s, 2.0f);
}

TEST(Session, UnreachableTargetsAreBlacklisted) {
  SessionConfig c = short_session();
  c.max_target_attempts = 1;
  Rig rig(c);
  rig.motion.stuck = true;  // never arrives anywhere (but is at home all along)
  ASSERT_EQ(rig.controller.begin_session(), Status::kOk);
  rig.run();
  const SessionStats& s = rig.controller.stats();
  EXPECT_GT(s.targets_abandoned, 0u);
  EXPECT_EQ(s.blacklisted, s.targets_abandoned);
  EXPECT_EQ(rig.explorer.blacklist_size(), s.blacklisted);
  EXPECT_EQ(rig.controller.state(), SessionState::kDone);  // it never left home
}

TEST(Session, RepeatedFailuresNearOneTargetAreCountedBeforeBlacklisting) {
  SessionConfig c = short_session();
  c.max_target_attempts = 1000;  // never reached: nothing is blacklisted
  Rig rig(c);
  rig.motion.stuck = true;
  ASSERT_EQ(rig.controller.begin_session(), Status::kOk);
  rig.run();
  EXPECT_GT(rig.controller.stats().targets_abandoned, 0u);
  EXPECT_EQ(rig.controller.stats().blacklisted, 0u);
}

TEST(Session, NoPathHomeFallsBackOnTheFlownTrail) {
  Rig rig(short_session());
  rig.on_step = [](Rig& r) {
    if (r.controller.state() == SessionState::kPlanningHome) r.checker.block_all = true;
  };
  ASSERT_EQ(rig.controller.begin_session(), Status::kOk);
  rig.run();
  const SessionStats& s = rig.controller.stats();
  EXPECT_EQ(rig.controller.state(), SessionState::kDone);
  EXPECT_TRUE(s.used_trail);
  EXPECT_EQ(s.home_searches, rig.controller.config().home_search_attempts);
  EXPECT_TRUE(s.returned_home);
}

// Whether a -> b is a leg the motion flew among its first `visits` places (consecutive ones,
// either direction).
bool flown_leg(const test::ScriptedMotion& m, int visits, const plan::Vec3f& a,
               const plan::Vec3f& b) {
  auto same = [](const hal::Vec3f& v, const plan::Vec3f& p) {
    return v.x == p.x && v.y == p.y && v.z == p.z;
  };
  if (a.x == b.x && a.y == b.y && a.z == b.z) return true;
  for (int i = 0; i + 1 < visits; ++i) {
    if ((same(m.visited[i], a) && same(m.visited[i + 1], b)) ||
        (same(m.visited[i], b) && same(m.visited[i + 1], a))) {
      return true;
    }
  }
  return false;
}

// The way home starts on a planned path, gets stuck partway and no new path is found: the trail
// flown back must hold the legs of the path too (a trail without them cut through walls in a
// simulated mission).
TEST(Session, TheTrailFlownBackHoldsOnlyLegsThatWereFlown) {
  Rig rig(short_session());
  rig.on_step = [](Rig& r) {
    const SessionState s = r.controller.state();
    if (s == SessionState::kPlanningHome) r.checker.max_edge_m = 0.5f;  // a way home of legs
    if (s == SessionState::kReturning && !r.controller.stats().used_trail) {
      if (++r.counter == 3) {  // two waypoints into the planned way home
        r.motion.stuck = true;
        r.checker.block_all = true;  // no new path home from here
      }
    }
    // Free again once it gave up on the planned way (so the trail's first leg can be flown);
    // what it flew before the trail is what the trail may hold.
    if (s == SessionState::kPlanningHome && r.checker.block_all) {
      r.motion.stuck = false;
      r.mark = r.motion.visits;
    }
    if (r.controller.stats().used_trail && r.saved_trail.empty()) {  // the trail as flown back
      r.saved_trail.assign(r.controller.trail(), r.controller.trail() + r.controller.trail_size());
    }
  };
  ASSERT_EQ(rig.controller.begin_session(), Status::kOk);
  rig.run();
  const SessionStats& st = rig.controller.stats();
  ASSERT_TRUE(st.used_trail);
  ASSERT_GE(rig.counter, 3);
  const std::vector<plan::Vec3f>& trail = rig.saved_trail;
  ASSERT_GE(trail.size(), 2u);
  for (std::size_t i = 0; i + 1 < trail.size(); ++i) {
    EXPECT_TRUE(flown_leg(rig.motion, rig.mark, trail[i], trail[i + 1])) << "trail leg " << i;
  }
  EXPECT_EQ(rig.controller.state(), SessionState::kDone);
}

// A trail longer than the path buffer is flown back a buffer at a time, each part from where
// the last one ended, all the way home.
TEST(Session, ALongTrailIsFlownBackInParts) {
  SessionConfig c = short_session();
  c.path_capacity = 2;
  Rig rig(c);
  rig.on_step = [](Rig& r) {
    if (r.controller.state() == SessionState::kPlanningHome && !r.checker.block_all) {
      r.checker.block_all = true;  // never a planned way home
      r.mark = r.motion.visits;
      r.counter = static_cast<int>(r.controller.trail_size());
    }
  };
  ASSERT_EQ(rig.controller.begin_session(), Status::kOk);
  rig.run();
  ASSERT_GT(rig.counter, 4);  // more trail points than one buffer holds
  EXPECT_TRUE(rig.controller.stats().used_trail);
  EXPECT_EQ(rig.controller.state(), SessionState::kDone);
  // Flown back: the places visited after the turn home are the trail's, in reverse.
  for (int i = rig.mark; i < rig.motion.visits; ++i) {
    const hal::Vec3f& v = rig.motion.visited[i];
    const plan::Vec3f& t = rig.controller.trail()[rig.counter - 2 - (i - rig.mark)];
    EXPECT_TRUE(v.x == t.x && v.y == t.y && v.z == t.z) << "visit " << i;
  }
}

// A leg planned on an older map, then a scan shows it blocked (an object that appeared since
// the last session): the flight stops there and the explorer plans again.
TEST(Session, AScanThatBlocksTheLegAheadStopsTheFlight) {
  Rig rig(short_session());
  rig.motion.stuck = true;  // the flight to the target takes a while
  rig.on_step = [](Rig& r) {
    if (r.controller.state() == SessionState::kFlyingToTarget && r.counter++ == 0) {
      r.checker.block_all = true;  // what the next scan shows
    }
    if (r.controller.stats().legs_blocked > 0) r.checker.block_all = false;  // elsewhere is free
  };
  ASSERT_EQ(rig.controller.begin_session(), Status::kOk);
  rig.run();
  const SessionStats& st = rig.controller.stats();
  EXPECT_EQ(st.legs_blocked, 1u);
  EXPECT_GE(st.replans, 2u);                               // planned again from where it stopped
  EXPECT_EQ(rig.controller.state(), SessionState::kDone);  // it never left home
}

TEST(Session, StuckOnTheWayHomeFailsAndStillClosesTheMapSession) {
  Rig rig(short_session());
  rig.on_step = [](Rig& r) {
    if (r.controller.state() == SessionState::kPlanningHome) {
      r.checker.block_all = true;
      r.motion.stuck = true;
    }
  };
  ASSERT_EQ(rig.controller.begin_session(), Status::kOk);
  rig.run();
  EXPECT_EQ(rig.controller.state(), SessionState::kFailed);
  EXPECT_FALSE(rig.controller.stats().returned_home);
  EXPECT_FALSE(rig.dmap.in_session());
}

TEST(Session, ReplanLimitTurnsHome) {
  SessionConfig c = short_session();
  c.budget_s = 1000.0f;
  c.max_replans = 5;
  Rig rig(c);
  ASSERT_EQ(rig.controller.begin_session(), Status::kOk);
  rig.run();
  EXPECT_EQ(rig.controller.state(), SessionState::kDone);
  EXPECT_TRUE(rig.controller.stats().hit_replan_limit);
  EXPECT_EQ(rig.controller.stats().replans, 5u);
}

TEST(Session, DistanceBudgetEndsExploring) {
  SessionConfig c = short_session();
  c.budget_s = 0.0f;
  c.budget_m = 3.0f;
  Rig rig(c);
  ASSERT_EQ(rig.controller.begin_session(), Status::kOk);
  rig.run();
  EXPECT_EQ(rig.controller.state(), SessionState::kDone);
  EXPECT_FALSE(rig.controller.stats().hit_replan_limit);
  EXPECT_GE(rig.controller.stats().distance_m, 3.0f);
}

TEST(Session, AbortClosesTheSession) {
  Rig rig(short_session());
  ASSERT_EQ(rig.controller.begin_session(), Status::kOk);
  rig.controller.step(rig.rng);
  rig.controller.abort();
  EXPECT_EQ(rig.controller.state(), SessionState::kFailed);
  EXPECT_FALSE(rig.dmap.in_session());
}

TEST(Session, ASessionNeverAllocates) {
  Rig rig(short_session());
  test::AllocationScope scope;
  ASSERT_EQ(rig.controller.begin_session(), Status::kOk);
  for (int i = 0; i < 2000 && rig.controller.in_session(); ++i) {
    rig.controller.step(rig.rng);
    rig.clock.advance_s(0.1);
  }
  EXPECT_EQ(scope.count(), 0u);
  EXPECT_EQ(rig.controller.state(), SessionState::kDone);
}

// Observed free space x -1..4, y -2..2, z 0.5..1.5 around home (0, 0, 1), and in it a
// 4 x 4 x 4-voxel object centred at `centre` (one block) that was occupied with p_of = 1/2 and
// last seen in session 3; session 5 is open on the gain's map.
void place_changing_object(test::HandMap& map, const plan::Vec3f& centre) {
  map.set_session(5, true);
  for (int x = -10; x < 40; ++x)
    for (int y = -20; y < 20; ++y)
      for (int z = 5; z < 15; ++z) map.set({x, y, z}, false, 1, 20, 0, 0, 0);
  const map::VoxelKey c = map.key(centre.x, centre.y, centre.z);
  for (int x = c.x - 2; x < c.x + 2; ++x)
    for (int y = c.y - 2; y < c.y + 2; ++y)
      for (int z = c.z - 2; z < c.z + 2; ++z) map.set({x, y, z}, true, 3, 0, 0, 8, 4);
}

TEST(Session, ARevisitFliesToTheViewOfTheLikeliestChangesFirst) {
  Rig rig(short_session(), true);
  // In block (3, 0, 1): x 2.4..3.2, y 0..0.8, z 0.8..1.6; beyond the 2 m gain range of home.
  const plan::Vec3f object{2.8f, 0.4f, 1.2f};
  place_changing_object(rig.gain_map, object);
  ASSERT_EQ(rig.controller.begin_session(), Status::kOk);
  rig.run();
  EXPECT_EQ(rig.controller.state(), SessionState::kDone);
  EXPECT_TRUE(rig.saw(SessionState::kRevisiting));
  const SessionStats& s = rig.controller.stats();
  EXPECT_TRUE(s.revisit_planned);
  EXPECT_TRUE(s.revisit_reached);
  EXPECT_FLOAT_EQ(s.revisit_expected_changes, 64 * 0.75f);
  // Revisiting comes before the first replan, and its flight ends within view of the object.
  std::size_t first_revisit = rig.states.size(), first_flight = rig.states.size();
  for (std::size_t i = rig.states.size(); i-- > 0;) {
    if (rig.states[i] == SessionState::kRevisiting) first_revisit = i;
    if (rig.states[i] == SessionState::kFlyingToTarget) first_flight = i;
  }
  EXPECT_LT(first_revisit, first_flight);
  bool in_view = false;
  for (int i = 0; i < rig.motion.visits; ++i) {
    const hal::Vec3f& v = rig.motion.visited[i];
    in_view = in_view || plan::distance(plan::Vec3f{v.x, v.y, v.z}, object) <= 2.0f;
  }
  EXPECT_TRUE(in_view);
  EXPECT_TRUE(s.returned_home);
}

// A revisit session whose motion never moves: the leg to the view is planned, never flown.
void run_stuck_revisit(Rig& rig) {
  place_changing_object(rig.gain_map, {2.8f, 0.4f, 1.2f});
  rig.motion.stuck = true;
  ASSERT_EQ(rig.controller.begin_session(), Status::kOk);
  rig.run();
  EXPECT_EQ(rig.controller.state(), SessionState::kDone);
  EXPECT_TRUE(rig.controller.stats().revisit_planned);
  EXPECT_FALSE(rig.controller.stats().revisit_reached);
}

TEST(Session, ARevisitLegNotFlownInTimeFallsBackToExploring) {
  Rig rig(short_session(), true);
  run_stuck_revisit(rig);
  const SessionStats& s = rig.controller.stats();
  // The waypoint timeout (0.5 s) ends the leg within the 2 s budget: the session replans.
  std::size_t last_revisit = 0;
  for (std::size_t i = 0; i < rig.states.size(); ++i) {
    if (rig.states[i] == SessionState::kRevisiting) last_revisit = i;
  }
  ASSERT_LT(last_revisit + 1, rig.states.size());
  EXPECT_EQ(rig.states[last_revisit + 1], SessionState::kExploring);
  EXPECT_GT(s.replans, 0u);
  EXPECT_TRUE(s.returned_home);
}

TEST(Session, TheBudgetEndsARevisitLegAndTurnsHome) {
  SessionConfig c = short_session();
  c.waypoint_timeout_s = 10.0f;  // longer than the 2 s budget
  Rig rig(c, true);
  run_stuck_revisit(rig);
  const SessionStats& s = rig.controller.stats();
  EXPECT_EQ(s.replans, 0u);  // no exploring after the leg: the budget was spent on it
  EXPECT_GE(s.explore_s, c.budget_s);
  EXPECT_LT(s.explore_s, c.budget_s + 0.5f);
  EXPECT_FALSE(rig.saw(SessionState::kFlyingToTarget));
  EXPECT_TRUE(s.returned_home);
}

TEST(Session, OnTheWayHomeTheRevisitComesAfterExploring) {
  Rig rig(short_session(), true, true, true);
  const plan::Vec3f object{2.8f, 0.4f, 1.2f};
  place_changing_object(rig.gain_map, object);
  ASSERT_EQ(rig.controller.begin_session(), Status::kOk);
  rig.run();
  EXPECT_EQ(rig.controller.state(), SessionState::kDone);
  const SessionStats& s = rig.controller.stats();
  EXPECT_TRUE(s.revisit_planned);
  EXPECT_TRUE(s.revisit_reached);
  EXPECT_TRUE(s.returned_home);
  // Exploring first (a replan and its flight), then the view, then the way home.
  std::size_t first_flight = rig.states.size(), first_revisit = rig.states.size();
  std::size_t last_revisit = 0;
  for (std::size_t i = 0; i < rig.states.size(); ++i) {
    if (rig.states[i] == SessionState::kFlyingToTarget && first_flight == rig.states.size()) {
      first_flight = i;
    }
    if (rig.states[i] == SessionState::kRevisiting) {
      if (first_revisit == rig.states.size()) first_revisit = i;
      last_revisit = i;
    }
  }
  ASSERT_LT(first_revisit, rig.states.size());
  EXPECT_LT(first_flight, first_revisit);
  for (std::size_t i = first_revisit; i < rig.states.size(); ++i) {
    EXPECT_NE(rig.states[i], SessionState::kFlyingToTarget) << "explored again after the view";
  }
  ASSERT_LT(last_revisit + 1, rig.states.size());
  EXPECT_EQ(rig.states[last_revisit + 1], SessionState::kPlanningHome);
  bool in_view = false;
  for (int i = 0; i < rig.motion.visits; ++i) {
    const hal::Vec3f& v = rig.motion.visited[i];
    in_view = in_view || plan::distance(plan::Vec3f{v.x, v.y, v.z}, object) <= 2.0f;
  }
  EXPECT_TRUE(in_view);
}

// A view within the home tolerance of where exploring ended is a detour of one waypoint (turn
// to it): it ends at the view's yaw, not at the yaw the drone parks with at home.
TEST(Session, AOneWaypointViewOnTheWayHomeIsFacedNotHomesYaw) {
  SessionConfig c = short_session();
  c.home.yaw_rad = -2.0f;
  c.home_tolerance_m = 4.0f;      // candidate views lie within 2 m of the object, 1.7 m from home
  Rig rig(c, true, false, true);  // parking off: home's yaw stays -2
  place_changing_object(rig.gain_map, {1.2f, 1.2f, 1.2f});
  rig.motion.stuck = true;  // exploring goes nowhere: the way home starts at home
  static float yaw_at_view, bearing_to_object;
  yaw_at_view = bearing_to_object = 100.0f;
  rig.on_step = [](Rig& r) {
    const SessionState s = r.controller.state();
    if (s == SessionState::kPlanningHome) r.motion.stuck = false;
    if (s == SessionState::kPlanningHome && r.saw(SessionState::kRevisiting) && r.counter++ == 0) {
      hal::Pose p;
      r.motion.pose(&p, nullptr);
      yaw_at_view = p.yaw_rad;
      bearing_to_object = std::atan2(1.2f - p.position.y, 1.2f - p.position.x);
    }
  };
  ASSERT_EQ(rig.controller.begin_session(), Status::kOk);
  rig.run();
  ASSERT_TRUE(rig.controller.stats().revisit_reached);
  ASSERT_EQ(rig.counter, 1);
  float d = std::fabs(yaw_at_view - bearing_to_object);
  if (d > 3.14159265f) d = 2.0f * 3.14159265f - d;
  EXPECT_LE(d, 1.0f) << "yaw " << yaw_at_view << ", object at bearing " << bearing_to_object;
  EXPECT_GT(std::fabs(yaw_at_view - c.home.yaw_rad), 0.1f);
}

// A scan that blocks the leg to the view on the way home ends the detour: the session goes home
// from there and explores no more, even with budget left (exploring ended with no gain).
TEST(Session, ABlockedLegOnTheWayHomeGoesHome) {
  SessionConfig c = short_session();
  c.budget_s = 1000.0f;
  c.max_replans = 2;  // exploring ends long before the budget
  Rig rig(c, true, true, true);
  place_changing_object(rig.gain_map, {2.8f, 0.4f, 1.2f});
  rig.on_step = [](Rig& r) {
    const bool detour = r.controller.state() == SessionState::kRevisiting;
    if (detour && r.counter++ == 0) {
      r.motion.stuck = true;  // the leg is under way when the next scan comes
      r.checker.block_all = true;
    }
    if (r.controller.stats().legs_blocked > 0 && r.checker.block_all) {
      r.checker.block_all = false;
      r.motion.stuck = false;
      r.mark = static_cast<int>(r.states.size());
    }
  };
  ASSERT_EQ(rig.controller.begin_session(), Status::kOk);
  rig.run();
  const SessionStats& s = rig.controller.stats();
  ASSERT_EQ(s.legs_blocked, 1u);
  ASSERT_GT(rig.mark, 0);
  EXPECT_EQ(rig.states[rig.mark - 1], SessionState::kPlanningHome);
  for (std::size_t i = rig.mark; i < rig.states.size(); ++i) {
    EXPECT_NE(rig.states[i], SessionState::kFlyingToTarget) << "explored after the blocked leg";
    EXPECT_NE(rig.states[i], SessionState::kExploring) << "explored after the blocked leg";
  }
  EXPECT_EQ(s.replans, 2u);
  EXPECT_EQ(rig.controller.state(), SessionState::kDone);
  EXPECT_TRUE(s.returned_home);
}

TEST(Session, TheBudgetDoesNotCutTheLegOnTheWayHome) {
  SessionConfig c = short_session();
  c.waypoint_timeout_s = 10.0f;  // longer than the 2 s budget
  Rig rig(c, true, true, true);
  run_stuck_revisit(rig);
  const SessionStats& s = rig.controller.stats();
  // The leg begins once the budget is spent and lasts until its waypoint timeout.
  EXPECT_GE(s.explore_s, c.budget_s);
  EXPECT_GE(s.duration_s, s.explore_s + c.waypoint_timeout_s - 0.2f);
  EXPECT_TRUE(s.returned_home);
}

TEST(Session, WithoutRevisitTheSessionStartsWithAReplan) {
  Rig rig(short_session());
  place_changing_object(rig.gain_map, {2.8f, 0.4f, 1.2f});
  ASSERT_EQ(rig.controller.begin_session(), Status::kOk);
  rig.run();
  EXPECT_FALSE(rig.saw(SessionState::kRevisiting));
  EXPECT_FALSE(rig.controller.stats().revisit_planned);
  EXPECT_FALSE(rig.controller.stats().parked_facing_changes);
}

TEST(Session, TheSessionEndsAtHomeFacingTheLikeliestChanges) {
  Rig rig(short_session(), true);
  const plan::Vec3f object{1.2f, 1.2f, 1.2f};  // 1.7 m from home, up and to the left
  place_changing_object(rig.gain_map, object);
  ASSERT_EQ(rig.controller.begin_session(), Status::kOk);
  rig.run();
  ASSERT_EQ(rig.controller.state(), SessionState::kDone);
  EXPECT_TRUE(rig.controller.stats().parked_facing_changes);
  hal::Pose p;
  rig.motion.pose(&p, nullptr);
  const float bearing = std::atan2(object.y - p.position.y, object.x - p.position.x);
  float d = std::fabs(p.yaw_rad - bearing);
  if (d > 3.14159265f) d = 2.0f * 3.14159265f - d;
  EXPECT_LE(d, 10.0f * 3.14159265f / 180.0f);
}

TEST(Session, WithParkingOffTheSessionEndsAtHomesYaw) {
  SessionConfig c = short_session();
  c.home.yaw_rad = -2.0f;  // far from the object's bearing (+0.79 rad)
  Rig rig(c, true, false);
  place_changing_object(rig.gain_map, {1.2f, 1.2f, 1.2f});
  ASSERT_EQ(rig.controller.begin_session(), Status::kOk);
  rig.run();
  ASSERT_EQ(rig.controller.state(), SessionState::kDone);
  EXPECT_FALSE(rig.controller.stats().parked_facing_changes);
  hal::Pose p;
  rig.motion.pose(&p, nullptr);
  EXPECT_NEAR(p.yaw_rad, c.home.yaw_rad, 0.05f);
}

}  // namespace
}  // namespace revisit::explore
