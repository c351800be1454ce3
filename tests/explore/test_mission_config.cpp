// Mission parameter files (`revisit explore --config FILE`): the shipped thesis file, the
// parameters' ranges and the rules between them, and errors that name the file, line and
// parameter and change nothing.
#include <gtest/gtest.h>

#include <fstream>
#include <sstream>
#include <string>

#include "ports/linux/explore/mission_config.hpp"

namespace revisit::explore_port {
namespace {

std::string read_file(const std::string& path) {
  std::ifstream in(path, std::ios::binary);
  std::ostringstream text;
  text << in.rdbuf();
  return text.str();
}

std::string described(MissionConfig c) { return describe_config(c); }

// Parses text into the defaults; the error when it fails.
std::string parse_error(const std::string& text) {
  MissionConfig c = default_mission_config();
  std::string error;
  EXPECT_FALSE(parse_config_text(text, "t.cfg", c, &error)) << text;
  return error;
}

TEST(MissionConfig, TheShippedThesisFileHoldsTheCompiledDefaults) {
  MissionConfig c = default_mission_config();
  c.map.resolution_m = 0.3f;  // the file must set it back
  std::string error;
  ASSERT_TRUE(load_config_file(REVISIT_THESIS_CFG, c, &error)) << error;
  EXPECT_EQ(described(c), described(default_mission_config()));
}

// The comment lines right above `name = ...` (below any "# --- section ---"), joined by spaces.
std::string comment_above(const std::string& text, std::size_t line_start) {
  std::string joined;
  while (line_start > 0) {
    const std::size_t prev = text.rfind('\n', line_start - 2);
    const std::size_t begin = prev == std::string::npos ? 0 : prev + 1;
    const std::string line = text.substr(begin, line_start - 1 - begin);
    if (line.rfind("# ", 0) != 0 || line.rfind("# ---", 0) == 0) break;
    joined = joined.empty() ? line.substr(2) : line.substr(2) + " " + joined;
    line_start = begin;
  }
  return joined;
}

TEST(MissionConfig, TheShippedThesisFileSetsAndDocumentsEveryParameter) {
  const std::string text = read_file(REVISIT_THESIS_CFG);
  MissionConfig c = default_mission_config();
  for (const ConfigParam& p : config_params(c)) {
    const std::size_t at = text.find("\n" + p.name + " = ");
    ASSERT_NE(at, std::string::npos) << p.name << " is not in thesis.cfg";
    const std::string comment = comment_above(text, at + 1);
    EXPECT_EQ(comment.substr(0, p.doc.size()), p.doc) << p.name << ": " << comment;
    if (p.type != ConfigParam::Type::kBool) {
      EXPECT_NE(comment.find("valid: " + p.range.text()), std::string::npos)
          << p.name << ": " << comment;
    }
  }
}

TEST(MissionConfig, EveryDefaultLiesInItsRangeAndKeepsEveryRule) {
  std::string error;
  EXPECT_TRUE(validate_mission_config(default_mission_config(), &error)) << error;
  MissionConfig revisit = default_mission_config();
  use_revisits(&revisit.explorer);
  use_gated_dynamic_gain(&revisit.explorer.gain);
  EXPECT_TRUE(validate_mission_config(revisit, &error)) << error;
}

TEST(MissionConfig, ADescribedConfigParsesBackToTheSameConfig) {
  MissionConfig c = default_mission_config();
  c.map.resolution_m = 0.05f;
  c.explorer.gain.hfov_rad = 1.234f;
  c.explorer.gain.revisit_on = false;
  c.explorer.nodes_per_replan = 300;
  c.session.budget_s = 12.5f;
  c.camera.max_range_m = 5.25;
  c.slice_z_m = 0.7;
  MissionConfig back = default_mission_config();
  std::string error;
  ASSERT_TRUE(parse_config_text(describe_config(c), "d.cfg", back, &error)) << error;
  EXPECT_EQ(described(back), described(c));
}

TEST(MissionConfig, CommentsBlankLinesSpacesAndCrlfAreIgnored) {
  MissionConfig c = default_mission_config();
  std::string error;
  ASSERT_TRUE(parse_config_text("# a comment\r\n\r\n   \t\n  session.budget_s\t=  30  # why\r\n",
                                "t.cfg", c, &error))
      << error;
  EXPECT_EQ(c.session.budget_s, 30.0f);
}

TEST(MissionConfig, AnUnknownParameterIsReportedWithFileAndLine) {
  EXPECT_EQ(parse_error("# x\nmap.resolution_m = 0.1\nmap.resolutoin_m = 0.2\n"),
            "t.cfg:3: unknown parameter 'map.resolutoin_m'");
}

TEST(MissionConfig, ALineWithoutEqualsSignIsReported) {
  EXPECT_EQ(parse_error("map.resolution_m 0.1\n"),
            "t.cfg:1: expected 'name = value', not 'map.resolution_m 0.1'");
}

TEST(MissionConfig, AValueOutsideItsRangeNamesTheParameterAndTheRange) {
  // A simulation step of 0 never advances the clock: the mission would never end.
  EXPECT_EQ(parse_error("\n\nsim.step_s = 0\n"), "t.cfg:3: sim.step_s = 0 is outside [0.001, 1]");
  EXPECT_EQ(parse_error("gain.range_m = 0"), "t.cfg:1: gain.range_m = 0 is outside (0, 100]");
  EXPECT_EQ(parse_error("drone.max_speed_mps = -1"),
            "t.cfg:1: drone.max_speed_mps = -1 is outside (0, 100]");
  EXPECT_EQ(parse_error("gain.yaw_bins = 12"), "t.cfg:1: gain.yaw_bins = 12 is outside [36, 4096]");
  EXPECT_EQ(parse_error("gain.hfov_deg = 400"), "t.cfg:1: gain.hfov_deg = 400 is outside (0, 360]");
}

TEST(MissionConfig, AFloatIsCheckedAsItIsHeld) {
  // 1e-50 is above 0 as a double but is 0 as the float the gain holds.
  EXPECT_EQ(parse_error("gain.range_m = 1e-50"), "t.cfg:1: gain.range_m = 0 is outside (0, 100]");
}

TEST(MissionConfig, NumbersMustBeFiniteDecimals) {
  for (const char* v : {"inf", "nan", "0x10", "1e999", "3 m", "", "1,5", "- 1"}) {
    const std::string error = parse_error(std::string("session.budget_s = ") + v);
    EXPECT_EQ(error.rfind("t.cfg:1: not a finite number for session.budget_s", 0), 0u)
        << v << ": " << error;
  }
}

TEST(MissionConfig, CountsMustBeWholeNumbers) {
  EXPECT_EQ(parse_error("planner.nodes_per_replan = 4.5"),
            "t.cfg:1: expected a whole number for planner.nodes_per_replan: '4.5'");
  EXPECT_EQ(parse_error("planner.nodes_per_replan = -1"),
            "t.cfg:1: planner.nodes_per_replan = -1 is outside [1, 100000]");
}

TEST(MissionConfig, SwitchesAcceptTrueFalseOnAndOff) {
  MissionConfig c = default_mission_config();
  std::string error;
  ASSERT_TRUE(
      parse_config_text("gain.unknown_on = off\ngain.revisit_on = false\n"
                        "revisit.enabled = on\ngain.dynamic_on = true\n",
                        "t.cfg", c, &error))
      << error;
  EXPECT_FALSE(c.explorer.gain.unknown_on);
  EXPECT_FALSE(c.explorer.gain.revisit_on);
  EXPECT_TRUE(c.explorer.revisit.enabled);
  EXPECT_TRUE(c.explorer.gain.dynamic_on);
  EXPECT_EQ(parse_error("gain.unknown_on = 1"),
            "t.cfg:1: expected true/false/on/off for gain.unknown_on, not '1'");
}

TEST(MissionConfig, AParameterSetTwiceIsAnError) {
  EXPECT_EQ(parse_error("session.budget_s = 10\n# again\nsession.budget_s = 20\n"),
            "t.cfg:3: session.budget_s is set again (first on line 1)");
}

TEST(MissionConfig, TheRulesBetweenParametersAreChecked) {
  EXPECT_EQ(parse_error("planner.capacity = 100"),
            "t.cfg: planner.capacity = 100 is below planner.nodes_per_replan = 450");
  EXPECT_EQ(parse_error("planner.z_min_m = 2"),
            "t.cfg: planner.z_min_m = 2 is not below planner.z_max_m = 1.6");
  EXPECT_EQ(parse_error("revisit.min_view_m = 5"),
            "t.cfg: revisit.min_view_m = 5 is above revisit.max_view_m = 4");
  EXPECT_EQ(parse_error("sim.step_s = 0.001\nsession.timeout_s = 86400"),
            "t.cfg: session.timeout_s / sim.step_s = 86400000 simulation steps per session, more "
            "than 10000000");
}

TEST(MissionConfig, AFailedParseLeavesTheConfigAsItWas) {
  MissionConfig c = default_mission_config();
  c.session.budget_s = 33.0f;
  const std::string before = described(c);
  std::string error;
  EXPECT_FALSE(parse_config_text("map.resolution_m = 0.2\nsession.budget_s = 5\nbad line\n",
                                 "t.cfg", c, &error));
  EXPECT_EQ(described(c), before);
  EXPECT_FALSE(parse_config_text("planner.nodes_per_replan = 9999\n", "t.cfg", c, &error));
  EXPECT_EQ(described(c), before);  // broke the capacity rule after the line was read
}

TEST(MissionConfig, QuotedInputHasNoControlCharactersAndIsShort) {
  const std::string error =
      parse_error(std::string("bad\x01\x1b[31m") + std::string(100, 'x') + " = 1");
  for (char ch : error) {
    EXPECT_TRUE(ch >= 0x20 && ch < 0x7f) << int(static_cast<unsigned char>(ch));
  }
  EXPECT_LT(error.size(), 80u);
  EXPECT_EQ(error.rfind("t.cfg:1: unknown parameter 'bad??[31mxxx", 0), 0u) << error;
}

TEST(MissionConfig, AMissingFileIsReported) {
  MissionConfig c = default_mission_config();
  std::string error;
  EXPECT_FALSE(load_config_file("/nonexistent/dir/x.cfg", c, &error));
  EXPECT_EQ(error, "/nonexistent/dir/x.cfg: cannot read");
}

}  // namespace
}  // namespace revisit::explore_port
