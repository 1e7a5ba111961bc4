// The ziggurat normal generator against the standard normal law: moments, the CDF at fixed
// points, and the tail beyond the base layer (the rarely taken branches).
#include "quadstep/optim/normal.h"

#include <gtest/gtest.h>

#include <cmath>
#include <random>
#include <vector>

namespace quadstep::optim {
namespace {

double normal_cdf(double x) { return 0.5 * std::erfc(-x / std::sqrt(2.0)); }

TEST(ZigguratNormal, MomentsCdfAndTailMatchTheNormalLaw) {
  std::mt19937_64 rng(42);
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
  std::mt19937_64 a(7), b(7);
  ZigguratNormal na, nb;
  for (int k = 0; k < 1000; ++k) ASSERT_EQ(na(a), nb(b));
}

}  // namespace
}  // namespace quadstep::optim
