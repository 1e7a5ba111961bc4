#include "quadstep/eval/joint_work.h"

#include <algorithm>
#include <cmath>

namespace quadstep::eval {

JointWork::JointWork(const mjModel* m) {
  for (int a = 0; a < m->nu; ++a) {
    if (m->actuator_trntype[a] != mjTRN_JOINT) continue;
    const int j = m->actuator_trnid[2 * a];
    if (m->jnt_type[j] != mjJNT_HINGE && m->jnt_type[j] != mjJNT_SLIDE) continue;
    actuator_.push_back(a);
    dof_.push_back(m->jnt_dofadr[j]);
    gear_.push_back(m->actuator_gear[6 * a]);
  }
}

void JointWork::add(const double* tau, const double* qdot, int n, double dt) {
  for (int j = 0; j < n; ++j) accumulate(tau[j] * qdot[j], dt);
}

void JointWork::observe(const mjData* d, double dt) {
  // The joint torque of a joint actuator is gear × actuator force (MuJoCo's transmission).
  for (std::size_t k = 0; k < dof_.size(); ++k)
    accumulate(gear_[k] * d->actuator_force[actuator_[k]] * d->qvel[dof_[k]], dt);
}

void JointWork::accumulate(double power, double dt) {
  absolute_ += std::abs(power) * dt;
  positive_ += std::max(power, 0.0) * dt;
  net_ += power * dt;
}

double JointWork::cost_of_transport(double work, double mass, double gravity, double distance) {
  if (!(mass > 0.0) || !(gravity > 0.0) || !(distance > 0.0)) return 0.0;
  return work / (mass * gravity * distance);
}

double robot_mass(const mjModel* m, const char* root_body) {
  int b = mj_name2id(m, mjOBJ_BODY, root_body);
  if (b < 0) b = m->nbody > 1 ? 1 : 0;
  return m->body_subtreemass[b];
}

}  // namespace quadstep::eval
