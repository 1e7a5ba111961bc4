#include "quadstep/plan/motion_plan.h"

#include <algorithm>
#include <cmath>
#include <stdexcept>

#include "quadstep/core/math.h"

namespace quadstep::plan {

int Phase::num_stance() const {
  return static_cast<int>(std::count(stance.begin(), stance.end(), true));
}

void euler_rates_to_omega(const Vec3& rpy, const Vec3& rpy_dot, const Vec3& rpy_ddot, Vec3& omega,
                          Vec3& omega_dot) {
  // R = Rz(ψ)Ry(θ)Rx(φ): ω = ψ̇ e_z + θ̇ Rz e_y + φ̇ RzRy e_x (all world frame); ω̇ adds the
  // rates of change of the two rotated axes.
  const double cy = std::cos(rpy.z()), sy = std::sin(rpy.z());
  const double cp = std::cos(rpy.y()), sp = std::sin(rpy.y());
  const double dr = rpy_dot.x(), dp = rpy_dot.y(), dy = rpy_dot.z();
  const Vec3 ez(0, 0, 1);
  const Vec3 ey(-sy, cy, 0);
  const Vec3 ex(cy * cp, sy * cp, -sp);
  const Vec3 dey(-dy * cy, -dy * sy, 0);
  const Vec3 dex(-dy * sy * cp - dp * cy * sp, dy * cy * cp - dp * sy * sp, -dp * cp);
  omega = dy * ez + dp * ey + dr * ex;
  omega_dot = rpy_ddot.z() * ez + rpy_ddot.y() * ey + rpy_ddot.x() * ex + dp * dey + dr * dex;
}

void MotionPlan::append(Phase phase) {
  if (!(phase.duration >= 0.0)) throw std::invalid_argument("MotionPlan::append: bad duration");
  if (!phases_.empty()) phase.t_start = phases_.back().t_end();
  phases_.push_back(std::move(phase));
  rebuild_contact_times();
}

void MotionPlan::clear() {
  phases_.clear();
  next_liftoff_.clear();
  last_touchdown_.clear();
}

void MotionPlan::rebuild_contact_times() {
  // Done once per edit, so sample() only looks the times up.
  const int n = num_phases();
  next_liftoff_.assign(n, {});
  last_touchdown_.assign(n, {});
  for (int f = 0; f < kNumLegs; ++f) {
    double touchdown = prior_touchdown_[f];
    for (int k = 0; k < n; ++k) {
      if (!phases_[k].stance[f]) {
        touchdown = phases_[k].t_end();
        last_touchdown_[k][f] = 0.0;
      } else {
        last_touchdown_[k][f] = touchdown;
      }
    }
    double liftoff = Reference::kInf;
    for (int k = n - 1; k >= 0; --k) {
      if (!phases_[k].stance[f]) {
        liftoff = phases_[k].t_start;
        next_liftoff_[k][f] = 0.0;
      } else {
        next_liftoff_[k][f] = liftoff;
      }
    }
  }
}

int MotionPlan::phase_at(double t) const {
  if (phases_.empty()) return -1;
  // Last phase starting at or before t; zero-length phases are skipped over this way.
  const auto it = std::upper_bound(phases_.begin(), phases_.end(), t,
                                   [](double v, const Phase& p) { return v < p.t_start; });
  return std::max(0, static_cast<int>(it - phases_.begin()) - 1);
}

void MotionPlan::sample(double t, Reference& out) const {
  out.t = t;
  if (phases_.empty()) {
    out.phase_index = -1;
    return;
  }
  const double tc = std::clamp(t, t_start(), t_end());
  const int k = phase_at(tc);
  const Phase& ph = phases_[k];
  const double s = tc - ph.t_start;
  out.phase_index = k;

  ph.com.eval(s, out.com_pos, out.com_vel, out.com_acc);

  // Attitude: Euler angles and their rates to a matrix and world-frame ω, ω̇.
  Vec3 rpy_dot, rpy_ddot;
  ph.rpy.eval(s, out.base_rpy, rpy_dot, rpy_ddot);
  out.base_rot = rpy_to_matrix(out.base_rpy);
  euler_rates_to_omega(out.base_rpy, rpy_dot, rpy_ddot, out.base_omega, out.base_omega_dot);

  for (int f = 0; f < kNumLegs; ++f) {
    out.in_contact[f] = ph.stance[f];
    if (ph.stance[f]) {
      out.foot_pos[f] = ph.foot_start[f];
      out.foot_vel[f].setZero();
      out.foot_acc[f].setZero();
      // Times are measured from the unclamped t, so they keep counting after the plan end.
      out.time_to_liftoff[f] = next_liftoff_[k][f] - t;
      out.time_since_touchdown[f] = t - last_touchdown_[k][f];
    } else {
      ph.swing[f].eval(s, out.foot_pos[f], out.foot_vel[f], out.foot_acc[f]);
      out.time_to_liftoff[f] = 0.0;
      out.time_since_touchdown[f] = 0.0;
    }
  }
}

void MotionPlan::shift_time(double dt) {
  for (Phase& p : phases_) p.t_start += dt;
  for (double& td : prior_touchdown_) td += dt;
  rebuild_contact_times();
}

void MotionPlan::trim_before(double t) {
  int drop = 0;
  while (drop + 1 < num_phases() && phases_[drop].t_end() <= t) ++drop;
  if (drop == 0) return;
  // The first kept phase inherits the touch-down history of the dropped ones.
  for (int f = 0; f < kNumLegs; ++f) {
    prior_touchdown_[f] =
        phases_[drop - 1].stance[f] ? last_touchdown_[drop - 1][f] : phases_[drop - 1].t_end();
  }
  phases_.erase(phases_.begin(), phases_.begin() + drop);
  rebuild_contact_times();
}

}  // namespace quadstep::plan
