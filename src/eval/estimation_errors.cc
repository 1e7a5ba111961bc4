#include "quadstep/eval/estimation_errors.h"

#include <cmath>

#include "quadstep/core/math.h"

namespace quadstep::eval {

void EstimationErrors::observe(const RobotState& truth, const RobotState& est,
                               const estimation::StateEstimator& estimator,
                               const sim::World& world) {
  const Vec3 p = truth.q.head<3>();
  if (samples == 0) first_true_position = p;
  distance = (p - first_true_position).head<2>().norm();
  ++samples;
  const Vec3 dp = est.q.head<3>() - p;
  const Mat3 Rt = Quat(truth.q[3], truth.q[4], truth.q[5], truth.q[6]).toRotationMatrix();
  const Mat3 Re = Quat(est.q[3], est.q[4], est.q[5], est.q[6]).toRotationMatrix();
  // Roll and pitch as the tilt of the base's z axis, yaw as the heading difference.
  const Vec3 rpy_t = matrix_to_rpy(Rt), rpy_e = matrix_to_rpy(Re);
  const double droll = wrap_angle(rpy_e.x() - rpy_t.x()),
               dpitch = wrap_angle(rpy_e.y() - rpy_t.y());
  horizontal_end = dp.head<2>().norm();
  height_end = std::abs(dp.z());
  tilt_end = std::max(std::abs(droll), std::abs(dpitch));
  yaw_end = std::abs(wrap_angle(rpy_e.z() - rpy_t.z()));
  velocity_end = (est.v.head<3>() - truth.v.head<3>()).norm();
  horizontal_sq += horizontal_end * horizontal_end;
  height_sq += height_end * height_end;
  tilt_sq += tilt_end * tilt_end;
  yaw_sq += yaw_end * yaw_end;
  velocity_sq += velocity_end * velocity_end;
  horizontal_max = std::max(horizontal_max, horizontal_end);
  height_max = std::max(height_max, height_end);
  tilt_max = std::max(tilt_max, tilt_end);
  for (Foot f : kFeet) {
    ++contact_samples;
    if (estimator.contact()[idx(f)] != world.foot_contacts()[idx(f)].active)
      ++contact_disagreements;
  }
  counters = estimator.counters();
  gyro_bias = estimator.ekf().gyro_bias();
  accel_bias = estimator.ekf().accel_bias();
}

nlohmann::json EstimationErrors::to_json() const {
  auto rms = [&](double sq) { return samples > 0 ? std::sqrt(sq / samples) : 0.0; };
  const double kDeg = 180.0 / M_PI;
  auto v3 = [](const Vec3& v) { return nlohmann::json::array({v.x(), v.y(), v.z()}); };
  return {
      {"estimator", "ekf"},
      {"samples", samples},
      {"distance_m", distance},
      {"horizontal_m",
       {{"end", horizontal_end}, {"rms", rms(horizontal_sq)}, {"max", horizontal_max}}},
      {"horizontal_drift_share", distance > 0 ? horizontal_end / distance : 0.0},
      {"height_m", {{"end", height_end}, {"rms", rms(height_sq)}, {"max", height_max}}},
      {"roll_pitch_deg",
       {{"end", tilt_end * kDeg}, {"rms", rms(tilt_sq) * kDeg}, {"max", tilt_max * kDeg}}},
      {"yaw_deg", {{"end", yaw_end * kDeg}, {"rms", rms(yaw_sq) * kDeg}}},
      {"velocity_mps", {{"end", velocity_end}, {"rms", rms(velocity_sq)}}},
      {"contact_disagreement_share",
       contact_samples > 0 ? static_cast<double>(contact_disagreements) / contact_samples : 0.0},
      {"rejected",
       {{"imu_samples", counters.imu_rejected},
        {"encoder_samples", counters.encoder_rejected},
        {"stance_feet_slip_gate", counters.kinematics_rejected}}},
      {"contact_changes", counters.contact_changes},
      {"slips", counters.slips},
      {"scan_corrections", counters.scan_corrections},
      {"gyro_bias", {{"estimated", v3(gyro_bias)}, {"true", v3(gyro_bias_true)}}},
      {"accel_bias", {{"estimated", v3(accel_bias)}, {"true", v3(accel_bias_true)}}}};
}

}  // namespace quadstep::eval
