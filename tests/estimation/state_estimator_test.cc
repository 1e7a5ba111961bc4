// The state estimator on a synthetic stream of HyQ standing on flat ground (issue 25): what the
// IMU, the encoders and the torque sensors would read, with their noise, and faults injected
// into it — a NaN and spikes from the IMU, an encoder stuck for 100 ms or NaN, a foot that slips.
// Each fault must be rejected and counted, never propagated into the estimate.
#include "quadstep/estimation/state_estimator.h"

#include <gtest/gtest.h>

#include <cmath>
#include <cstdio>
#include <functional>
#include <random>

#include "quadstep/core/config.h"
#include "quadstep/core/paths.h"
#include "support/alloc_counter.h"

namespace quadstep::estimation {
namespace {

constexpr double kDt = 0.001;

// HyQ standing at its default posture, level, on flat ground: the true state, and each sample
// with the sensors' noise (the torques hold the weight, a quarter on each foot).
struct StandingStream {
  robot::RobotModel model{data_path("models/hyq/hyq.xml").string()};
  RobotState truth;
  VecJ tau = VecJ::Zero();
  std::mt19937_64 rng;
  std::normal_distribution<double> n01{0.0, 1.0};
  double angle_noise = 1e-4, resolution = 7.85e-5;

  explicit StandingStream(unsigned seed) : rng(seed) {
    truth.q[2] = model.default_base_height();
    truth.q[3] = 1.0;
    truth.q.tail<kNumJoints>() = model.default_posture();
    model.update(truth.q, truth.v);
    const double weight = model.total_mass() * 9.81;
    VecV gen = model.bias_forces();
    for (Foot f : kFeet) gen -= model.foot_jacobian(f).transpose() * Vec3(0.0, 0.0, weight / 4.0);
    tau = gen.tail<kNumJoints>();
  }
  SensorSample sample(long k) {
    SensorSample s;
    s.t = (k + 1) * kDt;
    s.accel = Vec3(0.0, 0.0, 9.81) + 0.04 * Vec3(n01(rng), n01(rng), n01(rng));
    s.gyro = 1e-4 * Vec3(n01(rng), n01(rng), n01(rng));
    for (int j = 0; j < kNumJoints; ++j) {
      const double q = truth.q[7 + j] + angle_noise * n01(rng);
      s.q[j] = resolution * std::round(q / resolution);
      s.qd[j] = 0.01 * n01(rng);
      s.tau[j] = tau[j] + 0.5 * n01(rng);
    }
    return s;
  }
};

StateEstimatorParams params() { return StateEstimatorParams::from_config(Config::load_default()); }

struct Outcome {
  Vec3 position;
  EstimatorCounters counters;
  long first_slip = -1;  // sample index at which the slipping foot was first left out
  FootArray<bool> contact;
};

// Runs `n` samples through a fresh estimator; `fault` may change sample k before it is used.
Outcome run(long n, const std::function<void(long, SensorSample&, StandingStream&)>& fault = {},
            unsigned seed = 7) {
  StandingStream w(seed);
  robot::RobotModel model(data_path("models/hyq/hyq.xml").string());
  StateEstimator est(params(), model);
  est.reset(w.truth, {true, true, true, true});
  Outcome out;
  for (long k = 0; k < n; ++k) {
    SensorSample s = w.sample(k);
    if (fault) fault(k, s, w);
    est.step(s, kDt);
    if (out.first_slip < 0 && (est.slipping()[0] || est.last_update().rejected[0]))
      out.first_slip = k;
  }
  out.position = est.state().q.head<3>();
  out.counters = est.counters();
  out.contact = est.contact();
  return out;
}

TEST(StateEstimator, StandingStillStaysPutAndInContact) {
  const StandingStream w(7);
  const Outcome o = run(2000);
  EXPECT_LT((o.position - w.truth.q.head<3>()).norm(), 2e-3);
  for (Foot f : kFeet) EXPECT_TRUE(o.contact[idx(f)]) << foot_name(f);
  EXPECT_EQ(o.counters.imu_rejected, 0);
  EXPECT_EQ(o.counters.encoder_rejected, 0);
  EXPECT_EQ(o.counters.contact_changes, 0);
  EXPECT_EQ(o.counters.slips, 0);
}

// A NaN, an accelerometer spike (100 g) and a gyro spike (100 rad/s): each rejected and counted,
// the estimate as without them (the same noise otherwise) to 1 mm.
TEST(StateEstimator, BadImuSamplesAreRejectedCountedAndNotPropagated) {
  const Outcome clean = run(1500);
  const Outcome faulty = run(1500, [](long k, SensorSample& s, StandingStream&) {
    if (k == 500) s.accel.x() = NAN;
    if (k == 600) s.accel.z() = 981.0;
    if (k == 700) s.gyro.y() = 100.0;
  });
  EXPECT_EQ(faulty.counters.imu_rejected, 3);
  EXPECT_LT((faulty.position - clean.position).norm(), 1e-3);
}

// An encoder stuck for 100 ms (its reading frozen), then one NaN sample: rejected and counted,
// the leg's kinematics left out meanwhile, the estimate as without them to 1 mm.
TEST(StateEstimator, AStuckOrNanEncoderIsRejectedCountedAndNotPropagated) {
  const Outcome clean = run(1500);
  double frozen = 0.0;
  const Outcome faulty = run(1500, [&](long k, SensorSample& s, StandingStream&) {
    if (k == 500) frozen = s.q[4];
    if (k >= 500 && k < 600) s.q[4] = frozen;  // RF HFE
    if (k == 900) s.q[8] = NAN;                // LH KFE
  });
  const int stuck_after = params().encoder_stuck_samples;
  // Stuck from its stuck_after-th repeated sample to the end of the 100 ms, plus the NaN.
  EXPECT_GE(faulty.counters.encoder_rejected, 100 - stuck_after);
  EXPECT_LE(faulty.counters.encoder_rejected, 100 - stuck_after + 3);
  EXPECT_LT((faulty.position - clean.position).norm(), 1e-3);
}

// A stance foot that slips: LF slides 0.5 m/s forward for 0.2 s while it still carries its load
// (its encoders and joint rates as the leg's inverse kinematics of the slide give them). It is
// found slipping (or its kinematics rejected by the χ² gate) within 50 ms of the slip's start,
// and the base estimate moves by less than 1 cm.
TEST(StateEstimator, ASlippingFootIsRejectedWithin50msAndDoesNotDragTheEstimate) {
  const StandingStream w(7);
  const long start = 500, end = 700;
  const Outcome o = run(1000, [&](long k, SensorSample& s, StandingStream& stream) {
    if (k < start) return;
    auto leg_at = [&](long i) {
      Vec3 q_leg = stream.truth.q.segment<3>(7);
      const double slid = 0.5 * kDt * (std::min(i, end) - start);
      const Vec3 foot = stream.model.leg_fk(Foot::LF, q_leg) + Vec3(slid, 0.0, 0.0);
      EXPECT_TRUE(stream.model.leg_ik(Foot::LF, foot, q_leg));
      return q_leg;
    };
    const Vec3 q_leg = leg_at(k), qd_leg = (leg_at(k + 1) - leg_at(k - 1)) / (2 * kDt);
    for (int j = 0; j < 3; ++j) {  // as the encoders read it
      s.q[j] =
          stream.resolution *
          std::round((q_leg[j] + stream.angle_noise * stream.n01(stream.rng)) / stream.resolution);
      s.qd[j] = qd_leg[j] + 0.01 * stream.n01(stream.rng);
    }
  });
  std::printf("slip found %ld ms after it began\n", o.first_slip - start);
  ASSERT_GE(o.first_slip, start);
  EXPECT_LE(o.first_slip - start, 50);
  EXPECT_EQ(o.counters.slips, 1);
  EXPECT_LT((o.position - w.truth.q.head<3>()).norm(), 0.01);
}

TEST(StateEstimator, AllocatesNothingPerSample) {
  StandingStream w(3);
  robot::RobotModel model(data_path("models/hyq/hyq.xml").string());
  StateEstimator est(params(), model);
  est.reset(w.truth, {true, true, true, true});
  std::vector<SensorSample> samples;
  for (long k = 0; k < 500; ++k) samples.push_back(w.sample(k));
  const quadstep::testing::AllocationCounter allocations;
  for (const SensorSample& s : samples) est.step(s, kDt);
  EXPECT_EQ(allocations.count(), 0);
}

}  // namespace
}  // namespace quadstep::estimation
