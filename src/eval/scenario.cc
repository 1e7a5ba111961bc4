#include "quadstep/eval/scenario.h"

#include <memory>

#include "quadstep/control/stand_controller.h"
#include "quadstep/core/error.h"
#include "quadstep/core/paths.h"
#include "quadstep/plan/motion_plan.h"
#include "quadstep/robot/robot_model.h"
#include "quadstep/sim/runner.h"
#include "quadstep/terrain/terrain_spec.h"

namespace quadstep::eval {
namespace {

// Holds the current pose: the reference of a robot that stands still where it started.
class HoldReference final : public sim::ReferenceSource {
 public:
  void reference(const control::RobotState&, plan::Reference& ref) override { ref = plan::Reference{}; }
  bool finished(double) const override { return false; }
};

}  // namespace

ScenarioResult run_scenario(const ScenarioOptions& opt, const Config& cfg) {
  const terrain::TerrainSpec terrain = terrain::TerrainSpec::load(opt.terrain);
  const std::string robot_xml = data_path(cfg.get<std::string>("sim.robot_model")).string();
  sim::World world(terrain, robot_xml);
  robot::RobotModel model(robot_xml);
  world.reset(model.default_posture());

  std::unique_ptr<control::Controller> controller;
  if (opt.controller == "stand") {
    controller = std::make_unique<control::StandController>(
        model, control::JointPdGains::from_config(cfg, "stand"));
  } else {
    throw_input_error("--controller", 0, "", "unknown controller '" + opt.controller +
                                                 "' (choose: stand)");
  }

  std::unique_ptr<sim::ReferenceSource> source;
  if (opt.planner == "none") {
    source = std::make_unique<HoldReference>();
  } else {
    throw_input_error("--planner", 0, "", "unknown planner '" + opt.planner + "' (choose: none)");
  }

  sim::RunOptions run;
  run.duration = opt.duration;
  run.control_rate_hz = opt.control_rate_hz.value_or(cfg.get_positive("sim.control_rate_hz"));
  if (run.control_rate_hz > 1000.0)
    throw_input_error("--wbc-rate", 0, "", "at most 1000 Hz (the physics rate)");
  run.settle_time = cfg.get<double>("sim.settle_time");
  run.fall_min_base_height = cfg.get<double>("sim.fall_min_base_height");
  run.fall_max_tilt = cfg.get_positive("sim.fall_max_tilt");
  run.pushes = opt.pushes;
  run.stop_when_finished = opt.planner != "none";

  RunRecorder recorder(world, opt.log ? cfg.get<double>("sim.log_rate_hz") : 0.0);
  sim::Runner runner(world, *controller, *source);
  const sim::RunSummary summary =
      runner.run(run, [&](const sim::StepSample& s) { recorder.observe(s); });
  ScenarioResult out;
  out.metrics = recorder.finish(summary, controller->stats());
  out.metrics.terrain = terrain.name();
  out.metrics.controller = controller->name();
  out.metrics.planner = opt.planner;
  out.csv = recorder.csv();
  return out;
}

}  // namespace quadstep::eval
