#include "quadstep/planners/coupled/params.h"

#include <algorithm>
#include <limits>
#include <string>

#include "quadstep/core/error.h"

namespace quadstep::planners::coupled {
namespace {

SoftConstraint soft(const Config& cfg, const std::string& key) {
  return {cfg.get_positive(key + ".weight"), cfg.get<double>(key + ".offset")};
}

}  // namespace

CoupledParams CoupledParams::from_config(const Config& cfg, robot::RobotModel& model) {
  CoupledParams p;
  p.preview = PreviewParams::from_config(cfg, model);
  const std::string c = "coupled.cost.";
  p.cost.velocity = cfg.get<double>(c + "velocity_weight");
  p.cost.terrain = cfg.get<double>(c + "terrain_weight");
  p.cost.cot = cfg.get<double>(c + "cot_weight");
  p.cost.cop = soft(cfg, c + "cop_constraint");
  p.cost.model = soft(cfg, c + "model_constraint");
  p.cost.terrain_boundary = soft(cfg, c + "terrain_constraint");
  p.cost.reach = soft(cfg, c + "reach_constraint");
  p.cost.terrain_threshold = cfg.get_positive(c + "terrain_constraint.threshold");
  p.cost.max_pendulum_length = cfg.get_positive(c + "model_constraint.max_length");
  p.cost.max_lean = cfg.get_positive(c + "model_constraint.max_lean");
  const auto reach = cfg.get_list(c + "reach_constraint.box", 2);
  p.cost.reach_box = Vec2(reach[0], reach[1]);
  p.cost.hfe_margin = cfg.get<double>(c + "reach_constraint.hfe_margin");
  p.cost.swing_hfe_margin = cfg.get<double>(c + "reach_constraint.swing_hfe_margin");
  p.cost.max_swing_vertical_speed =
      cfg.get_in(c + "reach_constraint.max_swing_vertical_speed", 0.0,
                 std::numeric_limits<double>::infinity());
  p.cost.shin_length = cfg.get_positive(c + "shin_constraint.length");
  p.cost.shin_step = cfg.get_positive(c + "shin_constraint.step");
  p.cost.shin_clearance = cfg.get_positive(c + "shin_constraint.clearance");
  p.cost.shin_samples = std::max(1, cfg.get<int>(c + "shin_constraint.samples"));
  p.cost.footprint = cfg.get<double>(c + "terrain_constraint.footprint");
  p.cost.distance_gain = cfg.get<double>(c + "terrain_constraint.distance_gain");
  if (p.cost.distance_gain < 0.0)
    cfg.fail(c + "terrain_constraint.distance_gain", "must be >= 0");
  const std::string s = "coupled.solver.";
  // Population sizes and generation caps: CMA-ES needs a few samples and at least one parent
  // (μ = ⌊λ·parent_fraction⌋), and the bounds keep a typo from asking for hours or gigabytes
  // (the authors' λ was 1850).
  p.solver.lambda = static_cast<int>(cfg.get_int_in(s + "lambda", 4, 10000));
  p.solver.lambda_retry = static_cast<int>(cfg.get_int_in(s + "lambda_retry", 4, 10000));
  p.solver.parent_fraction = cfg.get_positive(s + "parent_fraction");
  if (p.solver.parent_fraction > 1.0)
    cfg.fail(s + "parent_fraction",
                      "must be in (0, 1]");
  p.solver.sigma_warm = cfg.get_positive(s + "sigma_warm");
  p.solver.sigma_cold = cfg.get_positive(s + "sigma_cold");
  if (std::floor(p.solver.lambda * p.solver.parent_fraction) < 1.0)
    cfg.fail(s + "parent_fraction", "leaves no parent: lambda x parent_fraction < 1");
  p.solver.max_generations = cfg.get_int_in(s + "max_generations", 1, 100000);
  p.solver.max_generations_retry = cfg.get_int_in(s + "max_generations_retry", 1, 100000);
  p.solver.retry_restarts = static_cast<int>(cfg.get_int_in(s + "retry_restarts", 0, 100));
  p.solver.seed = cfg.get<std::uint64_t>(s + "seed");
  p.solver.min_eigen_gap = cfg.get<long>(s + "min_eigen_gap");
  p.solver.f_tolerance = cfg.get_positive(s + "f_tolerance");
  p.solver.stagnation_generations = cfg.get<long>(s + "stagnation_generations");
  p.solver.stagnation_generations_retry = cfg.get<long>(s + "stagnation_generations_retry");
  p.solver.stagnation_tolerance = cfg.get_positive(s + "stagnation_tolerance");
  p.solver.carry_covariance = cfg.get<bool>(s + "carry_covariance");
  p.solver.bound_evaluations = cfg.get<bool>(s + "bound_evaluations");
  p.solver.forward_margin = cfg.get<double>(s + "forward_margin");
  p.solver.forward_skip_lead = cfg.get<double>(s + "forward_skip_lead");
  p.solver.retry_polish = cfg.get<bool>(s + "retry_polish");
  p.solver.retry_repair = cfg.get<bool>(s + "retry_repair");
  p.solver.repair_extent = cfg.get_positive(s + "repair_extent");
  const std::string h = "coupled.horizon.";
  p.speed = cfg.get_positive(h + "speed");
  p.approach_time = cfg.get_positive(h + "approach_time");
  p.goal_tolerance = cfg.get_positive(h + "goal_tolerance");
  p.stop_duration = cfg.get_positive(h + "stop_duration");
  p.hold_duration = cfg.get_positive(h + "hold_duration");
  p.max_holds = cfg.get<int>(h + "max_holds");
  p.max_course_time = cfg.get_positive(h + "max_course_time");
  p.commit_phases = std::max(1, cfg.get<int>(h + "commit_phases"));
  p.launch_duration = cfg.get_positive(h + "launch_duration");
  p.max_speed_correction = cfg.get<double>(h + "max_speed_correction");
  if (p.max_speed_correction < 0.0 || p.max_speed_correction >= 1.0)
    cfg.fail(h + "max_speed_correction",
                      "must be in [0, 1)");
  return p;
}

}  // namespace quadstep::planners::coupled
