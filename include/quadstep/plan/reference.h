#pragma once
// Reference: what the whole-body controller tracks at one instant, sampled from a MotionPlan.
// Plain data, fixed size, so sampling it every control tick allocates nothing.
#include <limits>

#include "quadstep/core/types.h"

namespace quadstep::plan {

struct Reference {
  // Time of the sample (the plan's time base, normally simulated time).
  double t = 0.0;
  // Index of the phase the sample came from (-1 for an empty plan).
  int phase_index = -1;

  // Desired CoM motion, world frame.
  Vec3 com_pos = Vec3::Zero();
  Vec3 com_vel = Vec3::Zero();
  Vec3 com_acc = Vec3::Zero();

  // Desired base attitude: Z-Y-X Euler angles (roll, pitch, yaw), the same as a matrix, and the
  // angular velocity and acceleration in the world frame.
  Vec3 base_rpy = Vec3::Zero();
  Mat3 base_rot = Mat3::Identity();
  Vec3 base_omega = Vec3::Zero();
  Vec3 base_omega_dot = Vec3::Zero();

  // Desired foot motion, world frame. Stance feet hold their foothold (zero velocity).
  FootArray<Vec3> foot_pos{Vec3::Zero(), Vec3::Zero(), Vec3::Zero(), Vec3::Zero()};
  FootArray<Vec3> foot_vel{Vec3::Zero(), Vec3::Zero(), Vec3::Zero(), Vec3::Zero()};
  FootArray<Vec3> foot_acc{Vec3::Zero(), Vec3::Zero(), Vec3::Zero(), Vec3::Zero()};

  // Planned stance.
  FootArray<bool> in_contact{true, true, true, true};
  // Contact-change timing, so the controller can ramp a leg's maximum normal force down before
  // lift-off and up after touch-down (no torque jumps at contact changes).
  //  - time_to_liftoff: for a stance foot, time until it lifts off; +inf if it does not lift
  //    off within the plan. 0 for a swing foot.
  //  - time_since_touchdown: for a stance foot, time since it last touched down; +inf if it has
  //    been in stance since before the plan (and no touch-down history was given). 0 for a
  //    swing foot.
  FootArray<double> time_to_liftoff{kInf, kInf, kInf, kInf};
  FootArray<double> time_since_touchdown{kInf, kInf, kInf, kInf};

  static constexpr double kInf = std::numeric_limits<double>::infinity();
};

}  // namespace quadstep::plan
