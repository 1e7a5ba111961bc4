#pragma once
// The robot's proprioceptive sensors, simulated (issue 25 item 1): the trunk IMU (MuJoCo's
// accelerometer and gyro at the imu site, with white noise, a turn-on bias and a bias random
// walk), the joint encoders (noise, then quantized to their resolution), the joint velocities
// and the joint torques as measured (the torques the actuators applied, with noise). Seeded:
// the same seed gives the same samples. Parameters: config/estimation.yaml sensors.*.
#include <cstdint>
#include <random>

#include "quadstep/core/config.h"
#include "quadstep/core/types.h"
#include "quadstep/estimation/state_estimator.h"

namespace quadstep::sim {

class World;

struct ProprioceptiveParams {
  double accel_noise = 1.2e-3, gyro_noise = 3.5e-6;          // /√Hz
  double accel_bias_walk = 5e-5, gyro_bias_walk = 5e-8;      // /√Hz
  Vec3 accel_bias = Vec3::Zero(), gyro_bias = Vec3::Zero();  // turn-on
  double angle_noise = 1e-4, angle_resolution = 7.85e-5;     // rad
  double velocity_noise = 0.01;                              // rad/s
  double torque_noise = 0.5;                                 // N·m
  std::uint64_t seed = 1;
  static ProprioceptiveParams from_config(const Config& cfg);
};

// A sample is an estimation::SensorSample: what the estimator reads.
using ProprioceptiveSample = estimation::SensorSample;

class ProprioceptiveSensors {
 public:
  // Throws InputError if the model has no imu_accel / imu_gyro sensors.
  ProprioceptiveSensors(const World& world, const ProprioceptiveParams& params);

  // The sample of the physics step just taken, at the state it reached: the joint encoders and
  // velocities there, and MuJoCo's IMU data of the step (the specific force and rate of the
  // step's start state and torques, as the step integrates them: what the filter's prediction over
  // the step needs); `tau_applied` the torques the actuators applied in it. Advances the bias
  // random walks by dt. No allocation.
  void sample(const World& world, const VecJ& tau_applied, double dt, ProprioceptiveSample& out);

  // The biases in force now (the truth the filter should learn).
  const Vec3& accel_bias() const { return ba_; }
  const Vec3& gyro_bias() const { return bg_; }
  const ProprioceptiveParams& params() const { return p_; }

 private:
  ProprioceptiveParams p_;
  int accel_adr_ = -1, gyro_adr_ = -1;
  Vec3 ba_, bg_;
  std::mt19937_64 rng_;
  std::normal_distribution<double> n01_{0.0, 1.0};
};

}  // namespace quadstep::sim
