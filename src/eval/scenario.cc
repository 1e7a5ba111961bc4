#include "quadstep/eval/scenario.h"

#include "quadstep/control/stand_controller.h"
#include "quadstep/control/whole_body_controller.h"
#include "quadstep/core/error.h"
#include "quadstep/core/math.h"
#include "quadstep/core/paths.h"
#include "quadstep/estimation/scan_matcher.h"
#include "quadstep/mapping/terrain_pipeline.h"
#include "quadstep/plan/motion_plan.h"
#include "quadstep/planners/coupled/params.h"
#include "quadstep/planners/coupled/receding_planner.h"
#include "quadstep/planners/decoupled/params.h"
#include "quadstep/planners/registry.h"
#include "quadstep/sim/runner.h"

namespace quadstep::eval {
namespace {

// No reference at all: the stand controller holds its default posture.
class HoldReference final : public sim::ReferenceSource {
 public:
  void reference(const control::RobotState&, plan::Reference& ref) override {
    ref = plan::Reference{};
  }
  bool finished(double) const override { return false; }
};

// The sensed map in the loop: scans on the pipeline's schedule (every scan_period of simulated
// time; the rays from the true base pose, the points registered with the loop's) before it asks the wrapped
// source for the reference, so a replan in that call sees the latest map; after a scan it tells
// the planner (if any) that its map changed.
class ScanningSource final : public sim::ReferenceSource {
 public:
  ScanningSource(sim::ReferenceSource& inner, mapping::TerrainPipeline& pipeline,
                 const sim::World& world, plan::PlannerSource* planner)
      : inner_(inner), pipeline_(pipeline), world_(world), planner_(planner) {}
  void reference(const control::RobotState& s, plan::Reference& ref) override {
    // The rays leave from the true pose; the points are registered with the pose the loop reads
    // (the estimate, or the truth again).
    const mapping::Pose truth = mapping::base_pose_from_q(world_.state().q);
    const mapping::Pose seen = mapping::base_pose_from_q(s.q);
    if (pipeline_.maybe_scan(world_.model(), world_.data(), truth, seen, s.t) && planner_)
      planner_->map_changed();
    inner_.reference(s, ref);
  }
  bool finished(double t) const override { return inner_.finished(t); }

