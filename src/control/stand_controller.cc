#include "quadstep/control/stand_controller.h"

namespace quadstep::control {

JointPdGains JointPdGains::from_config(const Config& cfg, const std::string& section) {
  JointPdGains g;
  const double kp[3] = {cfg.get_positive(section + ".kp_haa"),
                        cfg.get_positive(section + ".kp_hfe"),
                        cfg.get_positive(section + ".kp_kfe")};
  const double kd[3] = {cfg.get_positive(section + ".kd_haa"),
                        cfg.get_positive(section + ".kd_hfe"),
                        cfg.get_positive(section + ".kd_kfe")};
  for (int j = 0; j < kNumJoints; ++j) {
    g.kp[j] = kp[j % 3];
    g.kd[j] = kd[j % 3];
  }
  return g;
}

void joint_pd(const VecJ& tau_ff, const VecJ& q_des, const VecJ& qd_des, const VecJ& q,
              const VecJ& qd, const JointPdGains& gains, const VecJ& limit, VecJ& tau) {
  tau = tau_ff + gains.kp.cwiseProduct(q_des - q) + gains.kd.cwiseProduct(qd_des - qd);
  tau = tau.cwiseMax(-limit).cwiseMin(limit);
}

StandController::StandController(robot::RobotModel& model, const JointPdGains& gains)
    : model_(model), gains_(gains), q_des_(model.default_posture()), tau_ff_(VecJ::Zero()) {}

void StandController::update(const RobotState& state, const plan::Reference& /*ref*/) {
  model_.update(state.q, state.v);
  // Static weight distribution: each foot carries a quarter of m g, pushing up on the robot.
  const Vec3 lambda(0.0, 0.0, model_.total_mass() * 9.81 / kNumLegs);
  tau_ff_ = model_.bias_forces().tail<kNumJoints>();
  for (Foot f : kFeet)
    tau_ff_ -= model_.foot_jacobian(f).rightCols<kNumJoints>().transpose() * lambda;
  ++stats_.updates;
}

void StandController::torques(const RobotState& state, VecJ& tau) const {
  joint_pd(tau_ff_, q_des_, VecJ::Zero(), state.q.tail<kNumJoints>(), state.v.tail<kNumJoints>(),
           gains_, model_.torque_limit(), tau);
}

}  // namespace quadstep::control
