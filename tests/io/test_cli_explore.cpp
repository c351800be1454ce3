// End-to-end checks of `revisit explore`, running the real executable: a short mission writes
// its outputs and a summary a person can read; a bad parameter file or flag stops it before it
// flies, with one line that names the problem.
#include <gtest/gtest.h>

#include <filesystem>
#include <fstream>
#include <regex>
#include <string>

#include "cli_runner.hpp"

namespace revisit::test {
namespace {

class CliExplore : public ::testing::Test {
 protected:
  std::string path(const std::string& name) const { return tmp_.path(name); }

  TempDir tmp_{"revisit_cli_explore_"};
  const std::filesystem::path& dir_ = tmp_.dir();
};

TEST_F(CliExplore, AShortMissionWritesItsOutputsAndSummarisesThem) {
  const CliOutcome o =
      run_cli("explore --world four-rooms-dynamic --sessions 2 --out '" + path("out") + "'");
  ASSERT_EQ(o.exit_code, 0) << o.out;
  for (const char* file : {"metrics.json", "sessions.csv", "report.md"}) {
    EXPECT_TRUE(std::filesystem::is_regular_file(dir_ / "out" / file)) << file;
  }
  EXPECT_NE(o.out.find("2 sessions: 0 collisions, 100% returned home"), std::string::npos) << o.out;
  EXPECT_NE(o.out.find("regions visited: centre "), std::string::npos) << o.out;
  EXPECT_NE(o.out.find("west "), std::string::npos) << o.out;
  EXPECT_NE(o.out.find(" (dynamic)"), std::string::npos) << o.out;
}

TEST_F(CliExplore, TheReportShowsItsNumbersWithFixedDecimals) {
  const CliOutcome o =
      run_cli("explore --world four-rooms-dynamic --sessions 2 --out '" + path("out") + "'");
  ASSERT_EQ(o.exit_code, 0) << o.out;
  const std::string report = tmp_.read("out/report.md");
  for (
      const char* line :
      {R"(\| return home \| [0-9]+\.[0-9]% \|)",
       R"(\| session, mean \| [0-9]+\.[0-9] s \([0-9]+\.[0-9] s exploring\), [0-9]+\.[0-9] m flown \|)",
       R"(\| replan time \(ms, thread CPU time\) \| median [0-9]+\.[0-9], p99 [0-9]+\.[0-9], max [0-9]+\.[0-9] over )",
       R"(\| Brier score p_fo / p_of \| [0-9]\.[0-9]{3} / [0-9]\.[0-9]{3} \|)",
       R"(\| west \(dynamic objects\) \| [01]\.[0-9]{2} \| [01]\.[0-9]{2} \|)"}) {
    EXPECT_TRUE(std::regex_search(report, std::regex(line))) << line << "\n" << report;
  }
}

TEST_F(CliExplore, WithoutAFlagOrParameterFileTheDynamicGainIsRevisits) {
  const CliOutcome o =
      run_cli("explore --world four-rooms-dynamic --sessions 1 --out '" + path("out") + "'");
  ASSERT_EQ(o.exit_code, 0) << o.out;
  const std::string report = tmp_.read("out/report.md");
  EXPECT_NE(report.find("dynamic objects, dynamic gain revisit"), std::string::npos) << report;
  EXPECT_NE(report.find("--dynamic-gain revisit "), std::string::npos) << report;
}

TEST_F(CliExplore, MetricsJsonHoldsEveryTopLevelKeyTheIssueAsksFor) {
  const CliOutcome o =
      run_cli("explore --world four-rooms-dynamic --sessions 2 --out '" + path("out") + "'");
  ASSERT_EQ(o.exit_code, 0) << o.out;
  const std::string json = tmp_.read("out/metrics.json");
  for (const char* key :
       {"\"sessions\": 2", "\"collisions\": ", "\"return_home_rate\": ", "\"regions\": {",
        "\"detection_latency_sessions\": {\"median\": ", "\"p90\": ", "\"count\": ",
        "\"staleness_mean\": ", "\"brier_p_fo\": ", "\"brier_p_of\": ",
        "\"replan_ms\": {\"median\": ", "\"p99\": ", "\"max\": "}) {
    EXPECT_NE(json.find(key), std::string::npos) << key;
  }
  // Each dynamic box of the world, by name, with its own latency.
  for (const char* box : {"\"object-a\": {\"median\": ", "\"object-b\": {\"median\": ",
                          "\"object-c\": {\"median\": "}) {
    EXPECT_NE(json.find(box), std::string::npos) << box;
  }
  EXPECT_NE(json.find("\"detection_latency_by_box\": {"), std::string::npos);
  EXPECT_NE(
      tmp_.read("out/report.md").find("| the same by box (median sessions, changes) | object-a "),
      std::string::npos);
  EXPECT_NE(tmp_.read("out/report.md").find("| session, mean | "), std::string::npos);
}

TEST_F(CliExplore, ABadParameterFileStopsItWithFileAndLine) {
  const std::string cfg = path("bad.cfg");
  std::ofstream(cfg) << "# a comment\nsim.step_s = 0\n";
  const CliOutcome o =
      run_cli("explore --sessions 1 --config '" + cfg + "' --out '" + path("out") + "'");
  EXPECT_EQ(o.exit_code, 2) << o.out;
  EXPECT_NE(o.out.find(cfg + ":2: sim.step_s = 0 is outside [0.001, 1]"), std::string::npos)
      << o.out;
  EXPECT_FALSE(std::filesystem::exists(dir_ / "out" / "metrics.json"));
}

TEST_F(CliExplore, ParametersThatDoNotFitTheWorldStopItBeforeItFlies) {
  const std::string cfg = path("slice.cfg");
  std::ofstream(cfg) << "metrics.slice_z_m = 9\n";
  const CliOutcome o = run_cli("explore --world empty-room --sessions 1 --config '" + cfg +
                               "' --out '" + path("out") + "'");
  EXPECT_EQ(o.exit_code, 1) << o.out;
  EXPECT_NE(o.out.find("metrics.slice_z_m = 9 is outside the box of world empty-room"),
            std::string::npos)
      << o.out;
  EXPECT_FALSE(std::filesystem::exists(dir_ / "out" / "metrics.json"));
}

TEST_F(CliExplore, AnUnknownFlagIsAUsageError) {
  const CliOutcome o = run_cli("explore --sesions 3");
  EXPECT_EQ(o.exit_code, 2);
  EXPECT_NE(o.out.find("unknown flag --sesions"), std::string::npos) << o.out;
}

}  // namespace
}  // namespace revisit::test
