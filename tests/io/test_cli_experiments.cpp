// End-to-end checks of `revisit experiments`, running the real executable on one-session
// campaigns: the runs chosen with --setups, one report with the targets, one campaign per seed
// with --seeds, and one-line usage errors before anything runs.
#include <gtest/gtest.h>

#include <filesystem>
#include <fstream>
#include <string>

#include "cli_runner.hpp"

namespace revisit::test {
namespace {

class CliExperiments : public ::testing::Test {
 protected:
  std::string out() const { return tmp_.path("out"); }

  TempDir tmp_{"revisit_cli_experiments_"};
  const std::filesystem::path& dir_ = tmp_.dir();
};

TEST_F(CliExperiments, TheChosenSetupsRunAndTheReportChecksTheirTargets) {
  const CliOutcome o = run_cli(
      "experiments --sessions 1 --envs four-rooms --setups none,dynamic-off "
      "--out '" +
      out() + "'");
  ASSERT_EQ(o.exit_code, 0) << o.out;
  EXPECT_TRUE(std::filesystem::is_regular_file(dir_ / "out/four-rooms-none/metrics.json"));
  EXPECT_TRUE(std::filesystem::is_regular_file(dir_ / "out/four-rooms-dynamic-off/metrics.json"));
  EXPECT_FALSE(std::filesystem::exists(dir_ / "out/four-rooms-dynamic-on"));
  const std::string report = tmp_.read("out/report.md");
  EXPECT_NE(report.find("--setups none,dynamic-off --seed 1"), std::string::npos) << report;
  EXPECT_NE(report.find("| no objects | dynamic objects, gain off |"), std::string::npos) << report;
  EXPECT_NE(report.find("| session s / m flown, mean | "), std::string::npos) << report;
  EXPECT_NE(report.find("| 0 collisions, 100% return home in every run | 0 collisions"),
            std::string::npos)
      << report;
  EXPECT_NE(report.find("four rooms, no objects: each room visited in 20–30% of sessions"),
            std::string::npos)
      << report;
}

TEST_F(CliExperiments, SeveralSeedsRunOneCampaignEachAndReportTheTargetsPerSeed) {
  const CliOutcome o = run_cli(
      "experiments --sessions 1 --envs four-rooms --setups dynamic-off "
      "--seeds 3,5 --out '" +
      out() + "'");
  ASSERT_EQ(o.exit_code, 0) << o.out;
  for (const char* seed : {"seed-3", "seed-5"}) {
    EXPECT_TRUE(std::filesystem::is_regular_file(dir_ / "out" / seed /
                                                 "four-rooms-dynamic-off/metrics.json"))
        << seed;
    EXPECT_NE(tmp_.read(std::string("out/") + seed + "/report.md").find("## Targets (issue 6)"),
              std::string::npos)
        << seed;
  }
  const std::string summary = tmp_.read("out/report.md");
  EXPECT_NE(summary.find("| target | seed 3 | seed 5 | met in |"), std::string::npos) << summary;
  EXPECT_NE(summary.find("| 0 collisions, 100% return home in every run | yes: "),
            std::string::npos)
      << summary;
  EXPECT_NE(summary.find(" | 2 of 2 |"), std::string::npos) << summary;
  EXPECT_NE(summary.find("[seed 5](seed-5/report.md)"), std::string::npos) << summary;
}

TEST_F(CliExperiments, SeveralSeedsCountTheSeedsInWhichAGainMetAllItsComparisons) {
  const CliOutcome o = run_cli(
      "experiments --sessions 1 --envs four-rooms --setups "
      "dynamic-off,dynamic-on --seeds 3,5 --out '" +
      out() + "'");
  ASSERT_EQ(o.exit_code, 0) << o.out;
  const std::string summary = tmp_.read("out/report.md");
  EXPECT_NE(summary.find("## All three comparisons with the gain off met"), std::string::npos)
      << summary;
  // In one session no box changes, so no detection latency is measured: never all three met.
  EXPECT_NE(summary.find("| four-rooms, thesis gain | none | 0 of 2 |"), std::string::npos)
      << summary;
  EXPECT_NE(summary.find("| every environment and gain | | 0 of 2 |"), std::string::npos)
      << summary;
}

TEST_F(CliExperiments, AnUnknownSetupStopsItBeforeAnyRun) {
  const CliOutcome o = run_cli("experiments --setups none,dynamic-offf --out '" + out() + "'");
  EXPECT_EQ(o.exit_code, 2) << o.out;
  EXPECT_NE(o.out.find("--setups: unknown setup 'dynamic-offf' (one of none, static-off,"),
            std::string::npos)
      << o.out;
  EXPECT_FALSE(std::filesystem::exists(dir_ / "out/report.md"));
}

TEST_F(CliExperiments, AnEnvironmentGivenTwiceStopsItBeforeAnyRun) {
  const CliOutcome o =
      run_cli("experiments --envs four-rooms,apartment,four-rooms --out '" + out() + "'");
  EXPECT_EQ(o.exit_code, 2) << o.out;
  EXPECT_NE(o.out.find("--envs: four-rooms is given twice"), std::string::npos) << o.out;
  EXPECT_FALSE(std::filesystem::exists(dir_ / "out/report.md"));
}

TEST_F(CliExperiments, ASeedThatIsNotAWholeNumberOrIsRepeatedStopsItBeforeAnyRun) {
  CliOutcome o = run_cli("experiments --seeds 1,x --out '" + out() + "'");
  EXPECT_EQ(o.exit_code, 2) << o.out;
  EXPECT_NE(o.out.find("--seeds: 'x' is not a whole number >= 0"), std::string::npos) << o.out;
  o = run_cli("experiments --seeds 2,2 --out '" + out() + "'");
  EXPECT_EQ(o.exit_code, 2) << o.out;
  EXPECT_NE(o.out.find("--seeds: seed 2 is given twice"), std::string::npos) << o.out;
  EXPECT_FALSE(std::filesystem::exists(dir_ / "out/report.md"));
}

TEST_F(CliExperiments, ABadParameterFileStopsItBeforeAnyRun) {
  const std::string cfg = (dir_ / "bad.cfg").string();
  std::ofstream(cfg) << "sim.step_s = 0\n";
  const CliOutcome o = run_cli("experiments --config '" + cfg + "' --out '" + out() + "'");
  EXPECT_EQ(o.exit_code, 2) << o.out;
  EXPECT_NE(o.out.find(cfg + ":1: sim.step_s = 0 is outside [0.001, 1]"), std::string::npos)
      << o.out;
  EXPECT_FALSE(std::filesystem::exists(dir_ / "out/report.md"));
}

}  // namespace
}  // namespace revisit::test
