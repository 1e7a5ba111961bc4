// The WBC tick, the hot path of the controller: RobotModel update (M, h, Jacobians, J̇v) + QP
// build + QP solve + torques (33), on states near standing with 4 and 3 stance feet. Reports
// the median and the 99th percentile over the iterations, in µs (the 1 kHz budget is 1000 µs;
// the target is median ≤ 50 µs, p99 ≤ 200 µs).
#include <benchmark/benchmark.h>

#include <algorithm>
#include <chrono>
#include <vector>

#include "quadstep/control/whole_body_controller.h"
#include "quadstep/core/config.h"
#include "quadstep/core/paths.h"
#include "quadstep/terrain/terrain_spec.h"

namespace {

using namespace quadstep;

void BM_WbcTick(benchmark::State& state) {
  const int stance_feet = static_cast<int>(state.range(0));
  const Config cfg = Config::load_default();
  robot::RobotModel model(data_path("models/hyq/hyq.xml").string());
  const auto terrain = terrain::TerrainSpec::load("flat");
  control::WholeBodyController wbc(model, terrain, control::WbcParams::from_config(cfg), 0.001);

  // A pool of perturbed standing states, so consecutive ticks differ as in closed loop.
  control::RobotState s0;
  s0.q[2] = model.default_base_height();
  s0.q[3] = 1.0;
  s0.q.tail<kNumJoints>() = model.default_posture();
  model.update(s0.q, s0.v);
  plan::Reference ref;
  ref.phase_index = 0;
  ref.com_pos = model.com_position();
  for (Foot f : kFeet) ref.foot_pos[idx(f)] = model.foot_position(f);
  for (int i = stance_feet; i < kNumLegs; ++i) ref.in_contact[i] = false;
  std::vector<control::RobotState> pool(64, s0);
  srand(1);
  for (auto& s : pool) {
    s.q.tail<kNumJoints>() += VecJ::Random() * 0.01;
    s.v = VecV::Random() * 0.05;
  }
  std::vector<double> us;
  us.reserve(1 << 20);
  VecJ tau;
  size_t k = 0;
  for (auto _ : state) {
    const auto& s = pool[k++ % pool.size()];
    const auto t0 = std::chrono::steady_clock::now();
    wbc.update(s, ref);
    wbc.torques(s, tau);
    const auto t1 = std::chrono::steady_clock::now();
    benchmark::DoNotOptimize(tau.data());
    if (us.size() < us.capacity()) us.push_back(std::chrono::duration<double, std::micro>(t1 - t0).count());
  }
  std::sort(us.begin(), us.end());
  state.counters["median_us"] = us[us.size() / 2];
  state.counters["p99_us"] = us[us.size() * 99 / 100];
  state.counters["qp_failures"] = static_cast<double>(wbc.stats().failures);
}
BENCHMARK(BM_WbcTick)->Arg(4)->Arg(3)->Unit(benchmark::kMicrosecond);

}  // namespace

BENCHMARK_MAIN();
