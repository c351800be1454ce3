#include <gtest/gtest.h>

#include <string>

#include "core/common/rng.hpp"
#include "ports/linux/sim/world_parser.hpp"

namespace revisit::sim {
namespace {

// The single error a one-line-bad file must produce, as "file:line: message".
std::string only_error(const std::string& text) {
  const WorldParseResult r = parse_world(text, "t.world");
  EXPECT_FALSE(r.ok);
  EXPECT_EQ(r.errors.size(), 1u) << text;
  return r.errors.empty() ? std::string() : r.errors[0].text();
}

TEST(WorldParser, GoodFileGivesEveryStatement) {
  const std::string text =
      "# a comment line\n"
      "world demo   # trailing comment\n"
      "\n"
      "home 1 2 1.5\r\n"
      "box floor -5 -5 -0.2 5 5 0\n"
      "\tbox crate 1 1 0 2 2 1 dynamic p=0.25\n"
      "box door 3 3 0 3.1 4 2.1 dynamic\n"
      "region room-a -5 -5 0 0 0 2.5\n";
  const WorldParseResult r = parse_world(text, "demo.world");
  ASSERT_TRUE(r.ok) << (r.errors.empty() ? "" : r.errors[0].text());
  const World& w = r.world;
  EXPECT_EQ(w.name, "demo");
  EXPECT_EQ(w.home, Eigen::Vector3d(1, 2, 1.5));
  ASSERT_EQ(w.boxes.size(), 3u);
  EXPECT_EQ(w.boxes[0].name, "floor");
  EXPECT_FALSE(w.boxes[0].dynamic);
  EXPECT_EQ(w.boxes[0].min, Eigen::Vector3d(-5, -5, -0.2));
  EXPECT_EQ(w.boxes[0].max, Eigen::Vector3d(5, 5, 0));
  EXPECT_TRUE(w.boxes[1].dynamic);
  EXPECT_DOUBLE_EQ(w.boxes[1].presence, 0.25);
  EXPECT_EQ(w.boxes[1].line, 6);
  EXPECT_TRUE(w.boxes[2].dynamic);
  EXPECT_DOUBLE_EQ(w.boxes[2].presence, 0.5);  // default presence
  ASSERT_EQ(w.regions.size(), 1u);
  EXPECT_EQ(w.regions[0].name, "room-a");
  EXPECT_EQ(w.present, std::vector<std::uint8_t>(3, 1));
  EXPECT_EQ(w.dynamic_count(), 2u);
}

TEST(WorldParser, DefaultsWithoutWorldOrHomeLines) {
  const WorldParseResult r = parse_world("box b 1 1 1 2 2 2\n", "plain.world");
  ASSERT_TRUE(r.ok);
  EXPECT_EQ(r.world.name, "plain.world");
  EXPECT_EQ(r.world.home, Eigen::Vector3d(0, 0, 1));
}

TEST(WorldParser, EmptyInputIsAnEmptyWorld) {
  EXPECT_TRUE(parse_world("", "e.world").ok);
  EXPECT_TRUE(parse_world("\n\n# only comments\n", "e.world").ok);
}

TEST(WorldParser, UnknownKeyword) {
  EXPECT_EQ(only_error("\n\nsphere s 0 0 0 1\n"),
            "t.world:3: unknown keyword 'sphere' (expected world, home, box or region)");
}

TEST(WorldParser, WrongFieldCounts) {
  EXPECT_EQ(only_error("box b 0 0 0 1 1\n"),
            "t.world:1: expected: box NAME XMIN YMIN ZMIN XMAX YMAX ZMAX [dynamic [p=P]]");
  EXPECT_EQ(only_error("region r 0 0 2 1 1 3 1\n"),
            "t.world:1: expected: region NAME XMIN YMIN ZMIN XMAX YMAX ZMAX");
  EXPECT_EQ(only_error("home 0 0\n"), "t.world:1: expected: home X Y Z");
  EXPECT_EQ(only_error("world\n"), "t.world:1: expected: world NAME");
}

TEST(WorldParser, BadNumbers) {
  EXPECT_EQ(only_error("box b 0 0 zero 1 1 1\n"), "t.world:1: bad number for zmin: 'zero'");
  EXPECT_EQ(only_error("box b 0 0 1.2.3 1 1 4\n"), "t.world:1: bad number for zmin: '1.2.3'");
  EXPECT_EQ(only_error("box b 0x1 0 0 1 1 1\n"), "t.world:1: bad number for xmin: '0x1'");
  EXPECT_EQ(only_error("home 1 2 3m\n"), "t.world:1: bad number for z: '3m'");
}

TEST(WorldParser, NonFiniteNumbers) {
  EXPECT_EQ(only_error("box b 0 0 0 1e999 1 1\n"),
            "t.world:1: non-finite number for xmax: '1e999'");
  EXPECT_EQ(only_error("box b nan 0 0 1 1 1\n"), "t.world:1: bad number for xmin: 'nan'");
  EXPECT_EQ(only_error("home inf 0 0\n"), "t.world:1: bad number for x: 'inf'");
}

TEST(WorldParser, CoordinatesOutOfRange) {
  EXPECT_EQ(only_error("box b 0 0 0 20000 1 1\n"),
            "t.world:1: xmax out of range (|v| <= 10000): '20000'");
}

TEST(WorldParser, DegenerateAndReversedExtents) {
  EXPECT_EQ(only_error("box flat 0 0 0 1 1 0\n"),
            "t.world:1: degenerate extent: zmin must be below zmax");
  EXPECT_EQ(only_error("region r 2 0 0 1 1 1\n"),
            "t.world:1: degenerate extent: xmin must be below xmax");
}

TEST(WorldParser, BadDynamicTags) {
  EXPECT_EQ(only_error("box b 0 0 2 1 1 3 moving\n"),
            "t.world:1: unexpected 'moving' after box extent (only 'dynamic [p=P]')");
  EXPECT_EQ(only_error("box b 0 0 2 1 1 3 dynamic q=1\n"),
            "t.world:1: unexpected 'q=1' after 'dynamic' (expected p=P)");
  EXPECT_EQ(only_error("box b 0 0 2 1 1 3 dynamic p=1.5\n"),
            "t.world:1: presence probability p must be in [0, 1]");
  EXPECT_EQ(only_error("box b 0 0 2 1 1 3 dynamic p=x\n"), "t.world:1: bad number for p: 'x'");
  EXPECT_EQ(only_error("box b 0 0 2 1 1 3 dynamic p=0.5 extra\n"),
            "t.world:1: unexpected 'extra' at end of box line");
}

TEST(WorldParser, BadNames) {
  EXPECT_EQ(only_error("box b/c 0 0 2 1 1 3\n"),
            "t.world:1: bad name 'b/c' (use 1-64 of A-Z a-z 0-9 _ . -)");
  EXPECT_EQ(only_error("world a,b\n"), "t.world:1: bad name 'a,b' (use 1-64 of A-Z a-z 0-9 _ . -)");
}

TEST(WorldParser, DuplicateNamesAndStatements) {
  EXPECT_EQ(only_error("box b 0 0 2 1 1 3\nbox b 2 2 2 3 3 3\n"),
            "t.world:2: duplicate box name 'b'");
  EXPECT_EQ(only_error("region r 0 0 2 1 1 3\nregion r 0 0 2 1 1 3\n"),
            "t.world:2: duplicate region name 'r'");
  EXPECT_EQ(only_error("home 0 0 1\nhome 0 0 2\n"),
            "t.world:2: second 'home' line (first on line 1)");
  EXPECT_EQ(only_error("world a\nworld b\n"), "t.world:2: second 'world' line");
}

TEST(WorldParser, HomeInsideABox) {
  EXPECT_EQ(only_error("box b 0 0 2 1 1 3\nhome 0.5 0.5 2.5\n"),
            "t.world:2: home is inside box 'b' (line 1)");
}

TEST(WorldParser, NulByte) {
  EXPECT_EQ(only_error(std::string("box b 0 0 2 1 1 3\0\n", 19)), "t.world:1: NUL byte in line");
}

TEST(WorldParser, EveryBadLineIsReportedAndNoWorldIsReturned) {
  const WorldParseResult r = parse_world(
      "box good 0 0 2 1 1 3\n"
      "box bad1 0 0 0 0 1 1\n"
      "frobnicate\n"
      "box good2 2 2 2 3 3 3\n"
      "home x 0 0\n",
      "m.world");
  EXPECT_FALSE(r.ok);
  ASSERT_EQ(r.errors.size(), 3u);
  EXPECT_EQ(r.errors[0].line, 2);
  EXPECT_EQ(r.errors[1].line, 3);
  EXPECT_EQ(r.errors[2].line, 5);
  EXPECT_TRUE(r.world.boxes.empty());
}

TEST(WorldParser, NonPrintableBytesAreShownAsQuestionMarks) {
  EXPECT_EQ(only_error("\x01\xff\n"),
            "t.world:1: unknown keyword '?"
            "?' (expected world, home, box or region)");
}

TEST(WorldParser, ArbitraryBytesNeverCrash) {
  Rng rng(7);
  const std::string alphabet = "box region home world dynamic p=0.5 -1.25e3 \n\t#\r\0x";
  for (int i = 0; i < 3000; ++i) {
    std::string text;
    const std::uint32_t length = rng.below(200);
    for (std::uint32_t j = 0; j < length; ++j) {
      text += (rng.below(4) == 0)
                  ? static_cast<char>(rng.below(256))
                  : alphabet[rng.below(static_cast<std::uint32_t>(alphabet.size()))];
    }
    const WorldParseResult r = parse_world(text, "f.world");
    EXPECT_EQ(r.ok, r.errors.empty());
    for (const WorldError& e : r.errors) EXPECT_GE(e.line, 1);
  }
}

}  // namespace
}  // namespace revisit::sim
