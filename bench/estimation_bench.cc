// The state estimator's hot path (paper Sec. VII; issue bar: one EKF update <= 10 us median): one
// 1 kHz sample of the legged EKF, the IMU prediction and the kinematic update of four stance feet,
// the prediction alone, and the whole estimator's sample in the loop (StateEstimator::step: the
// encoder checks, the model update at the estimate, the contact and slip estimates, the EKF).
#include <benchmark/benchmark.h>

#include <random>

#include "quadstep/core/config.h"
#include "quadstep/core/paths.h"
#include "quadstep/estimation/leg_ekf.h"
#include "quadstep/estimation/scan_matcher.h"
#include "quadstep/estimation/state_estimator.h"
#include "quadstep/terrain/terrain_spec.h"

namespace {

using namespace quadstep;
using estimation::LegEkf;

struct Standing {
  LegEkf ekf{estimation::LegEkfParams{}};
  FootArray<Vec3> feet{Vec3(0.36, 0.32, 0), Vec3(0.36, -0.32, 0), Vec3(-0.36, 0.32, 0),
                       Vec3(-0.36, -0.32, 0)};
  FootArray<Vec3> s;
  FootArray<Mat3> cov;
  FootArray<bool> contact{true, true, true, true};
  std::mt19937 rng{3};
  std::normal_distribution<double> n01;
  Standing() {
    ekf.reset(Vec3(0, 0, 0.6), Vec3::Zero(), Quat::Identity(), feet);
    for (int i = 0; i < 4; ++i) s[i] = feet[i] - Vec3(0, 0, 0.6);
    for (Mat3& c : cov) c = 1e-5 * Mat3::Identity();
  }
  Vec3 noise(double sigma) { return Vec3(n01(rng), n01(rng), n01(rng)) * sigma; }
};

void BM_EkfSample(benchmark::State& state) {
  Standing w;
  for (auto _ : state) {
    w.ekf.predict(Vec3(0, 0, 9.81) + w.noise(0.04), w.noise(0.004), 0.001, w.contact);
    benchmark::DoNotOptimize(w.ekf.update(w.s, w.cov, w.contact));
  }
}
BENCHMARK(BM_EkfSample);

void BM_EkfPredict(benchmark::State& state) {
  Standing w;
  for (auto _ : state) {
    w.ekf.predict(Vec3(0, 0, 9.81) + w.noise(0.04), w.noise(0.004), 0.001, w.contact);
    benchmark::DoNotOptimize(w.ekf.covariance().data());
  }
}
BENCHMARK(BM_EkfPredict);

// HyQ standing (default posture, a quarter of the weight on each foot) as its sensors read it.
void BM_StateEstimatorStep(benchmark::State& state) {
  robot::RobotModel model(data_path("models/hyq/hyq.xml").string());
  robot::RobotModel truth_model(data_path("models/hyq/hyq.xml").string());
  RobotState truth;
  truth.q[2] = model.default_base_height();
  truth.q[3] = 1.0;
  truth.q.tail<kNumJoints>() = model.default_posture();
  truth_model.update(truth.q, truth.v);
  VecV gen = truth_model.bias_forces();
  for (Foot f : kFeet)
    gen -= truth_model.foot_jacobian(f).transpose() *
           Vec3(0.0, 0.0, truth_model.total_mass() * 9.81 / 4.0);
  estimation::StateEstimator est(
      estimation::StateEstimatorParams::from_config(Config::load_default()), model);
  est.reset(truth, {true, true, true, true});
  std::mt19937 rng{5};
  std::normal_distribution<double> n01;
  std::vector<estimation::SensorSample> samples(1000);
  for (auto& s : samples) {
    s.accel = Vec3(0, 0, 9.81) + 0.04 * Vec3(n01(rng), n01(rng), n01(rng));
    s.gyro = 1e-4 * Vec3(n01(rng), n01(rng), n01(rng));
    for (int j = 0; j < kNumJoints; ++j) {
      s.q[j] = truth.q[7 + j] + 1e-4 * n01(rng);
      s.qd[j] = 0.01 * n01(rng);
      s.tau[j] = gen[6 + j] + 0.5 * n01(rng);
    }
  }
  size_t k = 0;
  for (auto _ : state) {
    benchmark::DoNotOptimize(est.step(samples[k], 0.001).q.data());
    k = (k + 1) % samples.size();
  }
}
BENCHMARK(BM_StateEstimatorStep);

// One scan-to-map correction (issue bar: within the mapping budget, <= 20 ms a scan): the match
// of a full 160 x 120 scan of flat ground against a learned reference, and its addition to it.
void BM_ScanCorrection(benchmark::State& state) {
  const auto flat = terrain::TerrainSpec::load("flat");
  estimation::ScanMatcher m(estimation::ScanMatcherParams::from_config(Config::load_default()));
  std::mt19937 rng{9};
  std::normal_distribution<double> n01;
  std::vector<Vec3> scan;
  for (int i = 0; i < 120; ++i)
    for (int j = 0; j < 160; ++j)
      scan.emplace_back(0.9 + 0.005 * i, -0.4 + 0.005 * j, 0.002 * n01(rng));
  const Vec3 sensor(0.5, 0.0, 0.65), base(0.0, 0.0, 0.6);
  for (int k = 0; k < 12; ++k) m.add_to_reference(scan, sensor);
  for (auto _ : state) {
    benchmark::DoNotOptimize(m.match(scan, sensor, base, flat).dz);
    m.add_to_reference(scan, sensor);
  }
}
BENCHMARK(BM_ScanCorrection)->Unit(benchmark::kMillisecond);

}  // namespace

BENCHMARK_MAIN();
