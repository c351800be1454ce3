#include <gtest/gtest.h>

#include <cstring>

#include "core/common/crc32.hpp"

namespace {

TEST(Crc32, MatchesTheStandardCheckValue) {
  const char* s = "123456789";
  EXPECT_EQ(revisit::crc32(s, std::strlen(s)), 0xCBF43926u);
}

TEST(Crc32, ChainingEqualsOneCall) {
  const char* s = "revisit long-term exploration";
  const std::size_t n = std::strlen(s);
  const std::uint32_t whole = revisit::crc32(s, n);
  const std::uint32_t part = revisit::crc32(s + 7, n - 7, revisit::crc32(s, 7));
  EXPECT_EQ(whole, part);
}

TEST(Crc32, EmptyInputIsZero) { EXPECT_EQ(revisit::crc32(nullptr, 0), 0u); }

}  // namespace
