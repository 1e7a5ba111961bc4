#include "quadstep/estimation/leg_ekf.h"

#include <cmath>
#include <string>

#include "quadstep/core/math.h"

namespace quadstep::estimation {
namespace {

// Offsets of the error-state blocks.
constexpr int kR = 0, kV = 3, kPhi = 6, kFeet = 9, kBa = 21, kBg = 24;
constexpr int foot_block(int i) { return kFeet + 3 * i; }

// exp([w]×) as a unit quaternion (w a rotation vector).
Quat exp_quat(const Vec3& w) {
  const double a = w.norm();
  if (a < 1e-12) return Quat(1.0, 0.5 * w.x(), 0.5 * w.y(), 0.5 * w.z()).normalized();
  const Vec3 axis = w / a;
  return Quat(Eigen::AngleAxisd(a, axis));
}

}  // namespace

LegEkfParams LegEkfParams::from_config(const Config& cfg) {
  LegEkfParams p;
  const std::string k = "estimation.ekf.";
  p.accel_noise = cfg.get_positive(k + "accel_noise");
  p.gyro_noise = cfg.get_positive(k + "gyro_noise");
  p.accel_bias_walk = cfg.get_positive(k + "accel_bias_walk");
  p.gyro_bias_walk = cfg.get_positive(k + "gyro_bias_walk");
  p.foot_noise_stance = cfg.get_positive(k + "foot_noise_stance");
  p.foot_noise_swing = cfg.get_positive(k + "foot_noise_swing");
  p.kinematics_noise = cfg.get_positive(k + "kinematics_noise");
  p.chi2_gate = cfg.get<double>(k + "chi2_gate");
  p.init_position = cfg.get_positive(k + "init_position");
  p.init_velocity = cfg.get_positive(k + "init_velocity");
  p.init_tilt = cfg.get_positive(k + "init_tilt");
  p.init_yaw = cfg.get_positive(k + "init_yaw");
  p.init_foot = cfg.get_positive(k + "init_foot");
  p.init_accel_bias = cfg.get_positive(k + "init_accel_bias");
  p.init_gyro_bias = cfg.get_positive(k + "init_gyro_bias");
  p.max_accel = cfg.get_positive(k + "max_accel");
  p.max_gyro = cfg.get_positive(k + "max_gyro");
  return p;
}

LegEkf::LegEkf(const LegEkfParams& params) : params_(params) {
  reset(Vec3::Zero(), Vec3::Zero(), Quat::Identity(),
        {Vec3::Zero(), Vec3::Zero(), Vec3::Zero(), Vec3::Zero()});
}

void LegEkf::reset(const Vec3& position, const Vec3& velocity, const Quat& attitude,
                   const FootArray<Vec3>& feet) {
  r_ = position;
  v_ = velocity;
  q_ = attitude.normalized();
  p_ = feet;
  ba_.setZero();
  bg_.setZero();
  was_contact_ = {true, true, true, true};
  have_sample_ = false;
  rejected_imu_ = 0;
  const LegEkfParams& c = params_;
  P_.setZero();
  auto set = [&](int o, double s) { P_.block<3, 3>(o, o) = s * s * Mat3::Identity(); };
  set(kR, c.init_position);
  set(kV, c.init_velocity);
  P_(kPhi, kPhi) = P_(kPhi + 1, kPhi + 1) = c.init_tilt * c.init_tilt;
  P_(kPhi + 2, kPhi + 2) = c.init_yaw * c.init_yaw;
  for (int i = 0; i < kNumLegs; ++i) set(foot_block(i), c.init_foot);
  set(kBa, c.init_accel_bias);
  set(kBg, c.init_gyro_bias);
}

// Prediction (Bloesch et al. 2012, Sec. IV-B): with f = f̃ − b_a and ω = ω̃ − b_g,
//   r ← r + v dt + ½ (R f + g) dt²,  v ← v + (R f + g) dt,  q ← q ⊗ exp(ω dt),  p_i, b unchanged;
// the error dynamics δr' = δv, δv' = −R [f]× δφ − R δb_a, δφ' = −[ω]× δφ − δb_g, discretized to
// first order: Φ = I + F dt, which differs from I only in the rows of δr, δv, δφ (the top nine),
// so P ← Φ P Φᵀ + Q touches those rows and columns alone.
bool LegEkf::predict(const Vec3& accel_in, const Vec3& gyro_in, double dt,
                     const FootArray<bool>& contact) {
  // Bad data never reaches the state: the last good sample stands in (none yet: gravity, at rest).
  const bool good = accel_in.allFinite() && gyro_in.allFinite() &&
                    accel_in.norm() <= params_.max_accel && gyro_in.norm() <= params_.max_gyro;
  if (good) {
    last_accel_ = accel_in;
    last_gyro_ = gyro_in;
    have_sample_ = true;
  } else {
    ++rejected_imu_;
    if (!have_sample_) {
      last_accel_ = q_.conjugate() * Vec3(0.0, 0.0, params_.gravity) + ba_;
      last_gyro_ = bg_;
    }
  }
  const Vec3& accel = last_accel_;
  const Vec3& gyro = last_gyro_;
  const Vec3 f = accel - ba_;
  omega_ = gyro - bg_;
  const Mat3 R = q_.toRotationMatrix();
  const Vec3 a = R * f + Vec3(0.0, 0.0, -params_.gravity);
  r_ += v_ * dt + 0.5 * a * dt * dt;
  v_ += a * dt;
  q_ = (q_ * exp_quat(omega_ * dt)).normalized();

  // Φ's top nine rows.
  phi_top_.setZero();
  phi_top_.block<9, 9>(0, 0).setIdentity();
  phi_top_.block<3, 3>(kR, kV) = dt * Mat3::Identity();
  phi_top_.block<3, 3>(kV, kPhi) = -dt * R * skew(f);
  phi_top_.block<3, 3>(kV, kBa) = -dt * R;
  phi_top_.block<3, 3>(kPhi, kPhi) += -dt * skew(omega_);
  phi_top_.block<3, 3>(kPhi, kBg) = -dt * Mat3::Identity();
  // P's top rows: M = Φ_top P; then P[0:9, :] = M Φᵀ, i.e. M Φ_topᵀ in the 9 × 9 corner and M
  // itself in the columns past 9 (Φ is the identity there).
  m_.noalias() = phi_top_ * P_;
  const Eigen::Matrix<double, 9, 9> corner = m_ * phi_top_.transpose();
  P_.block<9, kEkfStateSize - 9>(0, 9) = m_.rightCols<kEkfStateSize - 9>();
  P_.block<kEkfStateSize - 9, 9>(9, 0) = m_.rightCols<kEkfStateSize - 9>().transpose();
  P_.block<9, 9>(0, 0) = corner;

  // Q: the IMU's white noise on δv and δφ, the feet's and the biases' random walks.
  const LegEkfParams& c = params_;
  auto add = [&](int o, double density) {
    P_.block<3, 3>(o, o).diagonal().array() += density * density * dt;
  };
  add(kV, c.accel_noise);
  add(kPhi, c.gyro_noise);
  for (int i = 0; i < kNumLegs; ++i)
    add(foot_block(i), contact[i] ? c.foot_noise_stance : c.foot_noise_swing);
  add(kBa, c.accel_bias_walk);
  add(kBg, c.gyro_bias_walk);
  return good;
}

void LegEkf::inject(const Eigen::Matrix<double, kEkfStateSize, 1>& dx) {
  r_ += dx.segment<3>(kR);
  v_ += dx.segment<3>(kV);
  q_ = (q_ * exp_quat(dx.segment<3>(kPhi))).normalized();
  for (int i = 0; i < kNumLegs; ++i) p_[i] += dx.segment<3>(foot_block(i));
  ba_ += dx.segment<3>(kBa);
  bg_ += dx.segment<3>(kBg);
}

// The kinematic update (Bloesch et al. 2012, Sec. IV-C), one stance foot at a time (sequential
// updates of independent measurements equal the joint one): y = s̃_i − R̂ᵀ(p̂_i − r̂), with
// H = [−R̂ᵀ, 0, [R̂ᵀ(p̂_i − r̂)]×, …, R̂ᵀ (at p_i), …, 0, 0]; R = R̂ exp([δφ]×) makes
// Rᵀd ≈ R̂ᵀd + [R̂ᵀd]× δφ.
const LegEkfUpdate& LegEkf::update(const FootArray<Vec3>& foot_in_base,
                                   const FootArray<Mat3>& foot_cov,
                                   const FootArray<bool>& contact) {
  last_ = LegEkfUpdate{};
  for (int i = 0; i < kNumLegs; ++i) {
    if (!contact[i]) {
      was_contact_[i] = false;
      continue;
    }
    const Mat3 R = q_.toRotationMatrix();
    const int o = foot_block(i);
    if (!was_contact_[i]) {
      // A new touch-down: the contact point where the kinematics put it, uncertain as a swing.
      p_[i] = r_ + R * foot_in_base[i];
      was_contact_[i] = true;
    }
    const Vec3 d = p_[i] - r_;
    const Vec3 y = foot_in_base[i] - R.transpose() * d;
    // H's three non-zero blocks (columns δr, δφ, δp_i).
    const Mat3 Hr = -R.transpose(), Hphi = skew(R.transpose() * d), Hp = R.transpose();
    // P Hᵀ (27 × 3) and S = H P Hᵀ + N.
    Eigen::Matrix<double, kEkfStateSize, 3> PHt = P_.middleCols<3>(kR) * Hr.transpose() +
                                                  P_.middleCols<3>(kPhi) * Hphi.transpose() +
                                                  P_.middleCols<3>(o) * Hp.transpose();
    const Mat3 S = Hr * PHt.middleRows<3>(kR) + Hphi * PHt.middleRows<3>(kPhi) +
                   Hp * PHt.middleRows<3>(o) + foot_cov[i] +
                   params_.kinematics_noise * params_.kinematics_noise * Mat3::Identity();
    const Eigen::LDLT<Mat3> ldlt(S);
    const double m2 = y.dot(ldlt.solve(y));
    last_.mahalanobis2[i] = m2;
    if (!std::isfinite(m2) || (params_.chi2_gate > 0.0 && m2 > params_.chi2_gate)) {
      last_.rejected[i] = true;
      continue;
    }
    last_.used[i] = true;
    const Eigen::Matrix<double, kEkfStateSize, 3> K = ldlt.solve(PHt.transpose()).transpose();
    inject(K * y);
    // P ← P − K (P Hᵀ)ᵀ, symmetrized.
    P_.noalias() -= K * PHt.transpose();
    P_ = 0.5 * (P_ + P_.transpose()).eval();
  }
  return last_;
}

void LegEkf::update_height(double dz, double variance) {
  if (!std::isfinite(dz) || !(variance > 0.0)) return;
  const int z = kR + 2;
  const double S = P_(z, z) + variance;
  const Eigen::Matrix<double, kEkfStateSize, 1> K = P_.col(z) / S;
  inject(K * dz);
  // P ← P − K (P_z·), symmetrized.
  const Eigen::Matrix<double, 1, kEkfStateSize> row = P_.row(z);
  P_.noalias() -= K * row;
  P_ = 0.5 * (P_ + P_.transpose()).eval();
}

}  // namespace quadstep::estimation
