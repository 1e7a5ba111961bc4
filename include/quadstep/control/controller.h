#pragma once
// The controller interface the simulation loop drives. Two rates (DESIGN.md, "Time and rates"):
// update() runs at the controller rate (250 Hz to 1 kHz) and computes the feed-forward torques
// and joint set-points from a Reference; torques() runs every physics step (1 kHz) and adds the
// joint PD (34) on the latest set-points.
#include "quadstep/core/robot_state.h"
#include "quadstep/core/types.h"
#include "quadstep/plan/reference.h"

namespace quadstep::control {

using quadstep::RobotState;

// Counters every controller reports (QP failures, fallbacks, ...).
struct ControllerStats {
  long updates = 0;
  long failures = 0;  // ticks where the controller had to fall back
};

class Controller {
 public:
  virtual ~Controller() = default;
  virtual const char* name() const = 0;
  // Controller-rate update from the state and the reference at state.t.
  virtual void update(const RobotState& state, const plan::Reference& ref) = 0;
  // Torque command at the physics rate: τ_ff + PD(q_d, q̇_d) (eq. 34), clamped to the limits.
  virtual void torques(const RobotState& state, VecJ& tau) const = 0;
  virtual const ControllerStats& stats() const = 0;
};

}  // namespace quadstep::control
