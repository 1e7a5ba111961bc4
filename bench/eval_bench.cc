// The run recorder's step (eval::RunRecorder::observe, every 1 kHz physics step of every run):
// tracking, torque and contact checks, the joint work of the cost of transport, touch-downs and
// lift-offs, the executed phases of (11); without a log and with log.csv at the default
// 100 Hz (sim.log_rate_hz). HyQ standing on the stepping stones after settling into contact.
#include <benchmark/benchmark.h>

#include "quadstep/control/stand_controller.h"
#include "quadstep/core/config.h"
#include "quadstep/core/paths.h"
#include "quadstep/eval/run_recorder.h"
#include "quadstep/robot/robot_model.h"
#include "quadstep/sim/world.h"
#include "quadstep/terrain/terrain_spec.h"

namespace {

using namespace quadstep;

void BM_RecorderObserve(benchmark::State& state) {
  const Config cfg = Config::load_default();
  const std::string xml = data_path("models/hyq/hyq.xml").string();
  const auto terrain = terrain::TerrainSpec::load("stepping_stones");
  sim::World world(terrain, xml);
  robot::RobotModel model(xml);
  world.reset(model.default_posture());
  control::StandController ctrl(model, control::JointPdGains::from_config(cfg, "stand"));
  plan::Reference ref;
  VecJ tau;
  for (int k = 0; k < 500; ++k) {
    const auto s = world.state();
    if (k % 4 == 0) ctrl.update(s, ref);
    ctrl.torques(s, tau);
    world.step(tau);
  }
  const double log_rate = state.range(0) ? cfg.get<double>("sim.log_rate_hz") : 0.0;
  eval::RunRecorder recorder(world, log_rate);
  control::RobotState s = world.state();
  ref.phase_index = 0;
  long k = 0;
  for (auto _ : state) {
    // Simulated time advances 1 ms per call, so the log writes its rows at its rate.
    s.t += 1e-3;
    ref.phase_index = static_cast<int>(++k / 500);
    const sim::StepSample sample{s, ref, tau, world, false};
    recorder.observe(sample);
  }
  benchmark::DoNotOptimize(recorder.csv().size());
}
BENCHMARK(BM_RecorderObserve)->Arg(0)->Arg(1)->ArgName("log");

}  // namespace

BENCHMARK_MAIN();
