// The legged EKF on synthetic motion whose truth is known: a trunk moving forward at 15 cm/s
// with sways in height, roll and pitch and a slow yaw, feet in a crawl (one swing of 0.5 s at a
// time, LF → RH → RF → LH), the IMU's specific force and rate computed from the trajectory with
// white noise and constant biases, the stance feet's kinematics with noise. Checked: drift,
// attitude and velocity errors, the biases the filter can observe, a slipping foot, bad IMU data.
#include "quadstep/estimation/leg_ekf.h"

#include <gtest/gtest.h>

#include <cmath>
#include <cstdio>
#include <functional>
#include <random>
#include <vector>

#include "quadstep/core/math.h"
#include "support/alloc_counter.h"

namespace quadstep::estimation {
namespace {

constexpr double kDt = 0.001, kG = 9.81;

// The true trunk motion.
struct Truth {
  static Vec3 position(double t) {
    return Vec3(0.15 * t + 0.02 * std::sin(1.3 * t), 0.03 * std::sin(2.1 * t),
                0.6 + 0.01 * std::sin(3.0 * t));
  }
  static Vec3 acceleration(double t) {
    return Vec3(-0.02 * 1.69 * std::sin(1.3 * t), -0.03 * 4.41 * std::sin(2.1 * t),
                -0.01 * 9.0 * std::sin(3.0 * t));
  }
  static Vec3 velocity(double t) {
    return Vec3(0.15 + 0.02 * 1.3 * std::cos(1.3 * t), 0.03 * 2.1 * std::cos(2.1 * t),
                0.01 * 3.0 * std::cos(3.0 * t));
  }
  static Vec3 rpy(double t) {
    return Vec3(0.05 * std::sin(1.7 * t), 0.04 * std::sin(1.1 * t + 0.3), 0.1 * std::sin(0.2 * t));
  }
  static Mat3 rotation(double t) { return rpy_to_matrix(rpy(t)); }
  // Base-frame angular rate: vee(Rᵀ Ṙ), Ṙ by a central difference (error ~1e-10 rad/s).
  static Vec3 rate(double t) {
    constexpr double h = 1e-5;
    const Mat3 W = rotation(t).transpose() * (rotation(t + h) - rotation(t - h)) / (2 * h);
    return Vec3(0.5 * (W(2, 1) - W(1, 2)), 0.5 * (W(0, 2) - W(2, 0)), 0.5 * (W(1, 0) - W(0, 1)));
  }
};

// The crawl: each foot swings 0.5 s of every 2 s, in the order LF, RH, RF, LH; it lands at its
// nominal place under the trunk (world), where it stays for its stance.
struct Crawl {
  static constexpr std::array<int, 4> kOrder = {0, 3, 1, 2};  // LF, RH, RF, LH (Foot order)
  static bool in_swing(int foot, double t) {
    if (t < 1.0) return false;  // four feet down at the start
    const double phase = std::fmod(t - 1.0, 2.0);
    for (int k = 0; k < 4; ++k)
      if (kOrder[k] == foot) return phase >= 0.5 * k && phase < 0.5 * k + 0.5;
    return false;
  }
  static Vec3 nominal(int foot, double t) {
    const Vec3 offset(foot == 0 || foot == 1 ? 0.36 : -0.36, foot == 0 || foot == 2 ? 0.32 : -0.32,
                      0.0);
    Vec3 p = Truth::position(t) + rpy_to_matrix(Vec3(0, 0, Truth::rpy(t).z())) * offset;
    p.z() = 0.02;  // the ground
    return p;
  }
};

struct Trial {
  double drift_xy = 0, drift_z = 0, distance = 0;
  double max_tilt_error = 0, velocity_rms = 0, max_position_error = 0;
  Vec3 accel_bias = Vec3::Zero(), gyro_bias = Vec3::Zero();
  long rejected_feet = 0;
};

struct Options {
  double seconds = 30.0;
  Vec3 accel_bias = Vec3(0.05, -0.03, 0.04), gyro_bias = Vec3(0.003, -0.002, 0.001);
  unsigned seed = 1;
  // A slip: this foot's contact point slides along +x at slip_speed from slip_start for
  // slip_duration while its contact flag stays on (-1: none).
  int slip_foot = -1;
  double slip_start = 0, slip_duration = 0, slip_speed = 0;
  // Bad IMU samples injected: every k-th sample a NaN, every m-th a 50 g spike (0: none).
  int nan_every = 0, spike_every = 0;
  std::function<void(double, const LegEkf&, const LegEkfUpdate&)> observe;
};

Trial simulate(const Options& o, LegEkfParams params = LegEkfParams{}) {
  std::mt19937 rng(o.seed);
  std::normal_distribution<double> n01;
  auto noise = [&](double sigma) {
    return Vec3(sigma * n01(rng), sigma * n01(rng), sigma * n01(rng));
  };
  LegEkf ekf(params);
  FootArray<Vec3> feet;
  for (int i = 0; i < 4; ++i) feet[i] = Crawl::nominal(i, 0.0);
  ekf.reset(Truth::position(0), Truth::velocity(0), Quat(Truth::rotation(0)), feet);
  FootArray<bool> swing_before{false, false, false, false};
  const double sa = params.accel_noise / std::sqrt(kDt), sg = params.gyro_noise / std::sqrt(kDt);
  const double sk = 0.003;  // the kinematics' noise, m
  FootArray<Mat3> cov;
  for (Mat3& c : cov) c = sk * sk * Mat3::Identity();
  Trial out;
  double sq = 0;
  long n = 0;
  const long steps = std::lround(o.seconds / kDt);
  for (long k = 1; k <= steps; ++k) {
    const double t = k * kDt;
    FootArray<bool> contact;
    for (int i = 0; i < 4; ++i) {
      const bool swing = Crawl::in_swing(i, t);
      if (swing_before[i] && !swing) feet[i] = Crawl::nominal(i, t);  // touch-down
      swing_before[i] = swing;
      contact[i] = !swing;
    }
    if (o.slip_foot >= 0 && t >= o.slip_start && t < o.slip_start + o.slip_duration)
      feet[o.slip_foot].x() += o.slip_speed * kDt;
    // The IMU (at the trunk's origin): specific force and rate in the base frame, noisy, biased.
    const Mat3 R = Truth::rotation(t);
    Vec3 accel =
        R.transpose() * (Truth::acceleration(t) + Vec3(0, 0, kG)) + o.accel_bias + noise(sa);
    const Vec3 gyro = Truth::rate(t) + o.gyro_bias + noise(sg);
    if (o.nan_every > 0 && k % o.nan_every == 0) accel.x() = std::nan("");
    if (o.spike_every > 0 && k % o.spike_every == 0) accel.z() += 50 * kG;
    ekf.predict(accel, gyro, kDt, contact);
    FootArray<Vec3> s;
    for (int i = 0; i < 4; ++i) s[i] = R.transpose() * (feet[i] - Truth::position(t)) + noise(sk);
    const LegEkfUpdate& u = ekf.update(s, cov, contact);
    for (int i = 0; i < 4; ++i) out.rejected_feet += u.rejected[i];
    if (o.observe) o.observe(t, ekf, u);
    if (t > 2.0) {  // after convergence
      const Mat3 Re = ekf.attitude().toRotationMatrix();
      const Vec3 e = rotation_vector(R.transpose() * Re);
      const Vec3 tilt = R * e;  // world frame; roll and pitch are its x and y
      out.max_tilt_error = std::max(out.max_tilt_error, tilt.head<2>().norm());
      sq += (ekf.velocity() - Truth::velocity(t)).squaredNorm();
      ++n;
      out.max_position_error =
          std::max(out.max_position_error, (ekf.position() - Truth::position(t)).norm());
    }
  }
  const Vec3 err = ekf.position() - Truth::position(o.seconds);
  out.drift_xy = err.head<2>().norm();
  out.drift_z = std::abs(err.z());
  out.distance = (Truth::position(o.seconds) - Truth::position(0)).head<2>().norm();
  out.velocity_rms = std::sqrt(sq / std::max<long>(n, 1));
  out.accel_bias = ekf.accel_bias();
  out.gyro_bias = ekf.gyro_bias();
  return out;
}

// Over 30 s (4.5 m) at several noise seeds: the bars for the open loop against truth.
TEST(LegEkf, TracksASyntheticCrawlWithinTheBars) {
  for (unsigned seed = 1; seed <= 5; ++seed) {
    SCOPED_TRACE("seed " + std::to_string(seed));
    Options o;
    o.seed = seed;
    const Trial r = simulate(o);
    std::printf(
        "seed %u: drift %.1f mm over %.2f m, height %.1f mm, tilt max %.3f deg, velocity "
        "rms %.1f mm/s, gyro bias x %.5f (%.5f) y %.5f (%.5f) rad/s\n",
        seed, 1e3 * r.drift_xy, r.distance, 1e3 * r.drift_z, r.max_tilt_error * 180 / M_PI,
        1e3 * r.velocity_rms, r.gyro_bias.x(), o.gyro_bias.x(), r.gyro_bias.y(), o.gyro_bias.y());
    EXPECT_LE(r.drift_xy, 0.01 * r.distance) << r.drift_xy;  // ≤ 1 % of the distance
    EXPECT_LE(r.drift_z, 0.02) << r.drift_z;
    EXPECT_LE(r.max_tilt_error, 0.5 * M_PI / 180) << r.max_tilt_error;
    EXPECT_LE(r.velocity_rms, 0.02) << r.velocity_rms;
    // Roll and pitch gyro biases are observable through gravity: within 20 % after 30 s.
    EXPECT_NEAR(r.gyro_bias.x(), o.gyro_bias.x(), 0.2 * std::abs(o.gyro_bias.x()));
    EXPECT_NEAR(r.gyro_bias.y(), o.gyro_bias.y(), 0.2 * std::abs(o.gyro_bias.y()));
    EXPECT_EQ(r.rejected_feet, 0);  // no slip, no outlier
  }
}

// Without the kinematic update the same IMU drifts by metres: the legs are what hold it.
TEST(LegEkf, LegKinematicsAreWhatBoundTheDrift) {
  Options o;
  o.seconds = 10.0;
  LegEkfParams p;
  p.kinematics_noise = 1e3;  // measurements that say nothing
  p.chi2_gate = 0;
  const Trial blind = simulate(o, p);
  const Trial seeing = simulate(o);
  EXPECT_GT(blind.drift_xy, 0.5);
  EXPECT_LT(seeing.drift_xy, 0.02);
}

// A stance foot that slides 5 cm in 100 ms while its contact flag stays on: its measurements are
// rejected within 50 ms of the slip's start and the position estimate moves by less than 1 cm.
TEST(LegEkf, RejectsASlippingFootAndKeepsThePosition) {
  Options o;
  o.seconds = 8.0;
  o.slip_foot = 3;  // RH, in stance from 1.5 s until its swing at 1.5 + 2 k (see Crawl)
  o.slip_start = 4.2;
  o.slip_duration = 0.1;
  o.slip_speed = 0.5;
  double first_rejection = -1, max_error_during = 0;
  o.observe = [&](double t, const LegEkf& ekf, const LegEkfUpdate& u) {
    if (t >= o.slip_start && first_rejection < 0 && u.rejected[3]) first_rejection = t;
    if (t >= o.slip_start && t < o.slip_start + 0.6)
      max_error_during = std::max(max_error_during, (ekf.position() - Truth::position(t)).norm());
  };
  ASSERT_FALSE(Crawl::in_swing(3, 4.2));
  ASSERT_FALSE(Crawl::in_swing(3, 4.35));
  const Trial r = simulate(o);
  ASSERT_GE(first_rejection, 0.0) << "the slip was never rejected";
  EXPECT_LE(first_rejection - o.slip_start, 0.05);
  EXPECT_LT(max_error_during, 0.01);
  EXPECT_GT(r.rejected_feet, 0);
}

// NaN samples and 50 g spikes from the IMU are rejected and counted, and the estimate stays
// within the bars.
TEST(LegEkf, RejectsBadImuSamples) {
  Options o;
  o.seconds = 10.0;
  o.nan_every = 97;
  o.spike_every = 101;
  long rejected = 0;
  o.observe = [&](double, const LegEkf& ekf, const LegEkfUpdate&) {
    rejected = ekf.rejected_imu_samples();
    ASSERT_TRUE(ekf.position().allFinite() && ekf.velocity().allFinite());
  };
  const Trial r = simulate(o);
  EXPECT_EQ(rejected, 10000 / 97 + 10000 / 101 - 10000 / (97 * 101));
  EXPECT_LE(r.drift_z, 0.02);
  EXPECT_LE(r.velocity_rms, 0.02);
  EXPECT_LE(r.max_tilt_error, 0.5 * M_PI / 180);
}

// The configuration reaches the filter: an override of a key changes that parameter, a bad value
// is a one-line input error naming the key.
TEST(LegEkf, ReadsItsConfiguration) {
  Config cfg = Config::load_default();
  cfg.set("estimation.ekf.chi2_gate=0");
  cfg.set("estimation.ekf.kinematics_noise=0.0123");
  const LegEkfParams p = LegEkfParams::from_config(cfg);
  EXPECT_EQ(p.chi2_gate, 0.0);
  EXPECT_EQ(p.kinematics_noise, 0.0123);
  Config bad = Config::load_default();
  bad.set("estimation.ekf.gyro_noise=-1");
  try {
    LegEkfParams::from_config(bad);
    ADD_FAILURE() << "a negative noise density was accepted";
  } catch (const InputError& e) {
    EXPECT_NE(std::string(e.what()).find("estimation.ekf.gyro_noise"), std::string::npos)
        << e.what();
  }
}

// predict and update allocate nothing.
TEST(LegEkf, AllocatesNothingPerSample) {
  LegEkf ekf{LegEkfParams{}};
  FootArray<Vec3> feet{Vec3(0.36, 0.32, 0), Vec3(0.36, -0.32, 0), Vec3(-0.36, 0.32, 0),
                       Vec3(-0.36, -0.32, 0)};
  ekf.reset(Vec3(0, 0, 0.6), Vec3::Zero(), Quat::Identity(), feet);
  FootArray<Vec3> s;
  for (int i = 0; i < 4; ++i) s[i] = feet[i] - Vec3(0, 0, 0.6);
  FootArray<Mat3> cov;
  for (Mat3& c : cov) c = 1e-5 * Mat3::Identity();
  const FootArray<bool> contact{true, true, true, true};
  const quadstep::testing::AllocationCounter allocations;
  for (int k = 0; k < 1000; ++k) {
    ekf.predict(Vec3(0, 0, kG), Vec3::Zero(), kDt, contact);
    ekf.update(s, cov, contact);
  }
  EXPECT_EQ(allocations.count(), 0);
  EXPECT_LT((ekf.position() - Vec3(0, 0, 0.6)).norm(), 1e-3);
}

}  // namespace
}  // namespace quadstep::estimation
