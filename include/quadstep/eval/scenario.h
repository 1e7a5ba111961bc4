#pragma once
// A scenario: one closed-loop run from names and numbers (terrain, controller, planner, goal,
// pushes), as the CLI and the closed-loop tests use it. Builds the world, the controller's own
// robot model, the controller and the reference, runs, and measures.
#include <functional>
#include <memory>
#include <optional>
#include <string>
#include <vector>

#include "quadstep/control/controller.h"
#include "quadstep/core/config.h"
#include "quadstep/eval/run_recorder.h"
#include "quadstep/plan/reference_source.h"
#include "quadstep/planners/scripted_crawl.h"
#include "quadstep/robot/robot_model.h"
#include "quadstep/terrain/terrain_spec.h"

namespace quadstep::eval {

struct ScenarioOptions {
  std::string terrain = "flat";      // built-in name or YAML path
  std::string controller = "stand";  // stand | wbc
  std::string planner = "none";      // none (stand still) | scripted (crawl) | coupled (Sec. IV)
  double duration = 5.0;             // s, upper bound of simulated time
  std::optional<double> goal_x;      // m, world x the planner walks to (default: terrain goal)
  std::optional<double> control_rate_hz;  // default: sim.control_rate_hz
  std::vector<sim::Push> pushes;
  bool log = true;
};

struct ScenarioResult {
  RunMetrics metrics;
  std::string csv;
};

class Scenario {
 public:
  // Loads the terrain and the robot, places the robot at the start and builds the controller.
  // Throws InputError on a bad name or value.
  Scenario(const ScenarioOptions& options, const Config& config);
  ~Scenario();

  // Where a plan made now would start (CoM, attitude, feet, time) — for hand-made plans.
  planners::CrawlStart crawl_start();
  // Replaces the planner's reference by a fixed plan (tests: sinusoids, pushes while standing).
  void set_plan(plan::MotionPlan plan);
  // Wraps the reference source the run will use (tests: fault injection). `wrap` receives the
  // source chosen by the options and returns the one to run with; it must outlive run().
  using SourceWrapper = std::function<plan::ReferenceSource&(plan::ReferenceSource&)>;
  void set_source_wrapper(SourceWrapper wrap) { wrap_ = std::move(wrap); }
  // Runs to the end of the plan (+ settle time) or the duration. `observer` (optional) sees
  // every step after the recorder (tests and debugging).
  ScenarioResult run(const std::function<void(const sim::StepSample&)>& observer = {});

  sim::World& world() { return *world_; }
  robot::RobotModel& model() { return *model_; }
  control::Controller& controller() { return *controller_; }
  const terrain::TerrainSpec& terrain() const { return terrain_; }
  const plan::MotionPlan& plan() const { return plan_; }

 private:
  ScenarioOptions opt_;
  const Config& cfg_;
  terrain::TerrainSpec terrain_;
  std::unique_ptr<sim::World> world_;
  std::unique_ptr<robot::RobotModel> model_;
  std::unique_ptr<control::Controller> controller_;
  plan::MotionPlan plan_;
  bool have_plan_ = false;
  SourceWrapper wrap_;
  double control_rate_hz_ = 250.0;
};

// Scenario(options, config).run().
ScenarioResult run_scenario(const ScenarioOptions& options, const Config& config);

}  // namespace quadstep::eval
