#include "quadstep/estimation/state_estimator.h"

#include <cmath>

namespace quadstep::estimation {

ContactEstimatorParams ContactEstimatorParams::from_config(const Config& cfg) {
  ContactEstimatorParams p;
  p.on_force = cfg.get_in("estimation.contact.on_force", 0.0, 1e5);
  p.off_force = cfg.get_in("estimation.contact.off_force", 0.0, p.on_force);
  p.debounce_samples =
      static_cast<int>(cfg.get_int_in("estimation.contact.debounce_samples", 1, 1000));
  p.slip_speed = cfg.get_in("estimation.contact.slip_speed", 0.001, 100.0);
  p.slip_samples = static_cast<int>(cfg.get_int_in("estimation.contact.slip_samples", 1, 1000));
  return p;
}

StateEstimatorParams StateEstimatorParams::from_config(const Config& cfg) {
  StateEstimatorParams p;
  p.ekf = LegEkfParams::from_config(cfg);
  p.contact = ContactEstimatorParams::from_config(cfg);
  p.encoder_stuck_samples =
      static_cast<int>(cfg.get_int_in("estimation.faults.encoder_stuck_samples", 2, 100000));
  p.encoder_noise = cfg.get_in("estimation.sensors.encoders.angle_noise", 0.0, 1.0);
  return p;
}

StateEstimator::StateEstimator(const StateEstimatorParams& params, robot::RobotModel& model)
    : p_(params), model_(model), ekf_(params.ekf) {}

void StateEstimator::reset(const RobotState& s, const FootArray<bool>& contact) {
  state_ = s;
  contact_ = contact;
  contact_run_ = {0, 0, 0, 0};
  slipping_ = {false, false, false, false};
  slip_run_ = {0, 0, 0, 0};
  q_good_ = s.q.tail<kNumJoints>();
  qd_good_ = s.v.tail<kNumJoints>();
  q_last_raw_ = q_good_;
  same_count_.setZero();
  leg_bad_ = {false, false, false, false};
  counters_ = EstimatorCounters{};
  model_.update(s.q, s.v);
  FootArray<Vec3> feet;
  for (Foot f : kFeet) {
    feet[idx(f)] = model_.foot_position(f);
    shin_at_touchdown_[idx(f)] = model_.foot_body_rotation(f);
  }
  const Quat att(s.q[3], s.q[4], s.q[5], s.q[6]);
  ekf_.reset(s.q.head<3>(), s.v.head<3>(), att, feet);
}

const RobotState& StateEstimator::step(const SensorSample& in, double dt) {
  // Encoders: a sample that is not finite, off the joint's range (beyond a margin: the joints
  // reach their limits) or that has not changed for encoder_stuck_samples is rejected; the last
  // good value stands in, and its leg's kinematics are not used this sample.
  leg_bad_ = {false, false, false, false};
  const VecJ& qmin = model_.joint_min();
  const VecJ& qmax = model_.joint_max();
  for (int j = 0; j < kNumJoints; ++j) {
    const double q = in.q[j];
    same_count_[j] = (q == q_last_raw_[j]) ? same_count_[j] + 1 : 0;
    q_last_raw_[j] = q;
    const bool ok = std::isfinite(q) && std::isfinite(in.qd[j]) && std::isfinite(in.tau[j]) &&
                    q > qmin[j] - 0.2 && q < qmax[j] + 0.2 &&
                    same_count_[j] + 1 < p_.encoder_stuck_samples;
    if (ok) {
      q_good_[j] = q;
      qd_good_[j] = in.qd[j];
    } else {
      ++counters_.encoder_rejected;
      leg_bad_[j / 3] = true;
    }
  }

  // Prediction over the step by its IMU sample (with the contacts of the step).
  if (!ekf_.predict(in.accel, in.gyro, dt, contact_)) ++counters_.imu_rejected;

  // The estimate, to evaluate the legs' kinematics and bias forces at.
  const Quat& att = ekf_.attitude();
  q_model_.head<3>() = ekf_.position();
  q_model_[3] = att.w();
  q_model_[4] = att.x();
  q_model_[5] = att.y();
  q_model_[6] = att.z();
  q_model_.tail<kNumJoints>() = q_good_;
  v_model_.head<3>() = ekf_.velocity();
  v_model_.segment<3>(3) = ekf_.angular_rate();
  v_model_.tail<kNumJoints>() = qd_good_;
  model_.update(q_model_, v_model_);
  const Mat3 R = att.toRotationMatrix();

  // Contact: the leg's ground force from its torques (τ = h − Jᵀ f for the leg's rows, leg
  // accelerations neglected), vertical in the world, with hysteresis and a debounce.
  const VecV& h = model_.bias_forces();
  for (int i = 0; i < kNumLegs; ++i) {
    const Foot f = kFeet[i];
    const Vec3 ql = q_good_.segment<3>(3 * i);
    const Mat3 J = model_.leg_jacobian(f, ql);  // base frame, d(foot)/d(q_leg)
    const Vec3 tau_leg = in.tau.segment<3>(3 * i);
    const Vec3 h_leg = h.segment<3>(6 + 3 * i);
    // Jᵀ f_base = h_leg − τ_leg: the force the ground exerts on the foot, base frame.
    const Vec3 f_base = J.transpose().fullPivLu().solve(h_leg - tau_leg);
    const double fz = (R * f_base).z();
    leg_force_z_[i] = std::isfinite(fz) ? fz : 0.0;
    const bool want = contact_[i] ? !(leg_force_z_[i] < p_.contact.off_force)
                                  : leg_force_z_[i] > p_.contact.on_force;
    if (want != contact_[i]) {
      if (++contact_run_[i] >= p_.contact.debounce_samples) {
        contact_[i] = want;
        contact_run_[i] = 0;
        ++counters_.contact_changes;
        if (want) shin_at_touchdown_[i] = model_.foot_body_rotation(f);
      }
    } else {
      contact_run_[i] = 0;
    }
    // The foot centre, less how far rolling has carried it since touch-down (world, then base).
    foot_in_base_[i] = model_.leg_fk(f, ql);
    if (contact_[i]) {
      const Eigen::AngleAxisd turn(model_.foot_body_rotation(f) *
                                   shin_at_touchdown_[i].transpose());
      const Vec3 dphi = turn.angle() * turn.axis();
      const Vec3 rolled = dphi.cross(Vec3(0.0, 0.0, model_.foot_radius()));
      foot_in_base_[i] -= R.transpose() * rolled;
    }
    const double s2 = p_.encoder_noise * p_.encoder_noise;
    foot_cov_[i] = s2 * J * J.transpose();

    // Slip: the stance foot's velocity, v + R (ω × s + J q̇), against what a holding foot does.
    const Vec3 v_foot = ekf_.velocity() + R * (ekf_.angular_rate().cross(foot_in_base_[i]) +
                                               J * qd_good_.segment<3>(3 * i));
    const bool fast = contact_[i] && v_foot.norm() > p_.contact.slip_speed;
    if (!contact_[i]) {
      slipping_[i] = false;
      slip_run_[i] = 0;
    } else if (fast != slipping_[i]) {
      if (++slip_run_[i] >= p_.contact.slip_samples) {
        slipping_[i] = fast;
        slip_run_[i] = 0;
        if (fast) ++counters_.slips;
      }
    } else {
      slip_run_[i] = 0;
    }
  }

  // The kinematic update of the stance feet whose encoders are good.
  FootArray<bool> use = contact_;
  // (A foot left out and used again is placed anew by the filter: after a slip, where it stopped.)
  for (int i = 0; i < kNumLegs; ++i) use[i] = use[i] && !leg_bad_[i] && !slipping_[i];
  last_update_ = ekf_.update(foot_in_base_, foot_cov_, use);
  for (int i = 0; i < kNumLegs; ++i)
    if (last_update_.rejected[i]) ++counters_.kinematics_rejected;

  state_.t = in.t;
  publish();
  return state_;
}

// The estimate every stage reads, from the filter and the good joint samples.
void StateEstimator::publish() {
  const Quat& a = ekf_.attitude();
  state_.q.head<3>() = ekf_.position();
  state_.q[3] = a.w();
  state_.q[4] = a.x();
  state_.q[5] = a.y();
  state_.q[6] = a.z();
  state_.q.tail<kNumJoints>() = q_good_;
  state_.v.head<3>() = ekf_.velocity();
  state_.v.segment<3>(3) = ekf_.angular_rate();
  state_.v.tail<kNumJoints>() = qd_good_;
}

double StateEstimator::correct_height(double dz, double variance) {
  const double before = ekf_.position().z();
  ekf_.update_height(dz, variance);
  ++counters_.scan_corrections;
  publish();
  return ekf_.position().z() - before;
}

}  // namespace quadstep::estimation
