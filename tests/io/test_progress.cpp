#include <gtest/gtest.h>

#include <algorithm>
#include <cstdio>
#include <string>

#include "ports/linux/cli/progress.hpp"

namespace revisit::cli {
namespace {

std::string read_all(std::FILE* f) {
  std::rewind(f);
  std::string text;
  char buffer[256];
  std::size_t got = 0;
  while ((got = std::fread(buffer, 1, sizeof(buffer), f)) > 0) text.append(buffer, got);
  return text;
}

TEST(Progress, PlainModeWritesWholeLinesWithoutCarriageReturns) {
  std::FILE* f = std::tmpfile();
  ASSERT_NE(f, nullptr);
  {
    Progress progress("insert", 10, "scans", /*terminal=*/false, /*plain_interval_s=*/1e9, f);
    for (int i = 1; i <= 10; ++i) progress.update(static_cast<std::uint64_t>(i));
  }
  const std::string text = read_all(f);
  std::fclose(f);
  EXPECT_EQ(text.find('\r'), std::string::npos);
  // First update and the final state; the long interval suppresses the rest.
  EXPECT_NE(text.find("insert: 10%  1/10 scans"), std::string::npos) << text;
  EXPECT_NE(text.find("insert: 100%  10/10 scans"), std::string::npos) << text;
  EXPECT_EQ(std::count(text.begin(), text.end(), '\n'), 2) << text;
}

TEST(Progress, PlainModeDoesNotRepeatTheLastLineAtFinish) {
  std::FILE* f = std::tmpfile();
  ASSERT_NE(f, nullptr);
  {
    Progress progress("explore", 3, "sessions", /*terminal=*/false, /*plain_interval_s=*/0.0, f);
    for (int i = 1; i <= 3; ++i) progress.update(static_cast<std::uint64_t>(i));
    progress.finish();
  }
  const std::string text = read_all(f);
  std::fclose(f);
  EXPECT_EQ(text.find("explore: 100%  3/3"), text.rfind("explore: 100%  3/3")) << text;
  EXPECT_EQ(std::count(text.begin(), text.end(), '\n'), 3) << text;
}

TEST(Progress, TerminalModeRedrawsOneLineAndEndsWithNewline) {
  std::FILE* f = std::tmpfile();
  ASSERT_NE(f, nullptr);
  {
    Progress progress("insert", 4, "scans", /*terminal=*/true, 5.0, f);
    progress.update(2);
    progress.finish();
  }
  const std::string text = read_all(f);
  std::fclose(f);
  EXPECT_EQ(text.front(), '\r');
  EXPECT_NE(text.find("[###############...............]  50%"), std::string::npos) << text;
  EXPECT_NE(text.rfind("2/4 scans"), text.find("2/4 scans"))
      << text;  // finish redraws the last count
  EXPECT_EQ(text.back(), '\n');
  EXPECT_EQ(std::count(text.begin(), text.end(), '\n'), 1);
}

}  // namespace
}  // namespace revisit::cli
