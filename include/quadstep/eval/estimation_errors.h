#pragma once
// The state estimator's errors over a run (issue 25 item 4): the estimate against the truth at
// every physics step — horizontal position, height, roll/pitch, yaw, velocity, at the end and as
// RMS — the contact estimate against MuJoCo's contacts, and the estimator's counters of rejected
// data. The metrics.json "estimation" block.
#include <nlohmann/json.hpp>

#include "quadstep/core/robot_state.h"
#include "quadstep/estimation/state_estimator.h"
#include "quadstep/sim/world.h"

namespace quadstep::eval {

struct EstimationErrors {
  long samples = 0;
  // End values (the last step) and sums of squares for the RMS.
  double horizontal_end = 0, height_end = 0, tilt_end = 0, yaw_end = 0, velocity_end = 0;
  double horizontal_sq = 0, height_sq = 0, tilt_sq = 0, yaw_sq = 0, velocity_sq = 0;
  double horizontal_max = 0, height_max = 0, tilt_max = 0;
  // The base's horizontal distance from its start (the truth), for the drift as a share of it.
  double distance = 0;
  Vec3 first_true_position = Vec3::Zero();
  // Steps where the estimated contact of a foot differs from MuJoCo's (4 per step at most).
  long contact_disagreements = 0, contact_samples = 0;
  estimation::EstimatorCounters counters;
  Vec3 gyro_bias = Vec3::Zero(), gyro_bias_true = Vec3::Zero();
  Vec3 accel_bias = Vec3::Zero(), accel_bias_true = Vec3::Zero();

  // One physics step: the truth and the estimate at the same time.
  void observe(const RobotState& truth, const RobotState& estimate,
               const estimation::StateEstimator& estimator, const sim::World& world);
  nlohmann::json to_json() const;
};

}  // namespace quadstep::eval
