#pragma once
// The estimated robot state every stage reads: MuJoCo coordinates (robot/robot_model.h),
// q = [p_base (world), quat_base (w,x,y,z), q_j (12)], v = [v_base (world), ω_base (base), q̇_j].
#include "quadstep/core/types.h"

namespace quadstep {

struct RobotState {
  double t = 0.0;
  VecQ q = VecQ::Zero();
  VecV v = VecV::Zero();
};

}  // namespace quadstep
