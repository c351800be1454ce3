#include <gtest/gtest.h>
#include <unistd.h>

#include <cmath>
#include <filesystem>
#include <string>
#include <vector>

#include "ports/linux/cli/flags.hpp"

namespace revisit::cli {
namespace {

FlagSet make_flags() {
  FlagSet flags("demo", "a demo command");
  flags.add_required_string("graph", "input graph");
  flags.add_double("res", 0.1, "voxel size", 0.001, 10.0);
  flags.add_int("scans", 100, "number of scans", 1, 1000);
  flags.add_bool("quiet", false, "less output");
  flags.add_enum("preset", "default", {"default", "fast"}, "preset");
  flags.add_output_file("out", "", "map file");
  flags.add_output_dir("dir", "", "output folder");
  return flags;
}

struct Parsed {
  bool ok;
  bool help;
  std::string error;
};

Parsed parse(FlagSet& flags, const std::vector<std::string>& args) {
  Parsed p{};
  p.ok = flags.parse(args, &p.error, &p.help);
  return p;
}

TEST(FlagSet, DefaultsApplyWhenFlagsAreAbsent) {
  FlagSet flags = make_flags();
  ASSERT_TRUE(parse(flags, {"--graph", "g"}).ok);
  EXPECT_EQ(flags.get_double("res"), 0.1);
  EXPECT_EQ(flags.get_int("scans"), 100);
  EXPECT_FALSE(flags.get_bool("quiet"));
  EXPECT_EQ(flags.get_string("preset"), "default");
  EXPECT_EQ(flags.get_string("out"), "");
  EXPECT_FALSE(flags.is_set("res"));
  EXPECT_TRUE(flags.is_set("graph"));
}

TEST(FlagSet, AcceptsSpaceAndEqualsForms) {
  FlagSet flags = make_flags();
  ASSERT_TRUE(
      parse(flags, {"--graph=a.graph", "--res", "0.05", "--scans=7", "--preset", "fast"}).ok);
  EXPECT_EQ(flags.get_string("graph"), "a.graph");
  EXPECT_EQ(flags.get_double("res"), 0.05);
  EXPECT_EQ(flags.get_int("scans"), 7);
  EXPECT_EQ(flags.get_string("preset"), "fast");
}

TEST(FlagSet, BoolFlagWithoutValueIsTrueAndTakesExplicitValues) {
  FlagSet flags = make_flags();
  ASSERT_TRUE(parse(flags, {"--graph", "g", "--quiet"}).ok);
  EXPECT_TRUE(flags.get_bool("quiet"));
  FlagSet again = make_flags();
  ASSERT_TRUE(parse(again, {"--graph", "g", "--quiet=false"}).ok);
  EXPECT_FALSE(again.get_bool("quiet"));
  FlagSet bad = make_flags();
  const Parsed p = parse(bad, {"--graph", "g", "--quiet=maybe"});
  EXPECT_FALSE(p.ok);
  EXPECT_NE(p.error.find("--quiet"), std::string::npos);
}

TEST(FlagSet, UnknownFlagIsAnErrorNamingIt) {
  FlagSet flags = make_flags();
  const Parsed p = parse(flags, {"--graph", "g", "--resolution", "0.1"});
  EXPECT_FALSE(p.ok);
  EXPECT_NE(p.error.find("unknown flag --resolution"), std::string::npos);
}

TEST(FlagSet, MissingValueIsAnError) {
  FlagSet at_end = make_flags();
  Parsed p = parse(at_end, {"--graph", "g", "--res"});
  EXPECT_FALSE(p.ok);
  EXPECT_NE(p.error.find("--res needs a value"), std::string::npos);
  FlagSet before_flag = make_flags();
  p = parse(before_flag, {"--res", "--graph", "g"});
  EXPECT_FALSE(p.ok);
  EXPECT_NE(p.error.find("--res needs a value"), std::string::npos);
}

TEST(FlagSet, RequiredFlagMustBeGiven) {
  FlagSet flags = make_flags();
  const Parsed p = parse(flags, {"--res", "0.2"});
  EXPECT_FALSE(p.ok);
  EXPECT_NE(p.error.find("--graph is required"), std::string::npos);
}

TEST(FlagSet, NumbersMustParseCompletely) {
  for (const char* text : {"0.1x", "abc", "", " 0.1", "0.1 ", "1e", "--"}) {
    FlagSet flags = make_flags();
    const Parsed p = parse(flags, {"--graph", "g", std::string("--res=") + text});
    EXPECT_FALSE(p.ok) << text;
    EXPECT_NE(p.error.find("--res"), std::string::npos) << text;
  }
  for (const char* text : {"7.5", "7x", "1e2", "", "99999999999999999999999"}) {
    FlagSet flags = make_flags();
    const Parsed p = parse(flags, {"--graph", "g", std::string("--scans=") + text});
    EXPECT_FALSE(p.ok) << text;
    EXPECT_NE(p.error.find("--scans"), std::string::npos) << text;
  }
}

TEST(FlagSet, DoublesMustBeFinite) {
  for (const char* text : {"inf", "-inf", "nan", "NaN", "1e999", "0x1p3", "infinity"}) {
    FlagSet flags = make_flags();
    const Parsed p = parse(flags, {"--graph", "g", std::string("--res=") + text});
    EXPECT_FALSE(p.ok) << text;
  }
}

TEST(FlagSet, ValuesOutsideTheDeclaredRangeAreRejected) {
  FlagSet low = make_flags();
  Parsed p = parse(low, {"--graph", "g", "--res", "0"});
  EXPECT_FALSE(p.ok);
  EXPECT_NE(p.error.find(">= 0.001"), std::string::npos) << p.error;
  FlagSet high = make_flags();
  p = parse(high, {"--graph", "g", "--scans", "1001"});
  EXPECT_FALSE(p.ok);
  EXPECT_NE(p.error.find("--scans"), std::string::npos);
}

TEST(FlagSet, NegativeNumbersAreValuesNotFlags) {
  FlagSet flags("demo", "d");
  flags.add_double("x", 0.0, "coordinate");
  flags.add_int("n", 0, "count");
  ASSERT_TRUE(parse(flags, {"--x", "-1.5", "--n", "-3"}).ok);
  EXPECT_EQ(flags.get_double("x"), -1.5);
  EXPECT_EQ(flags.get_int("n"), -3);
}

TEST(FlagSet, EnumMustBeOneOfItsChoices) {
  FlagSet flags = make_flags();
  const Parsed p = parse(flags, {"--graph", "g", "--preset", "slow"});
  EXPECT_FALSE(p.ok);
  EXPECT_NE(p.error.find("default|fast"), std::string::npos);
}

TEST(FlagSet, PositionalArgumentIsAnError) {
  FlagSet flags = make_flags();
  const Parsed p = parse(flags, {"--graph", "g", "extra"});
  EXPECT_FALSE(p.ok);
  EXPECT_NE(p.error.find("'extra'"), std::string::npos);
}

TEST(FlagSet, ErrorsAreOneLine) {
  FlagSet flags = make_flags();
  const Parsed p = parse(flags, {"--graph", "g", "--res", "x"});
  ASSERT_FALSE(p.ok);
  EXPECT_EQ(p.error.find('\n'), std::string::npos);
}

TEST(FlagSet, QuotedUserTextHasNoControlCharactersAndIsShort) {
  FlagSet flags = make_flags();
  const Parsed p = parse(flags, {"--graph", "g", "--preset", "\x1b[2J" + std::string(200, 'a')});
  ASSERT_FALSE(p.ok);
  for (char ch : p.error) {
    const unsigned char u = static_cast<unsigned char>(ch);
    EXPECT_FALSE(u < 0x20 || u == 0x7f) << int(u);
  }
  EXPECT_NE(p.error.find("'?[2Jaaa"), std::string::npos) << p.error;
  EXPECT_LT(p.error.size(), 160u);
  FlagSet again = make_flags();
  const Parsed unknown = parse(again, {"--gr\naph", "g"});
  EXPECT_EQ(unknown.error, "revisit demo: unknown flag --gr?aph (see --help)");
}

TEST(FlagSet, Utf8InValuesIsKept) {
  FlagSet flags = make_flags();
  const Parsed p = parse(flags, {"--graph", "g", "--res", "\xc3\xa9"});  // "é"
  ASSERT_FALSE(p.ok);
  EXPECT_NE(p.error.find("'\xc3\xa9'"), std::string::npos) << p.error;
}

TEST(FlagSet, HelpIsReportedEvenWithOtherFlagsMissing) {
  FlagSet flags = make_flags();
  const Parsed p = parse(flags, {"--help"});
  EXPECT_TRUE(p.ok);
  EXPECT_TRUE(p.help);
}

TEST(FlagSet, HelpListsEveryFlagWithItsDefault) {
  FlagSet flags = make_flags();
  const std::string help = flags.help_text();
  for (const char* line :
       {"--graph TEXT", "(required)", "--res NUMBER", "(default: 0.1)", "--scans INT",
        "(default: 100)", "--quiet", "(default: false)", "--preset default|fast",
        "(default: default)", "--out FILE", "--dir DIR", "(default: none)"}) {
    EXPECT_NE(help.find(line), std::string::npos) << line;
  }
}

TEST(FlagSet, CreatesOutputFolders) {
  const std::filesystem::path root =
      std::filesystem::temp_directory_path() / ("revisit_flags_" + std::to_string(::getpid()));
  std::filesystem::remove_all(root);
  FlagSet flags = make_flags();
  const std::string out = (root / "a" / "map.rvm").string();
  const std::string dir = (root / "b" / "c").string();
  ASSERT_TRUE(parse(flags, {"--graph", "g", "--out", out, "--dir", dir}).ok);
  std::string error;
  ASSERT_TRUE(flags.create_output_folders(&error)) << error;
  EXPECT_TRUE(std::filesystem::is_directory(root / "a"));
  EXPECT_FALSE(std::filesystem::exists(out));  // only the folder, not the file
  EXPECT_TRUE(std::filesystem::is_directory(dir));
  std::filesystem::remove_all(root);
}

TEST(ParseNumbers, FormatDoubleRoundTrips) {
  for (double v : {0.1, 0.05, 6.0, 1e-5, 0.1192, 123456.789}) {
    double back = 0.0;
    ASSERT_TRUE(parse_finite_double(format_double(v), &back));
    EXPECT_EQ(back, v);
  }
  EXPECT_EQ(format_double(0.1), "0.1");
  EXPECT_EQ(format_double(6.0), "6");
}

TEST(ParseNumbers, FormatFloatIsTheShortestTextOfTheFloat) {
  EXPECT_EQ(format_float(0.1f), "0.1");
  EXPECT_EQ(format_float(1.6f), "1.6");
  EXPECT_EQ(format_float(450.0f), "450");
  double back = 0.0;
  ASSERT_TRUE(parse_finite_double(format_float(0.1192f), &back));
  EXPECT_EQ(static_cast<float>(back), 0.1192f);
}

TEST(ParseNumbers, IntAcceptsSignsAndRejectsFractions) {
  std::int64_t v = 0;
  EXPECT_TRUE(parse_int("+12", &v));
  EXPECT_EQ(v, 12);
  EXPECT_TRUE(parse_int("-12", &v));
  EXPECT_EQ(v, -12);
  EXPECT_FALSE(parse_int("1.0", &v));
  EXPECT_FALSE(parse_int("+", &v));
}

}  // namespace
}  // namespace revisit::cli
