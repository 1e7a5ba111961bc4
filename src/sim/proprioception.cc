#include "quadstep/sim/proprioception.h"

#include <cmath>

#include "quadstep/core/error.h"
#include "quadstep/sim/world.h"

namespace quadstep::sim {

ProprioceptiveParams ProprioceptiveParams::from_config(const Config& cfg) {
  ProprioceptiveParams p;
  const std::string k = "estimation.sensors.";
  auto nonneg = [&](const std::string& key) { return cfg.get_in(k + key, 0.0, 1e6); };
  p.accel_noise = nonneg("imu.accel_noise");
  p.gyro_noise = nonneg("imu.gyro_noise");
  p.accel_bias_walk = nonneg("imu.accel_bias_walk");
  p.gyro_bias_walk = nonneg("imu.gyro_bias_walk");
  const auto ba = cfg.get_list(k + "imu.accel_bias", 3);
  const auto bg = cfg.get_list(k + "imu.gyro_bias", 3);
  p.accel_bias = Vec3(ba[0], ba[1], ba[2]);
  p.gyro_bias = Vec3(bg[0], bg[1], bg[2]);
  p.angle_noise = nonneg("encoders.angle_noise");
  p.angle_resolution = nonneg("encoders.resolution");
  p.velocity_noise = nonneg("encoders.velocity_noise");
  p.torque_noise = nonneg("torque_noise");
  p.seed = static_cast<std::uint64_t>(cfg.get_int_in(k + "seed", 0, 1L << 62));
  return p;
}

ProprioceptiveSensors::ProprioceptiveSensors(const World& world, const ProprioceptiveParams& params)
    : p_(params), ba_(params.accel_bias), bg_(params.gyro_bias), rng_(params.seed) {
  const mjModel* m = world.model();
  const int a = mj_name2id(m, mjOBJ_SENSOR, "imu_accel");
  const int g = mj_name2id(m, mjOBJ_SENSOR, "imu_gyro");
  if (a < 0 || g < 0)
    throw InputError("robot model: no imu_accel / imu_gyro sensor (models/hyq/hyq.xml <sensor>)");
  accel_adr_ = m->sensor_adr[a];
  gyro_adr_ = m->sensor_adr[g];
}

void ProprioceptiveSensors::sample(const World& world, const VecJ& tau_applied, double dt,
                                   ProprioceptiveSample& out) {
  const mjData* d = world.data();
  // IMU: white noise of density σ sampled at 1/dt has standard deviation σ/√dt; the biases walk
  // by σ_w √dt per sample.
  const double sa = p_.accel_noise / std::sqrt(dt), sg = p_.gyro_noise / std::sqrt(dt);
  const double wa = p_.accel_bias_walk * std::sqrt(dt), wg = p_.gyro_bias_walk * std::sqrt(dt);
  for (int i = 0; i < 3; ++i) {
    out.accel[i] = d->sensordata[accel_adr_ + i] + ba_[i] + sa * n01_(rng_);
    out.gyro[i] = d->sensordata[gyro_adr_ + i] + bg_[i] + sg * n01_(rng_);
    ba_[i] += wa * n01_(rng_);
    bg_[i] += wg * n01_(rng_);
  }
  // Encoders: noise, then the count (rounded to the resolution).
  for (int j = 0; j < kNumJoints; ++j) {
    double q = d->qpos[7 + j] + p_.angle_noise * n01_(rng_);
    if (p_.angle_resolution > 0.0) q = p_.angle_resolution * std::round(q / p_.angle_resolution);
    out.q[j] = q;
    out.qd[j] = d->qvel[6 + j] + p_.velocity_noise * n01_(rng_);
    out.tau[j] = tau_applied[j] + p_.torque_noise * n01_(rng_);
  }
  out.t = d->time;
}

}  // namespace quadstep::sim
