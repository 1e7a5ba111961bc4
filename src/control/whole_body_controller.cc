#include "quadstep/control/whole_body_controller.h"

#include <Eigen/LU>
#include <algorithm>
#include <cmath>
#include <cstdio>

#include "quadstep/core/error.h"
#include "quadstep/core/math.h"

namespace quadstep::control {
namespace {

constexpr double kGravity = 9.81;
constexpr int kMaxVars = kNv + 3 * kNumLegs;             // 30
constexpr int kNumEq = 6 + 3 * kNumLegs;                 // 18 at most: base + stance (+ swing)
constexpr int kMaxIneq = 5 * kNumLegs + 2 * kNumJoints;  // 44
constexpr double kInfBound = std::numeric_limits<double>::infinity();

Vec3 get_vec3(const Config& cfg, const std::string& key) {
  const auto v = cfg.get_list(key, 3);
  return {v[0], v[1], v[2]};
}

template <typename T>
bool all_finite(const T& m) {
  return m.allFinite();
}

bool reference_finite(const plan::Reference& r) {
  bool ok = r.com_pos.allFinite() && r.com_vel.allFinite() && r.com_acc.allFinite() &&
            r.base_rot.allFinite() && r.base_omega.allFinite() && r.base_omega_dot.allFinite();
  for (Foot f : kFeet)
    ok = ok && r.foot_pos[idx(f)].allFinite() && r.foot_vel[idx(f)].allFinite() &&
         r.foot_acc[idx(f)].allFinite();
  return ok;
}

// Two unit tangents completing the surface normal n to a right-handed frame.
void tangents(const Vec3& n, Vec3& t1, Vec3& t2) {
  const Vec3 seed = std::abs(n.x()) < 0.9 ? Vec3::UnitX() : Vec3::UnitY();
  t1 = (seed - seed.dot(n) * n).normalized();
  t2 = n.cross(t1);
}

}  // namespace

void TorqueLimitTable::Curve::eval(double qj, double& lo, double& hi) const {
  // Piecewise linear, held constant outside the breakpoints.
  if (qj <= q.front()) {
    lo = tau_min.front();
    hi = tau_max.front();
    return;
  }
  for (size_t k = 1; k < q.size(); ++k) {
    if (qj <= q[k]) {
      const double s = (qj - q[k - 1]) / (q[k] - q[k - 1]);
      lo = tau_min[k - 1] + s * (tau_min[k] - tau_min[k - 1]);
      hi = tau_max[k - 1] + s * (tau_max[k] - tau_max[k - 1]);
      return;
    }
  }
  lo = tau_min.back();
  hi = tau_max.back();
}

TorqueLimitTable TorqueLimitTable::from_config(const Config& cfg, const std::string& section) {
  TorqueLimitTable t;
  const char* kinds[3] = {"haa", "hfe", "kfe"};
  for (int k = 0; k < 3; ++k) {
    const std::string key = section + "." + kinds[k];
    Curve& c = t.curve[k];
    c.q = cfg.get<std::vector<double>>(key + ".q");
    c.tau_min = cfg.get<std::vector<double>>(key + ".tau_min");
    c.tau_max = cfg.get<std::vector<double>>(key + ".tau_max");
    const int line = cfg.node(key).Mark().line + 1;
    if (c.q.empty() || c.q.size() != c.tau_min.size() || c.q.size() != c.tau_max.size())
      throw_input_error(cfg.file_of(key), line, key, "q, tau_min and tau_max need the same length");
    for (size_t i = 0; i < c.q.size(); ++i) {
      if (i > 0 && !(c.q[i] > c.q[i - 1]))
        throw_input_error(cfg.file_of(key), line, key + ".q", "must be increasing");
      if (!(c.tau_min[i] < c.tau_max[i]))
        throw_input_error(cfg.file_of(key), line, key, "tau_min must be below tau_max");
    }
  }
  return t;
}

WbcParams WbcParams::from_config(const Config& cfg, const std::string& s) {
  WbcParams p;
  p.kp_com = get_vec3(cfg, s + ".virtual_model.kp_com");
  p.kd_com = get_vec3(cfg, s + ".virtual_model.kd_com");
  p.kp_base = get_vec3(cfg, s + ".virtual_model.kp_base");
  p.kd_base = get_vec3(cfg, s + ".virtual_model.kd_base");
  p.kp_swing = get_vec3(cfg, s + ".swing.kp");
  p.kd_swing = get_vec3(cfg, s + ".swing.kd");
  p.swing_as_constraint = cfg.get<bool>(s + ".swing.as_constraint");
  p.w_swing = cfg.get_positive(s + ".weights.swing");
  p.w_com = get_vec3(cfg, s + ".weights.com");
  p.w_base = get_vec3(cfg, s + ".weights.base");
  p.w_qdd = cfg.get_positive(s + ".weights.regularization_qdd");
  p.w_force = cfg.get_positive(s + ".weights.regularization_force");
  p.friction = cfg.get_in(s + ".friction.mu", 0.01, 5.0);
  p.friction_from_terrain = cfg.get<bool>(s + ".friction.from_terrain");
  p.inner_pyramid = cfg.get<bool>(s + ".friction.inner_pyramid");
  p.use_terrain_normal = cfg.get<bool>(s + ".friction.terrain_normal");
  p.lambda_min = cfg.get<double>(s + ".friction.lambda_min");
  p.lambda_max = cfg.get_positive(s + ".friction.lambda_max");
  p.ramp_time = cfg.get_positive(s + ".contact_ramp.time");
  p.lambda_ramp_floor = cfg.get<double>(s + ".contact_ramp.lambda_floor");
  p.limit_horizon_ticks = cfg.get_positive(s + ".joint_limits.horizon_ticks");
  p.pd = JointPdGains::from_config(cfg, s + ".pd");
  p.torque_limits = TorqueLimitTable::from_config(cfg, s + ".torque_limits");
  if (p.lambda_min < 0 || p.lambda_min >= p.lambda_max)
    throw_input_error(cfg.file_of(s), 0, s + ".friction.lambda_min", "must be in [0, lambda_max)");
  return p;
}

WholeBodyController::WholeBodyController(robot::RobotModel& model,
                                         const terrain::TerrainModel& terrain,
                                         const WbcParams& params, double control_dt)
    : model_(model),
      terrain_(terrain),
      params_(params),
      dt_(control_dt),
      qp_(kMaxVars, kNumEq, kMaxIneq),
      H_(kMaxVars, kMaxVars),
      A_(kNumEq, kMaxVars),
      C_(kMaxIneq, kMaxVars),
      g_(kMaxVars),
      b_(kNumEq),
      lo_(kMaxIneq),
      hi_(kMaxIneq) {
  q_des_ = model.default_posture();
}

void WholeBodyController::update(const RobotState& state, const plan::Reference& ref) {
  ++stats_.updates;
  t_update_ = state.t;
  const bool finite = state.q.allFinite() && state.v.allFinite() && reference_finite(ref);
  if (finite) model_.update(state.q, state.v);
  if (!finite || !build_and_solve(state, ref)) {
    ++stats_.failures;
    if (stats_.failures <= 5 || stats_.failures % 100 == 0)
      std::fprintf(stderr, "wbc: t=%.3f %s; fallback to the last contact forces (%ld so far)\n",
                   state.t, finite ? optim::to_string(last_status_) : "NaN in state or reference",
                   stats_.failures);
    if (finite) {
      fallback(ref);
    } else {
      last_status_ = optim::QpStatus::kInvalidInput;
      // Nothing trustworthy to compute from: keep the previous τ_ff and set-points (the PD still
      // acts on the measured joints in torques()).
    }
    return;
  }
  desired_joints(state, ref);
}

bool WholeBodyController::build_and_solve(const RobotState& state, const plan::Reference& ref) {
  const WbcParams& p = params_;
  const double m = model_.total_mass();
  const Mat3& R = model_.base_rotation();
  const MatV& M = model_.mass_matrix();
  const VecV& h = model_.bias_forces();

  // Stance set and the column of each stance foot's force in u.
  FootArray<int> col{-1, -1, -1, -1};
  int c = 0;
  for (Foot f : kFeet)
    if (ref.in_contact[idx(f)]) col[idx(f)] = kNv + 3 * c++;
  if (c == 0) {
    last_status_ = optim::QpStatus::kInvalidInput;  // a flight phase is not supported
    return false;
  }
  if (ref.in_contact != stance_) qp_.reset_warm_start();
  stance_ = ref.in_contact;
  const int n = kNv + 3 * c;

  // Virtual model (16): reference CoM and base angular accelerations.
  const Vec3& x = model_.com_position();
  const Vec3& xd = model_.com_velocity();
  const Vec3 omega = R * state.v.segment<3>(3);
  const Vec3 acc_ref = ref.com_acc + p.kp_com.cwiseProduct(ref.com_pos - x) +
                       p.kd_com.cwiseProduct(ref.com_vel - xd);
  const Vec3 e_rot = rotation_vector(ref.base_rot * R.transpose());
  const Vec3 omegadot_ref = ref.base_omega_dot + p.kp_base.cwiseProduct(e_rot) +
                            p.kd_base.cwiseProduct(ref.base_omega - omega);

  // Cost (21)-(22): linear momentum through the forces, m(ẍ_c + g) = Σλ (19), and the base
  // angular acceleration R·v̇[3:6]; plus the regularization W.
  auto H = H_.topLeftCorner(n, n);
  auto g = g_.head(n);
  H.setZero();
  g.setZero();
  const Mat3 Qc = p.w_com.asDiagonal();
  const Vec3 g0_lin = acc_ref + Vec3(0, 0, kGravity);
  for (Foot fi : kFeet) {
    if (col[idx(fi)] < 0) continue;
    for (Foot fj : kFeet)
      if (col[idx(fj)] >= 0) H.block<3, 3>(col[idx(fi)], col[idx(fj)]) += Qc / (m * m);
    g.segment<3>(col[idx(fi)]) -= Qc * g0_lin / m;
  }
  // The base's reference angular acceleration in MuJoCo's coordinates (body frame).
  const Vec3 alpha_ref = R.transpose() * omegadot_ref;
  const Mat3 Qb = R.transpose() * p.w_base.asDiagonal() * R;
  H.block<3, 3>(3, 3) += Qb;
  g.segment<3>(3) -= R.transpose() * (p.w_base.cwiseProduct(omegadot_ref));
  H.diagonal().head<kNv>().array() += p.w_qdd;
  H.diagonal().tail(3 * c).array() += p.w_force;

  // Equalities: floating-base dynamics (23), stance (24), and swing (25)-(26) when the swing
  // task is a constraint (the paper). As a cost (ours), on the leg's joints only with the base
  // at its reference acceleration a_b* (the virtual model's): w_s‖J_j q̈_j + J_b a_b* + J̇q̇ −
  // ẍ_sw‖². With the leg's three joints free the foot tracks as before; with a joint at its
  // end-stop (32) the QP accepts a swing error, and no trunk acceleration can buy it back
  // (measured on the stairs: with the hard rows a front HFE at 1.22 rad made the QP push the
  // trunk up 4 cm with 1650 N of stance force, and the hind feet lifted off).
  const int n_eq = p.swing_as_constraint ? kNumEq : 6 + 3 * c;
  auto A = A_.topLeftCorner(n_eq, n);
  A.setZero();
  A.leftCols<kNv>().topRows<6>() = M.topRows<6>();
  b_.head<6>() = -h.head<6>();
  int row = 6;
  for (Foot f : kFeet) {
    const int i = idx(f);
    const Mat3V& J = model_.foot_jacobian(f);
    if (col[i] >= 0) {
      A.block<3, kNv>(row, 0) = J;
      A.block<6, 3>(0, col[i]) = -J.leftCols<6>().transpose();
      b_.segment<3>(row) = -model_.foot_dJdq(f);
      row += 3;
      continue;
    }
    const Vec3 acc_sw = ref.foot_acc[i] +
                        p.kp_swing.cwiseProduct(ref.foot_pos[i] - model_.foot_position(f)) +
                        p.kd_swing.cwiseProduct(ref.foot_vel[i] - model_.foot_velocity(f));
    if (p.swing_as_constraint) {
      A.block<3, kNv>(row, 0) = J;
      b_.segment<3>(row) = acc_sw - model_.foot_dJdq(f);
      row += 3;
    } else {
      const auto Jj = J.rightCols<kNumJoints>();
      const Vec3 target =
          acc_sw - model_.foot_dJdq(f) - J.leftCols<3>() * acc_ref - J.middleCols<3>(3) * alpha_ref;
      H.block<kNumJoints, kNumJoints>(6, 6).noalias() += p.w_swing * Jj.transpose() * Jj;
      g.segment<kNumJoints>(6).noalias() -= p.w_swing * Jj.transpose() * target;
    }
  }

  // Inequalities: friction pyramids (27)-(28), torque limits (29)-(30), joint limits (31)-(32).
  const int n_ineq = 5 * c + 2 * kNumJoints;
  auto C = C_.topLeftCorner(n_ineq, n);
  C.setZero();
  row = 0;
  for (Foot f : kFeet) {
    const int i = idx(f);
    if (col[i] < 0) continue;
    const Vec3 pos = model_.foot_position(f);
    // μ at the foot: the terrain's where it knows it (TerrainModel::friction), else the
    // configured one; the inner pyramid's μ/√2 per tangent.
    double mu_foot = p.friction;
    if (p.friction_from_terrain) {
      const double mt = terrain_.friction(pos.x(), pos.y());
      if (std::isfinite(mt) && mt > 0.0) mu_foot = mt;
    }
    const double mu = p.inner_pyramid ? mu_foot / std::sqrt(2.0) : mu_foot;
    Vec3 nrm = p.use_terrain_normal ? terrain_.normal(pos.x(), pos.y()) : Vec3::UnitZ();
    if (!nrm.allFinite() || nrm.norm() < 0.5) nrm = Vec3::UnitZ();
    nrm.normalize();
    Vec3 t1, t2;
    tangents(nrm, t1, t2);
    // Load ramp before lift-off and after touch-down.
    const double s = std::clamp(
        std::min(ref.time_to_liftoff[i], ref.time_since_touchdown[i]) / p.ramp_time, 0.0, 1.0);
    const double lmax = p.lambda_ramp_floor + s * (p.lambda_max - p.lambda_ramp_floor);
    const double lmin = std::min(p.lambda_min, lmax);
    const int k = col[i];
    C.block<1, 3>(row + 0, k) = (t1 - mu * nrm).transpose();
    lo_[row + 0] = -kInfBound;
    hi_[row + 0] = 0.0;
    C.block<1, 3>(row + 1, k) = (t2 - mu * nrm).transpose();
    lo_[row + 1] = -kInfBound;
    hi_[row + 1] = 0.0;
    C.block<1, 3>(row + 2, k) = (t2 + mu * nrm).transpose();
    lo_[row + 2] = 0.0;
    hi_[row + 2] = kInfBound;
    C.block<1, 3>(row + 3, k) = (t1 + mu * nrm).transpose();
    lo_[row + 3] = 0.0;
    hi_[row + 3] = kInfBound;
    C.block<1, 3>(row + 4, k) = nrm.transpose();
    lo_[row + 4] = lmin;
    hi_[row + 4] = lmax;
    row += 5;
  }
  // τ = M_j v̇ + h_j − J_jᵀλ within [τ_min(q), τ_max(q)].
  C.block(row, 0, kNumJoints, kNv) = M.bottomRows<kNumJoints>();
  for (Foot f : kFeet)
    if (col[idx(f)] >= 0)
      C.block<kNumJoints, 3>(row, col[idx(f)]) =
          -model_.foot_jacobian(f).rightCols<kNumJoints>().transpose();
  for (int j = 0; j < kNumJoints; ++j) {
    double tmin, tmax;
    p.torque_limits.curve[j % 3].eval(state.q[7 + j], tmin, tmax);
    const double lim = model_.torque_limit()[j];
    lo_[row + j] = std::max(tmin, -lim) - h[6 + j];
    hi_[row + j] = std::min(tmax, lim) - h[6 + j];
  }
  row += kNumJoints;
  // Joint accelerations that stop at the end-stops within Δt (32), and keep |q̇| ≤ q̇_max.
  const double T = p.limit_horizon_ticks * dt_;
  for (int j = 0; j < kNumJoints; ++j) {
    const double q = state.q[7 + j], qd = state.v[6 + j];
    double amax = 2.0 * (model_.joint_max()[j] - q - T * qd) / (T * T);
    double amin = 2.0 * (model_.joint_min()[j] - q - T * qd) / (T * T);
    amax = std::min(amax, (model_.velocity_limit()[j] - qd) / dt_);
    amin = std::max(amin, (-model_.velocity_limit()[j] - qd) / dt_);
    if (amin > amax) amin = amax = 0.5 * (amin + amax);  // outside its limits: brake, don't fail
    C(row + j, 6 + j) = 1.0;
    lo_[row + j] = amin;
    hi_[row + j] = amax;
  }

  n_vars_ = n;
  n_eq_ = n_eq;
  n_ineq_ = n_ineq;
  last_status_ = qp_.solve(H, g, A, b_.head(n_eq), C, lo_.head(n_ineq), hi_.head(n_ineq));
  if (last_status_ != optim::QpStatus::kOptimal) return false;
  const auto u = qp_.x();
  if (!u.allFinite()) {
    last_status_ = optim::QpStatus::kInvalidInput;
    return false;
  }

  // Torques (33): τ_ff = [M_bjᵀ M_j] v̇* + h_j − J_jᵀ λ*.
  qdd_ = u.head<kNv>();
  tau_ff_ = M.bottomRows<kNumJoints>() * qdd_ + h.tail<kNumJoints>();
  for (Foot f : kFeet) {
    const int i = idx(f);
    if (col[i] < 0) {
      lambda_[i].setZero();
      continue;
    }
    lambda_[i] = u.segment<3>(col[i]);
    tau_ff_ -= model_.foot_jacobian(f).rightCols<kNumJoints>().transpose() * lambda_[i];
  }
  return true;
}

void WholeBodyController::fallback(const plan::Reference& ref) {
  // Quasi-static torques from the last good forces of the feet still in stance; if none of them
  // carried load, share the weight among the planned stance feet.
  int c = 0;
  double carried = 0.0;
  for (Foot f : kFeet)
    if (ref.in_contact[idx(f)]) {
      ++c;
      carried += lambda_[idx(f)].z();
    }
  tau_ff_ = model_.bias_forces().tail<kNumJoints>();
  for (Foot f : kFeet) {
    const int i = idx(f);
    if (!ref.in_contact[i] || c == 0) {
      lambda_[i].setZero();
      continue;
    }
    if (carried < 1.0) lambda_[i] = Vec3(0, 0, model_.total_mass() * kGravity / c);
    tau_ff_ -= model_.foot_jacobian(f).rightCols<kNumJoints>().transpose() * lambda_[i];
  }
  qp_.reset_warm_start();
}

void WholeBodyController::desired_joints(const RobotState& state, const plan::Reference& ref) {
  // Joint set-points consistent with the body task (footnote 12): the reference feet seen from
  // the reference base pose. Stance feet stay where they are, so the PD never drags them.
  const Vec3 base_offset = model_.com_position() - model_.base_position();
  const Vec3 base_des = ref.com_pos - base_offset;
  const Mat3& Rd = ref.base_rot;
  const Vec3 omega_body = Rd.transpose() * ref.base_omega;
  for (Foot f : kFeet) {
    const int i = idx(f);
    const bool stance = ref.in_contact[i];
    const Vec3 p_w = stance ? model_.foot_position(f) : ref.foot_pos[i];
    const Vec3 v_w = stance ? Vec3::Zero() : ref.foot_vel[i];
    const Vec3 local = Rd.transpose() * (p_w - base_des);
    const Vec3 v_local = Rd.transpose() * (v_w - ref.com_vel) - omega_body.cross(local);
    Vec3 q_leg = state.q.segment<3>(7 + 3 * i);
    model_.leg_ik(f, local, q_leg);  // on failure q_leg is the closest solution
    const Mat3 J = model_.leg_jacobian(f, q_leg);
    const Eigen::PartialPivLU<Mat3> lu(J);
    Vec3 qd_leg = lu.solve(v_local);
    if (!qd_leg.allFinite()) qd_leg.setZero();
    q_des_.segment<3>(3 * i) = q_leg;
    qd_des_.segment<3>(3 * i) = qd_leg;
  }
}

void WholeBodyController::torques(const RobotState& state, VecJ& tau) const {
  // PD (34) on set-points advanced along q̇_d between controller updates.
  const VecJ q_d = q_des_ + qd_des_ * (state.t - t_update_);
  joint_pd(tau_ff_, q_d, qd_des_, state.q.tail<kNumJoints>(), state.v.tail<kNumJoints>(),
           params_.pd, model_.torque_limit(), tau);
}

}  // namespace quadstep::control