 private:
  sim::ReferenceSource& inner_;
  mapping::TerrainPipeline& pipeline_;
  const sim::World& world_;
  plan::PlannerSource* planner_;
};

}  // namespace

namespace {

// The loop's parameters of config/sim.yaml, range-checked.
sim::RunOptions loop_options(const Config& cfg) {
  sim::RunOptions loop;
  loop.settle_time = cfg.get_in("sim.settle_time", 0.0, 60.0);
  loop.fall_min_base_height = cfg.get_in("sim.fall_min_base_height", 0.01, 1.0);
  loop.fall_max_tilt = cfg.get_in("sim.fall_max_tilt", 0.01, 1.57);
  loop.torque_noise = cfg.get_in("sim.torque_noise.std", 0.0, 100.0);
  loop.torque_noise_seed =
      static_cast<std::uint64_t>(cfg.get_int_in("sim.torque_noise.seed", 0, 1000000000));
  return loop;
}

// The estimator's name (estimation.estimator, or the option that gave it), checked.
std::string estimator_name(const Config& cfg, const std::optional<std::string>& option) {
  const std::string name = option.value_or(cfg.get<std::string>("estimation.estimator"));
  if (name != "truth" && name != "ekf") {
    const std::string problem = "unknown estimator '" + name + "' (choose: truth, ekf)";
    if (option) throw_input_error("--estimator", 0, "", problem);
    cfg.fail("estimation.estimator", problem);
  }
  return name;
}

}  // namespace

void check_run_parameters(const Config& cfg) {
  (void)loop_options(cfg);
  (void)cfg.get_in("sim.log_rate_hz", 1.0, 1000.0);
  const double rate = cfg.get_positive("sim.control_rate_hz");
  if (rate > 1000.0) cfg.fail("sim.control_rate_hz", "must be at most 1000 Hz (the physics rate)");
  (void)model_error(cfg);
  (void)cfg.get_in("mapping.terrain.features.friction.min", 0.0, 10.0);
  (void)control::WbcParams::from_config(cfg);
  (void)control::JointPdGains::from_config(cfg, "stand");
  (void)planners::CrawlParams::from_config(cfg);
  robot::RobotModel model(data_path(cfg.get<std::string>("sim.robot_model")).string());
  (void)planners::coupled::CoupledParams::from_config(cfg, model);
  (void)planners::coupled::StallParams::from_config(cfg);
  (void)planners::decoupled::DecoupledParams::from_config(cfg, model);
  const terrain::TerrainSpec flat = terrain::TerrainSpec::load("flat");
  (void)mapping::TerrainPipelineParams::from_config(cfg, &flat);
  (void)estimator_name(cfg, std::nullopt);
  (void)estimation::StateEstimatorParams::from_config(cfg);
  (void)sim::ProprioceptiveParams::from_config(cfg);
  (void)estimation::ScanMatcherParams::from_config(cfg);
}

sim::World::ModelError model_error(const Config& cfg) {
  sim::World::ModelError me;
  me.mass_scale = cfg.get_in("sim.model_error.mass_scale", 0.5, 2.0);
  me.payload_kg = cfg.get_in("sim.model_error.payload_kg", 0.0, 100.0);
  const auto off = cfg.get<std::vector<double>>("sim.model_error.payload_offset");
  if (off.size() != 3)
    cfg.fail("sim.model_error.payload_offset", "must be a list of 3 numbers (m)");
  for (int k = 0; k < 3; ++k) {
    if (!(std::abs(off[k]) <= 1.0))
      cfg.fail("sim.model_error.payload_offset", "every offset must be within ±1 m");
    me.payload_offset[k] = off[k];
  }
  return me;
}

Scenario::Scenario(const ScenarioOptions& opt, const Config& cfg)
    : opt_(opt), cfg_(cfg), terrain_(terrain::TerrainSpec::load(opt.terrain)) {
  terrain_.set_min_friction(cfg.get_in("mapping.terrain.features.friction.min", 0.0, 10.0));
  const std::string robot_xml = data_path(cfg.get<std::string>("sim.robot_model")).string();
  world_ = std::make_unique<sim::World>(terrain_, robot_xml);
  model_ = std::make_unique<robot::RobotModel>(robot_xml);
  // The loop's parameters, read (and range-checked) once, before any work; run() uses them.
  loop_ = loop_options(cfg);
  log_rate_hz_ = cfg.get_in("sim.log_rate_hz", 1.0, 1000.0);
  // A model error of the simulated robot only (config/sim.yaml model_error; --payload,
  // --mass-error): the controller's model_ keeps the nominal masses.
  const sim::World::ModelError me = model_error(cfg);
  if (me.mass_scale != 1.0 || me.payload_kg > 0.0) world_->apply_model_error(me);
  world_->reset(model_->default_posture());

  control_rate_hz_ = opt.control_rate_hz.value_or(cfg.get_positive("sim.control_rate_hz"));
  if (control_rate_hz_ > 1000.0 || control_rate_hz_ <= 0.0)
    throw_input_error("--wbc-rate", 0, "", "must be in (0, 1000] Hz (the physics rate is 1 kHz)");

  if (opt.controller == "stand") {
    controller_ = std::make_unique<control::StandController>(
        *model_, control::JointPdGains::from_config(cfg, "stand"));
  } else if (opt.controller == "wbc") {
    controller_ = std::make_unique<control::WholeBodyController>(
        *model_, terrain_, control::WbcParams::from_config(cfg), 1.0 / control_rate_hz_);
  } else {
    throw_input_error("--controller", 0, "",
                      "unknown controller '" + opt.controller + "' (choose: stand, wbc)");
  }
  if (opt.planner != "none" && opt.planner != "scripted" && !planners::has_planner(opt.planner)) {
    std::string known = "none, scripted";
    for (const std::string& n : planners::planner_names()) known += ", " + n;
    throw_input_error("--planner", 0, "",
                      "unknown planner '" + opt.planner + "' (choose: " + known + ")");
  }
  if (opt.planner != "none" && opt.controller != "wbc")
    throw_input_error("--planner", 0, "", "the " + opt.planner + " planner needs --controller wbc");
  if (opt.map != "exact" && opt.map != "sensed")
    throw_input_error("--map", 0, "", "unknown map '" + opt.map + "' (choose: exact, sensed)");
  // The state the loop reads: the truth, or the estimator on the simulated sensors.
  estimator_name_ = estimator_name(cfg, opt.estimator);
  if (estimator_name_ == "ekf") {
    estimator_model_ = std::make_unique<robot::RobotModel>(robot_xml);
    sensors_ = std::make_unique<sim::ProprioceptiveSensors>(
        *world_, sim::ProprioceptiveParams::from_config(cfg));
    estimator_ = std::make_unique<estimation::StateEstimator>(
        estimation::StateEstimatorParams::from_config(cfg), *estimator_model_);
    scan_matcher_ = std::make_unique<estimation::ScanMatcher>(
        estimation::ScanMatcherParams::from_config(cfg));
  }

  // The sensed map: the floor under the feet and a scan from the standing start before anything
  // plans. The robot is at rest in its start pose, so standing there for start_scan_time while
  // the pan/tilt unit sweeps is scanning the unchanged scene at the sweep's times (the physics is
  // not stepped; the run still starts at t = 0).
  if (opt.map == "sensed") {
    pipeline_ = std::make_unique<mapping::TerrainPipeline>(
        mapping::TerrainPipelineParams::from_config(cfg, &terrain_));
    const control::RobotState s = world_->state();
    const mapping::Pose base = mapping::base_pose_from_q(s.q);
    // The floor under the feet first (mapping.loop.start_floor): the sensor never sees it.
    if (pipeline_->params().start_floor) {
      FootArray<Vec3> contacts = crawl_start().feet;
      for (Vec3& c : contacts) c.z() -= model_->foot_radius();
      pipeline_->initialize_floor(contacts, base);
    }
    start_scans_ = pipeline_->scan_standing(world_->model(), world_->data(), base, s.t,
                                            pipeline_->params().start_scan_time);
  }
}

const terrain::TerrainModel& Scenario::planning_terrain() const {
  if (pipeline_) return pipeline_->planning_map();
  return terrain_;
}

MapStats Scenario::map_stats() const {
  MapStats m;
  if (!pipeline_) return m;
  m.start_scans = start_scans_;
  m.scans = pipeline_->scans();
  m.mean_scan_ms = m.scans > 0 ? pipeline_->total_scan_ms() / m.scans : 0.0;
  m.max_scan_ms = pipeline_->max_scan_ms();
  m.max_scan_correction_ms = pipeline_->max_correction_ms();
  m.accuracy = mapping::compare_maps(pipeline_->map(), terrain_, &pipeline_->planning_map());
  return m;
}

nlohmann::json MapStats::to_json() const {
  nlohmann::json j = mapping::to_json(accuracy);
  j["scans"] = scans;
  j["start_scans"] = start_scans;
  j["mean_scan_ms"] = mean_scan_ms;
  j["max_scan_ms"] = max_scan_ms;
  j["max_scan_correction_ms"] = max_scan_correction_ms;
  return j;
}

Scenario::~Scenario() = default;

planners::CrawlStart Scenario::crawl_start() {
  const control::RobotState s = world_->state();
  model_->update(s.q, s.v);
  planners::CrawlStart start;
  start.t0 = s.t;
  start.com = model_->com_position();
  start.base_rpy = matrix_to_rpy(model_->base_rotation());
  for (Foot f : kFeet) start.feet[idx(f)] = model_->foot_position(f);
  return start;
}

void Scenario::set_plan(plan::MotionPlan plan) {
  plan_ = std::move(plan);
  have_plan_ = true;
}

ScenarioResult Scenario::run(const std::function<void(const sim::StepSample&)>& observer) {
  // A terrain-aware planner by name (planners/registry.h: the coupled planner on its receding
  // horizon, the decoupled one planned at the start), on the planning terrain (exact or sensed).
  // The measured feet for its replans: forward kinematics of the loop's state on a model of its
  // own (the controller's model holds the controller's state).
  std::unique_ptr<plan::PlannerSource> planner;
  std::unique_ptr<robot::RobotModel> feet_model;
  if (!have_plan_ && planners::has_planner(opt_.planner)) {
    feet_model = std::make_unique<robot::RobotModel>(
        data_path(cfg_.get<std::string>("sim.robot_model")).string());
    robot::RobotModel* fk = feet_model.get();
    planners::PlannerContext ctx{cfg_, *model_, planning_terrain(), crawl_start(),
                                 Vec2(opt_.goal_x.value_or(terrain_.goal().x()), terrain_.goal().y()),
                                 [fk](const RobotState& s) {
                                   fk->update(s.q, s.v);
                                   FootArray<Vec3> feet;
                                   for (Foot f : kFeet) feet[idx(f)] = fk->foot_position(f);
                                   return feet;
                                 }};
    planner = planners::make_planner(opt_.planner, ctx);
  }
  // The reference: a given plan, the scripted crawl to the goal, or (WBC) standing still. The
  // scripted crawl keeps the exact terrain with either map (it is the WBC's test reference, not
  // a terrain-aware planner); so does the WBC itself (contact normals).
  if (!have_plan_ && !planner && opt_.controller == "wbc") {
    const planners::ScriptedCrawl crawl(planners::CrawlParams::from_config(cfg_));
    if (opt_.planner == "scripted") {
      const double goal = opt_.goal_x.value_or(terrain_.goal().x());
      plan_ = crawl.plan(crawl_start(), goal, terrain_);
    } else {
      plan_ = crawl.standing_plan(crawl_start(), opt_.duration);
    }
    have_plan_ = true;
  }
  HoldReference hold;
  sim::PlanReference from_plan(plan_);
  sim::ReferenceSource& chosen = planner      ? static_cast<sim::ReferenceSource&>(*planner)
                                 : have_plan_ ? static_cast<sim::ReferenceSource&>(from_plan)
                                              : hold;
  sim::ReferenceSource& wrapped = wrap_ ? wrap_(chosen) : chosen;
  // Outermost, so a test's wrapper still receives the planner's own source.
  std::unique_ptr<ScanningSource> scanning;
  if (pipeline_)
    scanning = std::make_unique<ScanningSource>(wrapped, *pipeline_, *world_, planner.get());
  sim::ReferenceSource& source = scanning ? *scanning : wrapped;

  sim::RunOptions run = loop_;
  run.duration = opt_.duration;
  run.control_rate_hz = control_rate_hz_;
  run.pushes = opt_.pushes;
  run.stop_when_finished = opt_.planner != "none";

  // The scan-to-map correction of the estimate (estimation.scan_correction), on the sensed map:
  // each scan matched against the map before it is inserted, while the estimate drives the loop.
  if (pipeline_ && estimator_ && opt_.estimator_drives && scan_matcher_->params().enabled) {
    pipeline_->set_scan_correction([this](const mapping::PointCloud& cloud,
                                          const mapping::Pose& base) -> Vec3 {
      const estimation::ScanMatch m =
          scan_matcher_->match(cloud.points, cloud.origin, base.position, pipeline_->map());
      const double dz = m.ok ? estimator_->correct_height(m.dz, m.variance) : 0.0;
      // The reference learns the scan as it will be registered (shifted by the correction).
      scan_matcher_->add_to_reference(cloud.points, cloud.origin);
      return Vec3(0.0, 0.0, dz);
    });
  }
  RunRecorder recorder(*world_, opt_.log ? log_rate_hz_ : 0.0, estimator_ != nullptr);
  sim::Runner runner(*world_, *controller_, source);
  runner.set_estimator(sensors_.get(), estimator_.get(), opt_.estimator_drives);
  const sim::RunSummary summary = runner.run(run, [&](const sim::StepSample& s) {
    recorder.observe(s);
    if (observer) observer(s);
  });
  ScenarioResult out;
  out.metrics = recorder.finish(summary, controller_->stats());
  if (sensors_) {
    const auto v3 = [](const Vec3& v) { return nlohmann::json::array({v.x(), v.y(), v.z()}); };
    out.metrics.estimation["gyro_bias"]["true"] = v3(sensors_->gyro_bias());
    out.metrics.estimation["accel_bias"]["true"] = v3(sensors_->accel_bias());
  }
  out.metrics.terrain = terrain_.name();
  out.metrics.controller = controller_->name();
  out.metrics.planner = opt_.planner;
  out.csv = recorder.csv();
  out.map = map_stats();
  if (pipeline_) out.metrics.map = out.map.to_json();
  return out;
}

ScenarioResult run_scenario(const ScenarioOptions& options, const Config& config) {
  Scenario s(options, config);
  return s.run();
}

}  // namespace quadstep::eval
