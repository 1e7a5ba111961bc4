// The random bit generator's bits and uniforms, and the ziggurat normal generator against the
// standard normal law: moments, the CDF at fixed points, and the tail beyond the base layer (the
// rarely taken branches).
#include "quadstep/optim/random.h"

#include <gtest/gtest.h>

#include <cmath>
#include <array>
#include <cstdint>
#include <vector>

namespace quadstep::optim {
namespace {

double normal_cdf(double x) { return 0.5 * std::erfc(-x / std::sqrt(2.0)); }

// The generator's 64 bits: each bit set half the time, the top 53 bits' uniform mean and variance
// (1/2, 1/12), and consecutive draws uncorrelated; seeds give different streams.
TEST(Xoshiro256PlusPlus, BitsAndUniformsBehave) {
  Xoshiro256PlusPlus rng(42);
  const int n = 1'000'000;
  std::array<long, 64> ones{};
  double m = 0, v = 0, lag = 0, prev = 0.5;
  for (int k = 0; k < n; ++k) {
    const std::uint64_t b = rng();
    for (int i = 0; i < 64; ++i) ones[i] += (b >> i) & 1;
    const double u = static_cast<double>(b >> 11) * 0x1.0p-53;
    m += u;
    v += (u - 0.5) * (u - 0.5);
    lag += (u - 0.5) * (prev - 0.5);
    prev = u;
  }
  // Binomial standard error of a bit frequency at n = 1e6: 5e-4; 5 of them allowed.
  for (int i = 0; i < 64; ++i) EXPECT_NEAR(ones[i] / static_cast<double>(n), 0.5, 2.5e-3) << i;
  EXPECT_NEAR(m / n, 0.5, 1.5e-3);
  EXPECT_NEAR(v / n, 1.0 / 12.0, 1e-3);
  EXPECT_NEAR(lag / n, 0.0, 1e-3);
  Xoshiro256PlusPlus a(1), b(2), c(1);
  const std::uint64_t a0 = a(), b0 = b(), c0 = c();
  EXPECT_NE(a0, b0);
  EXPECT_EQ(a0, c0);
}

TEST(ZigguratNormal, MomentsCdfAndTailMatchTheNormalLaw) {
  Xoshiro256PlusPlus rng(42);
  ZigguratNormal normal;
  const int n = 2'000'000;
  double m1 = 0, m2 = 0, m3 = 0, m4 = 0;
  const std::vector<double> points = {-3.0, -2.0, -1.0, -0.5, 0.0, 0.3, 1.0, 1.7, 2.5, 3.0};
  std::vector<long> below(points.size(), 0);
  long tail = 0;
  for (int k = 0; k < n; ++k) {
    const double z = normal(rng);
    ASSERT_TRUE(std::isfinite(z));
    m1 += z;
    m2 += z * z;
    m3 += z * z * z;
    m4 += z * z * z * z;
    for (size_t j = 0; j < points.size(); ++j) below[j] += z < points[j];
    tail += std::abs(z) > ZigguratNormal::kTailStart;
  }
  m1 /= n, m2 /= n, m3 /= n, m4 /= n;
  // Standard errors at n = 2e6: mean 7e-4, variance 1e-3, skewness 1.7e-3, kurtosis 7e-3
  // (about 5 of them allowed).
  EXPECT_NEAR(m1, 0.0, 4e-3);
  EXPECT_NEAR(m2, 1.0, 5e-3);
  EXPECT_NEAR(m3, 0.0, 1e-2);
  EXPECT_NEAR(m4, 3.0, 4e-2);
  // Empirical CDF within 5 binomial standard errors (≤ 3.5e-4) of Φ.
  for (size_t j = 0; j < points.size(); ++j) {
    const double p = normal_cdf(points[j]);
    const double se = std::sqrt(p * (1 - p) / n);
    EXPECT_NEAR(static_cast<double>(below[j]) / n, p, 5 * se + 1e-6) << "at " << points[j];
  }
  // The tail branch: P(|z| > R) = 2(1 − Φ(R)) ≈ 5.8e-4, about 1150 of 2e6.
  const double p_tail = 2.0 * (1.0 - normal_cdf(ZigguratNormal::kTailStart));
  EXPECT_NEAR(static_cast<double>(tail) / n, p_tail, 5 * std::sqrt(p_tail / n));
}

TEST(ZigguratNormal, SameSeedSameStream) {
  Xoshiro256PlusPlus a(7), b(7);
  ZigguratNormal na, nb;
  for (int k = 0; k < 1000; ++k) ASSERT_EQ(na(a), nb(b));
}

}  // namespace
}  // namespace quadstep::optim
