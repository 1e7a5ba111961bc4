#pragma once
// JointWork: the mechanical work of the joint actuators, integrated at the physics rate, and the
// mechanical cost of transport (MCoT) made from it (issue 24, the paper's Table II):
//   MCoT = ∫ Σⱼ |τⱼ q̇ⱼ| dt / (m g d),   positive-work variant ∫ Σⱼ max(τⱼ q̇ⱼ, 0) dt / (m g d),
// m the robot's mass, g gravity, d the CoM's horizontal travel.
//
// From MuJoCo it reads, after each step, the actuator force applied during the step
// (mjData::actuator_force, computed in mj_step2 from the clamped ctrl) and the joint velocity at
// the step's end (mjData::qvel). With MuJoCo's semi-implicit Euler (q⁺ = q + h q̇⁺) that product
// times h is τ (q⁺ − q): the work of the applied torque over the step's displacement, exactly.
// Sized once from the model; add() and observe() allocate nothing.
#include <mujoco/mujoco.h>

#include <vector>

namespace quadstep::eval {

class JointWork {
 public:
  // Without a model: fed by add() only (tests, recomputation from a log).
  JointWork() = default;
  // Every actuator acting on a hinge or slide joint, with the velocity slot of its joint.
  explicit JointWork(const mjModel* model);

  // One interval of length dt with n joints at torques tau and velocities qdot (held over it).
  void add(const double* tau, const double* qdot, int n, double dt);
  // One physics step of `data` (of the model given at construction), of length `dt`.
  void observe(const mjData* data, double dt);

  double absolute() const { return absolute_; }  // ∫ Σ |τ q̇| dt, J
  double positive() const { return positive_; }  // ∫ Σ max(τ q̇, 0) dt, J
  double net() const { return net_; }            // ∫ Σ τ q̇ dt, J
  int joints() const { return static_cast<int>(dof_.size()); }

  // work / (m g d); 0 when the travel, the mass or gravity is not positive (no transport).
  static double cost_of_transport(double work, double mass, double gravity, double distance);

 private:
  std::vector<int> actuator_, dof_;  // actuator id and its joint's velocity address
  std::vector<double> gear_;         // joint torque per unit actuator force (gear[0])
  double absolute_ = 0.0, positive_ = 0.0, net_ = 0.0;
  void accumulate(double power, double dt);
};

// The robot's mass: the subtree of `root_body` (by name; the first body under the world when not
// found), as MuJoCo compiled it (mjModel::body_subtreemass).
double robot_mass(const mjModel* model, const char* root_body = "trunk");

}  // namespace quadstep::eval
