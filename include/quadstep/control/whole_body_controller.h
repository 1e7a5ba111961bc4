#pragma once
// WholeBodyController: the trunk controller of Sec. V. Every update() it builds and solves
//
//   u* = argmin ‖G u − g0‖²_Q + ‖u‖²_W                         (20)-(22)
//        s.t.  floating-base dynamics        A_p u = b_p          (23)
//              stance feet do not accelerate A_st u = b_st        (24)
//              swing feet follow attractors  A_sw u = b_sw        (25)-(26)
//              friction pyramids, λ_min ≤ n·λ ≤ λ_max            (27)-(28)
//              joint torque limits τ_min(q) ≤ τ ≤ τ_max(q)        (29)-(30)
//              joint position/velocity limits as q̈ bounds       (31)-(32)
//
// over u = [v̇ (18), λ (3 per stance foot)], with the reference accelerations of the virtual
// model (16); then τ_ff from (33), and at 1 kHz τ = τ_ff + PD(q_d, q̇_d) (34), where q_d, q̇_d
// come from the inverse kinematics of the reference feet about the reference base pose.
//
// Coordinates are MuJoCo's (robot_model.h): v̇[3:6] is the base angular acceleration in the base
// frame, so the angular tracking row is R·v̇[3:6] (ω̇_world = R ω̇_body).
//
// Contact changes: the λ_max of a stance leg ramps down to λ_ramp_floor over `ramp_time` before
// its lift-off and up after its touch-down, so its load (and the torques) change smoothly.
//
// QP failure (infeasible, iteration limit, NaN in the state or the reference): the tick falls
// back to τ_ff = h_j − J_jᵀ λ_last (the last good contact forces of the feet still in stance,
// or the weight shared among them), with the joint PD still on, is counted in stats().failures
// and logged (the first few and then every 100th).
#include <string>

#include "quadstep/control/controller.h"
#include "quadstep/control/stand_controller.h"
#include "quadstep/core/config.h"
#include "quadstep/optim/qp_solver.h"
#include "quadstep/robot/robot_model.h"
#include "quadstep/terrain/terrain_model.h"

namespace quadstep::control {

// Joint-dependent torque bounds τ_min(q), τ_max(q) (Sec. V-C): per joint kind (HAA, HFE, KFE),
// piecewise linear in q over a table of breakpoints.
struct TorqueLimitTable {
  struct Curve {
    std::vector<double> q, tau_min, tau_max;
    void eval(double qj, double& lo, double& hi) const;
  };
  std::array<Curve, 3> curve;  // HAA, HFE, KFE
  static TorqueLimitTable from_config(const Config& cfg, const std::string& section);
};

struct WbcParams {
  // Virtual model (16), diagonal gains.
  Vec3 kp_com, kd_com, kp_base, kd_base;
  // Swing attractor (25)-(26) on the reference foot trajectory.
  Vec3 kp_swing, kd_swing;
  // Swing task: equality rows (25)-(26) as the paper, or a cost of weight w_swing (ours).
  bool swing_as_constraint = false;
  double w_swing = 1e-3;
  // Tracking weights Q (21) and regularization W (20).
  Vec3 w_com, w_base;
  double w_qdd = 1e-4, w_force = 1e-5;
  // Friction pyramid (27)-(28).
  double friction = 0.7;
  bool friction_from_terrain = true;  // μ at each foot from TerrainModel::friction
  bool inner_pyramid = true;       // shrink μ by 1/√2 so the pyramid lies inside the true cone
  bool use_terrain_normal = true;  // false: cones about world z (for comparison)
  double lambda_min = 5.0, lambda_max = 1500.0;
  double ramp_time = 0.1, lambda_ramp_floor = 10.0;
  // Joint kinematic limits (31)-(32): horizon Δt = horizon_ticks · dt_control.
  double limit_horizon_ticks = 10.0;
  // Joint PD (34).
  JointPdGains pd;
  TorqueLimitTable torque_limits;

  static WbcParams from_config(const Config& cfg, const std::string& section = "wbc");
};

class WholeBodyController final : public Controller {
 public:
  // `terrain` supplies the contact normals; `control_dt` is the update period (s).
  WholeBodyController(robot::RobotModel& model, const terrain::TerrainModel& terrain,
                      const WbcParams& params, double control_dt);
  const char* name() const override { return "wbc"; }
  void update(const RobotState& state, const plan::Reference& ref) override;
  void torques(const RobotState& state, VecJ& tau) const override;
  const ControllerStats& stats() const override { return stats_; }

  // Introspection for tests and plots (last update).
  const VecJ& feedforward_torque() const { return tau_ff_; }
  const FootArray<Vec3>& contact_forces() const { return lambda_; }  // 0 for swing feet
  const VecV& joint_accelerations() const { return qdd_; }
  optim::QpStatus last_status() const { return last_status_; }
  const VecJ& desired_joint_positions() const { return q_des_; }
  const WbcParams& params() const { return params_; }
  // The QP of the last update, as handed to the solver (benchmarks compare solvers on it).
  auto qp_hessian() const { return H_.topLeftCorner(n_vars_, n_vars_); }
  auto qp_gradient() const { return g_.head(n_vars_); }
  auto qp_eq_matrix() const { return A_.topLeftCorner(n_eq_, n_vars_); }
  auto qp_eq_vector() const { return b_.head(n_eq_); }
  auto qp_ineq_matrix() const { return C_.topLeftCorner(n_ineq_, n_vars_); }
  auto qp_ineq_lower() const { return lo_.head(n_ineq_); }
  auto qp_ineq_upper() const { return hi_.head(n_ineq_); }
  WbcParams& mutable_params() { return params_; }

 private:
  bool build_and_solve(const RobotState& state, const plan::Reference& ref);
  void fallback(const plan::Reference& ref);
  void desired_joints(const RobotState& state, const plan::Reference& ref);

  robot::RobotModel& model_;
  const terrain::TerrainModel& terrain_;
  WbcParams params_;
  double dt_;
  optim::QpSolver qp_;

  // QP workspace, sized for 4 stance feet (n = 30, 18 equalities, 44 inequalities).
  MatX H_, A_, C_;
  VecX g_, b_, lo_, hi_;
  int n_vars_ = 0, n_eq_ = 0, n_ineq_ = 0;

  // Outputs.
  VecJ tau_ff_ = VecJ::Zero();
  VecJ q_des_ = VecJ::Zero(), qd_des_ = VecJ::Zero();
  double t_update_ = 0.0;
  VecV qdd_ = VecV::Zero();
  FootArray<Vec3> lambda_{Vec3::Zero(), Vec3::Zero(), Vec3::Zero(), Vec3::Zero()};
  FootArray<bool> stance_{true, true, true, true};
  optim::QpStatus last_status_ = optim::QpStatus::kOptimal;
  ControllerStats stats_;
};

}  // namespace quadstep::control
