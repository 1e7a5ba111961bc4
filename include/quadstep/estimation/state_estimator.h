#pragma once
// The state estimator in the loop (issue 25): the proprioceptive samples in (IMU, encoders, joint
// velocities, measured torques), the RobotState every stage reads out. Three parts:
//  - contact estimation without the simulator's contact flags: the ground force each leg carries,
//    estimated from its measured torques (f = J_leg^-T (h_leg - tau_leg), the leg's bias forces
//    from the estimator's own RobotModel at the estimate), with hysteresis and a debounce;
//  - slip detection: a stance foot moving faster than a foot that holds can (its velocity from the
//    estimate and its leg's joint rates) is left out of the update until it holds again;
//  - bad sensor data rejected and counted (an IMU NaN or spike: LegEkf holds the last good sample;
//    an encoder NaN, off its joint's range, or stuck: the last good angle held, its leg's
//    kinematics not used while it lasts);
//  - the LegEkf (Bloesch et al. 2012): IMU prediction, leg-kinematics update of the stance feet,
//    each foot's measurement corrected for the rolling of its round foot: a sphere of radius ρ
//    that rolls without slipping moves its centre by Δφ × (ρ ẑ), Δφ the rotation of the lower
//    leg since touch-down (world), so the point the filter holds still is the centre at
//    touch-down (on HyQ's 2 cm feet, ~6 mm a stance: without it the odometry came up ~4 % short).
// Constant model, preallocated workspace: step() allocates nothing.
#include "quadstep/core/config.h"
#include "quadstep/core/robot_state.h"
#include "quadstep/core/types.h"
#include "quadstep/estimation/leg_ekf.h"
#include "quadstep/robot/robot_model.h"

namespace quadstep::estimation {

struct ContactEstimatorParams {
  double on_force = 90.0, off_force = 50.0;  // N, vertical (world)
  int debounce_samples = 3;
  // A stance foot whose velocity (world, from the estimate and its leg's kinematics) is above
  // slip_speed for slip_samples samples in a row slips: its kinematics are left out until it
  // has held still again for slip_samples, then it is placed anew (a new contact point).
  double slip_speed = 0.15;  // m/s
  int slip_samples = 5;
  static ContactEstimatorParams from_config(const Config& cfg);
};

struct StateEstimatorParams {
  LegEkfParams ekf;
  ContactEstimatorParams contact;
  int encoder_stuck_samples = 20;
  double encoder_noise = 1e-4;  // rad: the foot position's covariance through the leg Jacobian
  static StateEstimatorParams from_config(const Config& cfg);
};

// One sample of the proprioceptive sensors (sim::ProprioceptiveSensors simulates them; on a
// robot, its drivers), at the state the robot reached at time t.
struct SensorSample {
  double t = 0.0;
  Vec3 accel = Vec3::Zero(), gyro = Vec3::Zero();  // trunk frame
  VecJ q = VecJ::Zero(), qd = VecJ::Zero(), tau = VecJ::Zero();
};

// What the estimator counted.
struct EstimatorCounters {
  long imu_rejected = 0;         // IMU samples rejected (not finite, beyond range)
  long encoder_rejected = 0;     // joint samples rejected (not finite, off range, stuck)
  long kinematics_rejected = 0;  // stance-foot measurements the χ² gate rejected (slip)
  long contact_changes = 0;
  long slips = 0;             // stance feet found slipping (each slip once)
  long scan_corrections = 0;  // scan-to-map height corrections fused
};

class StateEstimator {
 public:
  // `model`: the estimator's own (it calls update() on it every sample).
  StateEstimator(const StateEstimatorParams& params, robot::RobotModel& model);

  // Starts from a known state (the robot's start pose: the map is built in that frame), the feet
  // in contact as `contact` says.
  void reset(const RobotState& state, const FootArray<bool>& contact);
  // One sample over dt: the prediction by its IMU data, then the contact estimate and the stance
  // feet's kinematic update at its encoders. Returns the estimate (valid until the next call).
  const RobotState& step(const SensorSample& sample, double dt);

  // The scan-to-map correction (ScanMatcher): the base `dz` higher than estimated, with variance;
  // the estimate updated at once. Returns the change of the estimated height (m).
  double correct_height(double dz, double variance);

  const RobotState& state() const { return state_; }
  const FootArray<bool>& contact() const { return contact_; }
  // Stance feet found slipping (their kinematics left out): in contact by force, not holding.
  const FootArray<bool>& slipping() const { return slipping_; }
  // The vertical ground force each leg is estimated to carry, N (world).
  const FootArray<double>& leg_force() const { return leg_force_z_; }
  const LegEkf& ekf() const { return ekf_; }
  // The last kinematic update: per foot, used, rejected by the χ² gate (a slipping foot: its
  // measurement is left out while it slips), its Mahalanobis distance².
  const LegEkfUpdate& last_update() const { return last_update_; }
  const EstimatorCounters& counters() const { return counters_; }
  const StateEstimatorParams& params() const { return p_; }

 private:
  void publish();  // state_ from the filter and the good joint samples

  StateEstimatorParams p_;
  robot::RobotModel& model_;
  LegEkf ekf_;
  RobotState state_;
  FootArray<bool> contact_{true, true, true, true};
  FootArray<int> contact_run_{0, 0, 0, 0};  // samples the other contact state has held
  FootArray<bool> slipping_{false, false, false, false};
  FootArray<int> slip_run_{0, 0, 0, 0};  // samples the other slip state has held
  FootArray<double> leg_force_z_{0, 0, 0, 0};
  VecJ q_good_ = VecJ::Zero(), qd_good_ = VecJ::Zero();
  VecJ q_last_raw_ = VecJ::Zero();
  Eigen::Matrix<int, kNumJoints, 1> same_count_ = Eigen::Matrix<int, kNumJoints, 1>::Zero();
  FootArray<bool> leg_bad_{false, false, false, false};
  FootArray<Mat3> shin_at_touchdown_;  // the lower leg's orientation at the stance's start
  EstimatorCounters counters_;
  LegEkfUpdate last_update_;
  // Workspace.
  FootArray<Vec3> foot_in_base_;
  FootArray<Mat3> foot_cov_;
  VecQ q_model_ = VecQ::Zero();
  VecV v_model_ = VecV::Zero();
};

}  // namespace quadstep::estimation
