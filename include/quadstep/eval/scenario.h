#pragma once
// A scenario: one closed-loop run from names and numbers (terrain, controller, planner, goal,
// pushes), as the CLI and the closed-loop tests use it. Builds the world, the controller's own
// robot model, the controller and the reference, runs, and measures.
//
// The terrain the coupled planner plans on (`map`): "exact" hands it the TerrainSpec (ground
// truth); "sensed" builds a mapping::TerrainPipeline, puts the floor under the standing feet into
// it (mapping.loop.start_floor: the sensor never sees under the robot), scans the course from the
// standing start (mapping.loop.start_scan_time of the pan/tilt sweep) before the first plan, scans
// every mapping.loop.scan_period of simulated time during the run (before the reference source is
// asked for the next reference, so each replan sees the latest map) and hands the planner the
// sensed mapping::TerrainMap (as a mapping::PlanningMap). Unknown cells of the map cost 1
// (TerrainMap::cost), above the planner's 0.8 terrain boundary, and so does ground within
// mapping.loop.unknown_margin of one: a foothold the sensor has not seen is forbidden.
#include <functional>
#include <memory>
#include <optional>
#include <string>
#include <vector>

#include "quadstep/control/controller.h"
#include "quadstep/core/config.h"
#include "quadstep/estimation/scan_matcher.h"
#include "quadstep/eval/run_recorder.h"
#include "quadstep/mapping/map_accuracy.h"
#include "quadstep/plan/reference_source.h"
#include "quadstep/sim/runner.h"
#include "quadstep/sim/world.h"
#include "quadstep/planners/scripted_crawl.h"
#include "quadstep/robot/robot_model.h"
#include "quadstep/terrain/terrain_model.h"
#include "quadstep/terrain/terrain_spec.h"

namespace quadstep::mapping {
class TerrainPipeline;
}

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
  std::string map = "exact";  // terrain of the coupled planner: exact (TerrainSpec) | sensed
  // What the controller and the planners read (issue 25): truth (the simulator's state) | ekf
  // (the state estimator on the simulated sensors). Default: estimation.estimator.
  std::optional<std::string> estimator;
  // With estimator "ekf": false runs the estimator beside a loop that reads the truth (its errors
  // still measured): the open-loop check.
  bool estimator_drives = true;
};

// The sensed map's figures of a run (map = "sensed"; all zero otherwise).
struct MapStats {
  int start_scans = 0;  // while standing at the start, before the first plan
  int scans = 0;        // all of them, the start's included
  double mean_scan_ms = 0.0, max_scan_ms = 0.0;  // wall time of sense + insert + update
  double max_scan_correction_ms = 0.0;  // of the estimator's scan correction, within the scan
  // The map at the end against the exact terrain, in the planner's view (mapping/map_accuracy.h).
  mapping::MapComparison accuracy;
  nlohmann::json to_json() const;  // the metrics.json "map" block
};

struct ScenarioResult {
  RunMetrics metrics;
  std::string csv;
  MapStats map;
};

// The simulated robot's model error of config/sim.yaml model_error, checked (InputError naming
// the key and where its value came from).
sim::World::ModelError model_error(const Config& config);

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
  // The exact terrain (ground truth: the scene, the WBC, the scripted crawl, the metrics).
  const terrain::TerrainSpec& terrain() const { return terrain_; }
  // The terrain the coupled planner uses: the exact terrain, or the sensed map's PlanningMap.
  const terrain::TerrainModel& planning_terrain() const;
  // The mapping chain (map = "sensed"), else nullptr.
  const mapping::TerrainPipeline* pipeline() const { return pipeline_.get(); }
  MapStats map_stats() const;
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
  sim::RunOptions loop_;      // settle time, fall criteria, torque noise (config/sim.yaml)
  double log_rate_hz_ = 100.0;
  std::unique_ptr<mapping::TerrainPipeline> pipeline_;
  int start_scans_ = 0;
  // The state estimator (estimator "ekf"): the simulated sensors, the estimator and its own model.
  std::string estimator_name_ = "truth";
  std::unique_ptr<robot::RobotModel> estimator_model_;
  std::unique_ptr<sim::ProprioceptiveSensors> sensors_;
  std::unique_ptr<estimation::StateEstimator> estimator_;
  std::unique_ptr<estimation::ScanMatcher> scan_matcher_;
};

// Every parameter a closed-loop run reads, read and checked as the run would read it (the loop's,
// the controllers', the planners', the mapping chain's and the estimator's), without running
// anything: an InputError names the first bad one and where it came from. `bench` and `report`
// call it before their suites start, so that a bad value is one line and exit code 2 up front,
// not a failure of every run (issue 26 item 1).
void check_run_parameters(const Config& config);

// Scenario(options, config).run().
ScenarioResult run_scenario(const ScenarioOptions& options, const Config& config);

}  // namespace quadstep::eval
