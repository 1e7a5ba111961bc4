// Rotation helpers of core/math.h: the closed-form Z-Y-X rotation against Eigen's angle-axis
// product, and the round trip through matrix_to_rpy.
#include "quadstep/core/math.h"

#include <gtest/gtest.h>

#include <cmath>
#include <random>

namespace quadstep {
namespace {

TEST(RpyToMatrix, ClosedFormWithGivenYawMatchesTheAngleAxisProduct) {
  std::mt19937_64 rng(3);
  std::uniform_real_distribution<double> angle(-3.0, 3.0), tilt(-1.4, 1.4);
  for (int k = 0; k < 1000; ++k) {
    const Vec3 rpy(angle(rng), tilt(rng), angle(rng));
    const Mat3 a = rpy_to_matrix(rpy);
    const Mat3 b = rpy_to_matrix(rpy.x(), rpy.y(), std::cos(rpy.z()), std::sin(rpy.z()));
    ASSERT_LT((a - b).cwiseAbs().maxCoeff(), 1e-14) << rpy.transpose();
    ASSERT_LT((matrix_to_rpy(b) - rpy).cwiseAbs().maxCoeff(), 1e-9) << rpy.transpose();
  }
}

}  // namespace
}  // namespace quadstep
