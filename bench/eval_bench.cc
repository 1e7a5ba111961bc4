// The run recorder's step (eval::RunRecorder::observe, every 1 kHz physics step of every run):
// tracking, torque and contact checks, the joint work of the cost of transport, touch-downs and
// lift-offs, the executed phases of (11); without a log and with log.csv at the default
// 100 Hz (sim.log_rate_hz). HyQ in its default posture on the stepping stones' start platform.
#include <benchmark/benchmark.h>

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
  const std::string xml = data_path(cfg.get<std::string>("sim.robot_model")).string();
  const auto terrain =
      terrain::TerrainSpec::load("stepping_stones");  // the world keeps a reference
  sim::World world(terrain, xml);
  world.reset(robot::RobotModel(xml).default_posture());
  // One step, so the feet's contacts are solved (the recorder checks their cones and slip).
  VecJ tau = VecJ::Zero();
  world.step(tau);
  plan::Reference ref;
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
