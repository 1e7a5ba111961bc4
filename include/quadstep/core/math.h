#pragma once
// Small rotation helpers used by the planners and the controller.
#include <algorithm>
#include <cmath>

#include "quadstep/core/types.h"

namespace quadstep {

inline Mat3 skew(const Vec3& v) {
  Mat3 s;
  s << 0, -v.z(), v.y(), v.z(), 0, -v.x(), -v.y(), v.x(), 0;
  return s;
}

// Rotation vector of R (the e(·) of eq. 16): axis * angle, angle in [0, π].
inline Vec3 rotation_vector(const Mat3& R) {
  const Eigen::AngleAxisd aa(R);
  return aa.axis() * aa.angle();
}

// Z-Y-X (yaw, pitch, roll) Euler angles <-> rotation matrix; returned as (roll, pitch, yaw).
inline Mat3 rpy_to_matrix(const Vec3& rpy) {
  return (Eigen::AngleAxisd(rpy.z(), Vec3::UnitZ()) * Eigen::AngleAxisd(rpy.y(), Vec3::UnitY()) *
          Eigen::AngleAxisd(rpy.x(), Vec3::UnitX()))
      .toRotationMatrix();
}
// The same rotation in closed form, with the yaw given by its cosine and sine (a caller that
// holds the yaw fixed, as the coupled planner's cost over a cycle, computes them once).
inline Mat3 rpy_to_matrix(double roll, double pitch, double cos_yaw, double sin_yaw) {
  const double sr = std::sin(roll), cr = std::cos(roll);
  const double sp = std::sin(pitch), cp = std::cos(pitch);
  const double cy = cos_yaw, sy = sin_yaw;
  Mat3 R;
  R << cy * cp, cy * sp * sr - sy * cr, cy * sp * cr + sy * sr,  //
      sy * cp, sy * sp * sr + cy * cr, sy * sp * cr - cy * sr,   //
      -sp, cp * sr, cp * cr;
  return R;
}
inline Vec3 matrix_to_rpy(const Mat3& R) {
  const double pitch = std::asin(std::clamp(-R(2, 0), -1.0, 1.0));
  const double roll = std::atan2(R(2, 1), R(2, 2));
  const double yaw = std::atan2(R(1, 0), R(0, 0));
  return {roll, pitch, yaw};
}
// An angle in (-π, π].
inline double wrap_angle(double a) { return std::remainder(a, 2.0 * M_PI); }

}  // namespace quadstep
