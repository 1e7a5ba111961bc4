#pragma once
// StandController: a PLACEHOLDER until the whole-body controller is used everywhere. Joint PD
// around the default posture plus gravity compensation, where the compensation is the static
// distribution of the robot's weight over the four feet mapped through the leg Jacobians
// (τ = h_j − Σ J_jᵀ λ_i, λ_i = m g / 4 upward). It knows nothing of friction cones or limits
// except the torque clamp.
#include "quadstep/control/controller.h"
#include "quadstep/core/config.h"
#include "quadstep/robot/robot_model.h"

namespace quadstep::control {

struct JointPdGains {
  VecJ kp = VecJ::Zero();
  VecJ kd = VecJ::Zero();
  // From config/<section>.yaml: <section>.kp_haa, kp_hfe, kp_kfe, kd_haa, kd_hfe, kd_kfe.
  static JointPdGains from_config(const Config& cfg, const std::string& section);
};

class StandController final : public Controller {
 public:
  StandController(robot::RobotModel& model, const JointPdGains& gains);
  const char* name() const override { return "stand (joint PD + gravity compensation)"; }
  void update(const RobotState& state, const plan::Reference& ref) override;
  void torques(const RobotState& state, VecJ& tau) const override;
  const ControllerStats& stats() const override { return stats_; }

 private:
  robot::RobotModel& model_;
  JointPdGains gains_;
  VecJ q_des_, tau_ff_;
  ControllerStats stats_;
};

// τ_ff + kp (q_d − q) + kd (q̇_d − q̇), clamped to ±limit. Shared by every controller.
void joint_pd(const VecJ& tau_ff, const VecJ& q_des, const VecJ& qd_des, const VecJ& q,
              const VecJ& qd, const JointPdGains& gains, const VecJ& limit, VecJ& tau);

}  // namespace quadstep::control
