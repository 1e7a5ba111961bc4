#pragma once
// The legged robot's state estimator (paper Sec. VII and its ref [49]; the filter of Bloesch et
// al., "State estimation for legged robots: consistent fusion of leg kinematics and IMU", RSS
// 2012): an extended Kalman filter whose state is the base position r, velocity v and attitude
// q (world ← base), the four foot contact points p_i (world) and the IMU's accelerometer and
// gyroscope biases. The IMU drives the prediction at 1 kHz; each stance foot's position measured
// by leg kinematics in the base frame, s_i = Rᵀ(p_i − r), corrects it. A foot in swing has a
// large process noise on its p_i, so at touch-down the measurement places it; a stance foot's
// measurement whose Mahalanobis distance fails a χ² gate is rejected (a slipping foot).
//
// Errors are on a minimal state (27): δr, δv, δφ (body frame: R = R̂·exp([δφ]×)), δp_1..4, δb_a,
// δb_g. Constant model, fixed-size workspace: predict() and update() allocate nothing.
#include <Eigen/Core>
#include <Eigen/Geometry>

#include "quadstep/core/config.h"
#include "quadstep/core/types.h"

namespace quadstep::estimation {

inline constexpr int kEkfStateSize = 27;

struct LegEkfParams {
  // IMU continuous-time noise densities: accelerometer (m/s²/√Hz), gyroscope (rad/s/√Hz), and the
  // random walks of their biases (m/s³/√Hz, rad/s²/√Hz).
  double accel_noise = 1.2e-3, gyro_noise = 1.2e-4;
  double accel_bias_walk = 1e-4, gyro_bias_walk = 1e-5;
  // A foot contact point's random walk in stance (m/√s: contact deformation, rolling of the round
  // foot) and in swing (m/√s: large, so the next touch-down's measurement places it).
  double foot_noise_stance = 0.002, foot_noise_swing = 1.0;
  // Leg kinematics: the foot position's measurement noise (m), on top of the encoders' (their
  // noise mapped through the leg Jacobian by the caller).
  double kinematics_noise = 0.005;
  // χ² gate of one foot's 3-D residual (a stance foot beyond it is rejected: slip); ≤ 0 = off.
  double chi2_gate = 16.27;  // 99.9 % for 3 degrees of freedom
  // Initial standard deviations: position (m), velocity (m/s), roll/pitch, yaw (rad), feet (m),
  // accelerometer bias (m/s²), gyroscope bias (rad/s).
  double init_position = 0.01, init_velocity = 0.05, init_tilt = 0.02, init_yaw = 0.01;
  double init_foot = 0.02, init_accel_bias = 0.1, init_gyro_bias = 0.01;
  double gravity = 9.81;
  // An IMU sample beyond these (or not finite) is rejected and counted: the prediction uses the
  // last good sample instead (m/s², rad/s; ours: past a ±16 g, ±20 rad/s sensor's range).
  double max_accel = 157.0, max_gyro = 20.0;
  // config/estimation.yaml ekf.*; gravity from the model's (sim.gravity is MuJoCo's default).
  static LegEkfParams from_config(const Config& cfg);
};

// What one update did: per foot, the measurement used or rejected (gate), and its Mahalanobis
// distance².
struct LegEkfUpdate {
  FootArray<bool> used{false, false, false, false};
  FootArray<bool> rejected{false, false, false, false};
  FootArray<double> mahalanobis2{0, 0, 0, 0};
};

class LegEkf {
 public:
  using StateCov = Eigen::Matrix<double, kEkfStateSize, kEkfStateSize>;

  explicit LegEkf(const LegEkfParams& params);

  // The initial state (biases zero) and covariance.
  void reset(const Vec3& position, const Vec3& velocity, const Quat& attitude,
             const FootArray<Vec3>& feet);
  // One IMU sample over dt: specific force (base frame, m/s²) and angular rate (base frame,
  // rad/s), measured; `contact` says which feet are in stance (their p_i keep still).
  // Returns false when the sample was rejected (not finite, or beyond max_accel / max_gyro): the
  // last good sample stands in for it.
  bool predict(const Vec3& accel, const Vec3& gyro, double dt, const FootArray<bool>& contact);
  long rejected_imu_samples() const { return rejected_imu_; }
  // Leg kinematics: each stance foot's position in the base frame, measured, with its covariance
  // (the encoders' noise through the leg Jacobian); the kinematics noise is added. A foot whose
  // contact turned on since the last update is re-placed first (p_i = r + R s_i).
  const LegEkfUpdate& update(const FootArray<Vec3>& foot_in_base, const FootArray<Mat3>& foot_cov,
                             const FootArray<bool>& contact);

  // An absolute height measurement: the base is `dz` higher than estimated (world up), with
  // variance `variance` (the scan-to-map correction). A scalar Kalman update on δr_z.
  void update_height(double dz, double variance);

  const Vec3& position() const { return r_; }
  const Vec3& velocity() const { return v_; }
  const Quat& attitude() const { return q_; }
  const FootArray<Vec3>& feet() const { return p_; }
  const Vec3& accel_bias() const { return ba_; }
  const Vec3& gyro_bias() const { return bg_; }
  const StateCov& covariance() const { return P_; }
  // The angular rate of the last prediction, bias removed (base frame).
  const Vec3& angular_rate() const { return omega_; }
  const LegEkfParams& params() const { return params_; }

 private:
  // Applies a correction δx (the minimal error state) to the nominal state.
  void inject(const Eigen::Matrix<double, kEkfStateSize, 1>& dx);

  LegEkfParams params_;
  Vec3 r_ = Vec3::Zero(), v_ = Vec3::Zero(), ba_ = Vec3::Zero(), bg_ = Vec3::Zero();
  Vec3 omega_ = Vec3::Zero();
  Quat q_ = Quat::Identity();
  FootArray<Vec3> p_{Vec3::Zero(), Vec3::Zero(), Vec3::Zero(), Vec3::Zero()};
  FootArray<bool> was_contact_{true, true, true, true};
  Vec3 last_accel_ = Vec3::Zero(), last_gyro_ = Vec3::Zero();
  bool have_sample_ = false;
  long rejected_imu_ = 0;
  StateCov P_ = StateCov::Identity();
  // Workspace.
  Eigen::Matrix<double, 9, kEkfStateSize> phi_top_, m_;
  LegEkfUpdate last_;
};

}  // namespace quadstep::estimation
