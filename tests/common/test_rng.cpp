#include <gtest/gtest.h>

#include "core/common/rng.hpp"

namespace {

TEST(Rng, SameSeedGivesSameSequence) {
  revisit::Rng a(42), b(42);
  for (int i = 0; i < 1000; ++i) ASSERT_EQ(a.next_u64(), b.next_u64());
}

TEST(Rng, KnownFirstValueOfSplitmix64) {
  revisit::Rng r(0);
  EXPECT_EQ(r.next_u64(), 0xE220A8397B1DCDAFULL);
}

TEST(Rng, Uniform01StaysInHalfOpenUnitInterval) {
  revisit::Rng r(7);
  double sum = 0.0;
  for (int i = 0; i < 100000; ++i) {
    const float u = r.uniform01();
    ASSERT_GE(u, 0.0f);
    ASSERT_LT(u, 1.0f);
    sum += static_cast<double>(u);
  }
  EXPECT_NEAR(sum / 100000.0, 0.5, 0.01);
}

TEST(Rng, BelowStaysBelowBound) {
  revisit::Rng r(9);
  int hits[5] = {0, 0, 0, 0, 0};
  for (int i = 0; i < 50000; ++i) {
    const std::uint32_t k = r.below(5);
    ASSERT_LT(k, 5u);
    ++hits[k];
  }
  for (int h : hits) EXPECT_NEAR(h, 10000, 500);
}

}  // namespace
