#include <gtest/gtest.h>

#include <cmath>

#include "ports/linux/sim/gaussian.hpp"

namespace revisit::sim {
namespace {

TEST(Gaussian, MeanSigmaAndOneSigmaShare) {
  Rng rng(11);
  constexpr int kN = 200000;
  double sum = 0, sum2 = 0;
  int within = 0;
  for (int i = 0; i < kN; ++i) {
    const double x = gaussian(rng, 0.05);
    sum += x;
    sum2 += x * x;
    within += std::fabs(x) < 0.05 ? 1 : 0;
  }
  const double mean = sum / kN;
  const double sigma = std::sqrt(sum2 / kN - mean * mean);
  EXPECT_NEAR(mean, 0.0, 5 * 0.05 / std::sqrt(kN));
  EXPECT_NEAR(sigma, 0.05, 0.05 * 0.01);
  EXPECT_NEAR(within / double(kN), 0.682689, 0.005);
}

TEST(Gaussian, SameSeedSameSequence) {
  Rng a(5), b(5);
  for (int i = 0; i < 100; ++i) EXPECT_EQ(standard_normal(a), standard_normal(b));
}

TEST(Gaussian, ZeroSigmaDrawsNothing) {
  Rng rng(5);
  const std::uint64_t before = rng.state();
  EXPECT_EQ(gaussian(rng, 0.0), 0.0);
  EXPECT_EQ(rng.state(), before);
}

}  // namespace
}  // namespace revisit::sim
