#pragma once
// RobotModel: the controller's model of HyQ, over its own mjModel/mjData (separate from the
// simulation's, so a controller can be handed a model with errors, e.g. a wrong trunk mass).
// Constant model, preallocated workspace: update() allocates nothing.
//
// Coordinates are MuJoCo's: q = [p_base (world), quat_base (w,x,y,z), q_j (12)],
// v = [v_base (world), ω_base (base frame), q̇_j (12)]. Joints are ordered LF, RF, LH, RH and
// HAA, HFE, KFE inside a leg, so joint 3*leg + k belongs to foot `leg`.
#include <mujoco/mujoco.h>

#include <string>

#include "quadstep/core/types.h"

namespace quadstep::robot {

class RobotModel {
 public:
  // Loads an MJCF file (models/hyq/hyq.xml by default). Throws InputError naming the file on a
  // load error. `trunk_mass_scale` multiplies the trunk mass (model-error experiments).
  explicit RobotModel(const std::string& mjcf_path, double trunk_mass_scale = 1.0);
  ~RobotModel();
  RobotModel(const RobotModel&) = delete;
  RobotModel& operator=(const RobotModel&) = delete;

  // Recomputes every quantity below at (q, v). No allocation.
  void update(const VecQ& q, const VecV& v);

  // ---- kinematics (world frame), valid after update() ----
  const Vec3& foot_position(Foot f) const { return foot_pos_[idx(f)]; }
  const Vec3& foot_velocity(Foot f) const { return foot_vel_[idx(f)]; }
  // Orientation (world ← body) of the body that carries the foot (the lower leg): how the round
  // foot has turned, for its rolling (estimation::StateEstimator).
  const Mat3& foot_body_rotation(Foot f) const { return foot_rot_[idx(f)]; }
  // d(foot_position)/dt = J v, with v in MuJoCo's coordinates above.
  const Mat3V& foot_jacobian(Foot f) const { return foot_jac_[idx(f)]; }
  // J̇ v: the foot acceleration when v̇ = 0.
  const Vec3& foot_dJdq(Foot f) const { return foot_dJdq_[idx(f)]; }
  const Vec3& com_position() const { return com_pos_; }
  const Vec3& com_velocity() const { return com_vel_; }
  const Mat3V& com_jacobian() const { return com_jac_; }
  const Vec3& base_position() const { return base_pos_; }
  const Mat3& base_rotation() const { return base_rot_; }
  // Rotational inertia of the whole robot about its CoM, world frame (I_rc of eq. 18).
  const Mat3& centroidal_inertia() const { return centroidal_inertia_; }

  // ---- dynamics, valid after update() ----
  const MatV& mass_matrix() const { return M_; }  // M(q), eq. (15)
  const VecV& bias_forces() const { return h_; }  // h(q, v): Coriolis, centrifugal, gravity

  // ---- constants ----
  double total_mass() const { return total_mass_; }
  const VecJ& joint_min() const { return q_min_; }
  const VecJ& joint_max() const { return q_max_; }
  const VecJ& velocity_limit() const { return qd_max_; }
  const VecJ& torque_limit() const { return tau_max_; }
  const VecJ& default_posture() const { return q_default_; }
  // Base height above flat ground with the default posture and the feet on the ground.
  double default_base_height() const { return default_base_height_; }
  // Default-posture foot positions in the base frame (the stance frame of the planners).
  const Vec3& default_foot_in_base(Foot f) const { return default_foot_base_[idx(f)]; }
  double foot_radius() const { return foot_radius_; }

  // Leg inverse kinematics: joint angles (HAA, HFE, KFE) that put foot f at `foot_in_base`
  // (base frame). Returns false if out of reach or off the joint ranges (q_leg then holds the
  // closest solution found). Starts from `q_leg` as the initial guess.
  bool leg_ik(Foot f, const Vec3& foot_in_base, Vec3& q_leg) const;
  // Foot position in the base frame for leg joint angles (FK of one leg).
  Vec3 leg_fk(Foot f, const Vec3& q_leg) const;
  // Hip (the HFE axis) position in the base frame for leg joint angles (depends on HAA only).
  Vec3 hip_in_base(Foot f, const Vec3& q_leg) const;
  // Knee (the KFE axis) position in the base frame for leg joint angles: leg_fk without the shin.
  Vec3 knee_in_base(Foot f, const Vec3& q_leg) const;
  // 3x3 Jacobian of leg_fk with respect to the leg's joints.
  Mat3 leg_jacobian(Foot f, const Vec3& q_leg) const;

  const mjModel* mj_model() const { return m_; }

 private:
  mjModel* m_ = nullptr;
  mjData* d_ = nullptr;
  mjData* d_leg_ = nullptr;  // scratch for leg_fk / leg_ik (mutable through const methods)
  // ids and constants
  FootArray<int> foot_site_{};
  FootArray<int> foot_body_{};
  int trunk_body_ = -1;
  double total_mass_ = 0;
  double foot_radius_ = 0;
  double default_base_height_ = 0;
  VecJ q_min_, q_max_, qd_max_, tau_max_, q_default_;
  FootArray<Vec3> default_foot_base_;
  // state-dependent quantities
  FootArray<Vec3> foot_pos_, foot_vel_, foot_dJdq_;
  FootArray<Mat3> foot_rot_;
  FootArray<Mat3V> foot_jac_;
  Vec3 com_pos_, com_vel_, base_pos_;
  Mat3 base_rot_, centroidal_inertia_;
  Mat3V com_jac_;
  MatV M_;
  VecV h_;
  // scratch buffers (row-major MuJoCo output)
  Eigen::Matrix<double, 3, kNv, Eigen::RowMajor> jac_rm_;
  // Leg geometry of the analytic leg FK/IK, read from the model and checked against MuJoCo's FK
  // at load: HAA origin in the base frame, side (+1 left, -1 right), knee direction (sign of
  // the KFE range), hip / thigh / shin lengths.
  FootArray<Vec3> haa_origin_;
  FootArray<double> side_sign_{}, knee_sign_{};
  double l_hip_ = 0, l_thigh_ = 0, l_shin_ = 0;
  // HyQ's joint velocity limit (fact sheet), used when the MJCF has no
  // <numeric name="joint_velocity_limit"> (MuJoCo itself has no velocity limit).
  static constexpr double kDefaultVelocityLimit = 12.0;  // rad/s
};

}  // namespace quadstep::robot
