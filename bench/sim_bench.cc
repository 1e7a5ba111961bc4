// Physics loop: one 1 kHz step of HyQ standing on the stairs scene (MuJoCo collision against
// the stair boxes + the soft-contact solve), with the stand controller's torques, and the real-
// time factor that implies (1 ms of simulated time per step).
#include <benchmark/benchmark.h>

#include "quadstep/control/stand_controller.h"
#include "quadstep/core/config.h"
#include "quadstep/core/paths.h"
#include "quadstep/robot/robot_model.h"
#include "quadstep/sim/world.h"
#include "quadstep/terrain/terrain_spec.h"

namespace {

using namespace quadstep;

void BM_PhysicsStepStandingOnStairs(benchmark::State& state) {
  const Config cfg = Config::load_default();
  const std::string xml = data_path("models/hyq/hyq.xml").string();
  const auto terrain = terrain::TerrainSpec::load("stairs");
  sim::World world(terrain, xml);
  robot::RobotModel model(xml);
  world.reset(model.default_posture());
  control::StandController ctrl(model, control::JointPdGains::from_config(cfg, "stand"));
  plan::Reference ref;
  VecJ tau;
  // Settle into contact first so the benchmark measures steady standing.
  for (int k = 0; k < 500; ++k) {
    const auto s = world.state();
    if (k % 4 == 0) ctrl.update(s, ref);
    ctrl.torques(s, tau);
    world.step(tau);
  }
  long k = 0;
  for (auto _ : state) {
    const auto s = world.state();
    if (k++ % 4 == 0) ctrl.update(s, ref);
    ctrl.torques(s, tau);
    world.step(tau);
  }
  state.counters["contacts"] = world.data()->ncon;
  // Simulated seconds per wall second.
  state.counters["real_time_factor"] = benchmark::Counter(
      static_cast<double>(state.iterations()) * world.timestep(), benchmark::Counter::kIsRate);
}
BENCHMARK(BM_PhysicsStepStandingOnStairs)->Unit(benchmark::kMicrosecond);

}  // namespace

BENCHMARK_MAIN();
