// MissionMetrics' change-detection latency on scripted sessions: a dynamic box changes, and a
// scripted scan re-observes it part way through a later session.
#include <gtest/gtest.h>

#include <memory>
#include <vector>

#include "core/common/memory_arena.hpp"
#include "core/map/dynamic_map.hpp"
#include "ports/linux/explore/metrics.hpp"
#include "ports/linux/sim/world_parser.hpp"

namespace revisit::explore_port {
namespace {

constexpr double kSession_s = 20.0;

struct Fixture {
  Fixture() {
    sim::WorldParseResult r = sim::parse_world(
        "world t\nhome 0 1.5 0.5\nbox crate 1.0 1.0 0.0 2.0 2.0 1.0 dynamic\n"
        "region all -1 0 0 3 3 1.5\n",
        "t.world");
    EXPECT_TRUE(r.ok);
    world = r.world;
    world.reset_presence();
    map::MapConfig c;
    c.block_capacity = 256;
    buffer.resize(map::DynamicMap::required_bytes(c));
    MemoryArena arena(buffer.data(), buffer.size());
    map = std::make_unique<map::DynamicMap>();
    EXPECT_EQ(map->init(c, arena), Status::kOk);
    // Box share 0.1: the crate's -x face is 100 of its 488 shell voxels.
    metrics = std::make_unique<MissionMetrics>(world, 0.1f, 0.5, 0.1);
  }
  // Hits on the crate's -x face (the first voxel layer inside it).
  void scan_crate_face() {
    std::vector<float> pts;
    for (int i = 0; i < 10; ++i) {
      for (int j = 0; j < 10; ++j) {
        pts.insert(pts.end(), {1.05f, 1.05f + 0.1f * float(i), 0.05f + 0.1f * float(j)});
      }
    }
    const float o[3] = {0.05f, 1.55f, 0.55f};
    map->insert_scan(o, pts.data(), pts.size() / 3, 5.0f);
  }
  // One session; the crate's presence is set first, and `observe_at_s` >= 0 scans it then.
  void session(int n, bool crate_present, double observe_at_s) {
    world.present[0] = crate_present ? 1 : 0;
    metrics->session_start(*map, world, n);
    map->begin_session();
    metrics->session_progress(*map, n, 0.0);
    if (observe_at_s >= 0.0) {
      scan_crate_face();
      metrics->session_progress(*map, n, observe_at_s);
    }
    map->end_session();
    metrics->session_end(*map, n, kSession_s);
  }

  sim::World world;
  std::vector<unsigned char> buffer;
  std::unique_ptr<map::DynamicMap> map;
  std::unique_ptr<MissionMetrics> metrics;
};

TEST(MetricsLatency, ChangeSeenAQuarterIntoTheNextSessionIsAQuarterSession) {
  Fixture f;
  f.session(1, true, 1.0);
  f.session(2, false, 5.0);
  ASSERT_EQ(f.metrics->latencies().size(), 1u);
  EXPECT_DOUBLE_EQ(f.metrics->latencies()[0], 0.25);
  EXPECT_EQ(f.metrics->latencies_whole()[0], 1);
}

TEST(MetricsLatency, EachLatencyIsAlsoKeptUnderItsBox) {
  Fixture f;
  f.session(1, true, 1.0);
  ASSERT_EQ(f.metrics->latencies_by_box().count("crate"), 1u);  // listed before any change
  EXPECT_TRUE(f.metrics->latencies_by_box().at("crate").empty());
  f.session(2, false, 5.0);
  ASSERT_EQ(f.metrics->latencies_by_box().at("crate").size(), 1u);
  EXPECT_DOUBLE_EQ(f.metrics->latencies_by_box().at("crate")[0], 0.25);
}

TEST(MetricsLatency, ChangeMissedForOneSessionAddsAWholeSession) {
  Fixture f;
  f.session(1, true, 1.0);
  f.session(2, false, -1.0);
  EXPECT_TRUE(f.metrics->latencies().empty());
  EXPECT_EQ(f.metrics->unresolved_changes(), 1);
  f.session(3, false, 10.0);
  ASSERT_EQ(f.metrics->latencies().size(), 1u);
  EXPECT_DOUBLE_EQ(f.metrics->latencies()[0], 1.5);
  EXPECT_EQ(f.metrics->latencies_whole()[0], 2);
  EXPECT_EQ(f.metrics->unresolved_changes(), 0);
}

TEST(MetricsLatency, NoChangeNoLatency) {
  Fixture f;
  f.session(1, true, 1.0);
  f.session(2, true, 5.0);
  EXPECT_TRUE(f.metrics->latencies().empty());
}

TEST(MetricsLatency, ObservedOnlyAtTheEndCountsTheWholeSession) {
  Fixture f;
  f.session(1, true, 1.0);
  f.world.present[0] = 0;
  f.metrics->session_start(*f.map, f.world, 2);
  f.map->begin_session();
  f.scan_crate_face();  // no progress call: only session_end sees it
  f.map->end_session();
  f.metrics->session_end(*f.map, 2, kSession_s);
  ASSERT_EQ(f.metrics->latencies().size(), 1u);
  EXPECT_DOUBLE_EQ(f.metrics->latencies()[0], 1.0);
}

}  // namespace
}  // namespace revisit::explore_port
