// RobotModel::update() is on the WBC tick's hot path; the physics step of the robot alone is
// the reference it is compared with.
#include <benchmark/benchmark.h>

#include <random>

#include "quadstep/core/paths.h"
#include "quadstep/robot/robot_model.h"

namespace {

using quadstep::Foot;
using quadstep::robot::RobotModel;

const std::string& model_path() {
  static const std::string path = quadstep::data_path("models/hyq/hyq.xml").string();
  return path;
}

// A standing state with small velocities, so every term of update() is exercised.
void standing_state(const RobotModel& rm, quadstep::VecQ& q, quadstep::VecV& v) {
  q.setZero();
  q[2] = rm.default_base_height();
  q[3] = 1.0;
  q.tail<quadstep::kNumJoints>() = rm.default_posture();
  std::mt19937 rng(1);
  std::uniform_real_distribution<double> u(-0.5, 0.5);
  for (int i = 0; i < quadstep::kNv; ++i) v[i] = u(rng);
}

void BM_RobotModelUpdate(benchmark::State& state) {
  RobotModel rm(model_path());
  quadstep::VecQ q;
  quadstep::VecV v;
  standing_state(rm, q, v);
  for (auto _ : state) {
    rm.update(q, v);
    benchmark::DoNotOptimize(rm.mass_matrix().data());
    q[7] += 1e-9;  // keep the input changing
  }
}
BENCHMARK(BM_RobotModelUpdate);

void BM_LegIk(benchmark::State& state) {
  RobotModel rm(model_path());
  quadstep::Vec3 target = rm.default_foot_in_base(Foot::LF);
  quadstep::Vec3 q = rm.default_posture().head<3>();
  for (auto _ : state) {
    benchmark::DoNotOptimize(rm.leg_ik(Foot::LF, target, q));
    target.x() += 1e-9;
  }
}
BENCHMARK(BM_LegIk);

// One mj_step of the robot model alone (no terrain: the robot falls freely, reset every
// second of simulated time, so joint-limit constraints stay rare).
void BM_MjStepRobotOnly(benchmark::State& state) {
  RobotModel rm(model_path());
  const mjModel* m = rm.mj_model();
  mjData* d = mj_makeData(m);
  const int key = mj_name2id(m, mjOBJ_KEY, "stand");
  mj_resetDataKeyframe(m, d, key);
  int n = 0;
  for (auto _ : state) {
    mj_step(m, d);
    if (++n == 1000) {
      n = 0;
      mj_resetDataKeyframe(m, d, key);
    }
  }
  mj_deleteData(d);
}
BENCHMARK(BM_MjStepRobotOnly);

}  // namespace

BENCHMARK_MAIN();
