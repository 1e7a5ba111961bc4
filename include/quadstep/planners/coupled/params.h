#pragma once
// The coupled planner's parameters (config/coupled.yaml): the cost (9)-(14) and its soft
// constraints, the CMA-ES runs of a cycle, and the receding horizon.
#include <cstdint>

#include "quadstep/core/config.h"
#include "quadstep/planners/common/foothold_checks.h"
#include "quadstep/planners/preview/preview_model.h"

namespace quadstep::planners::coupled {

using preview::PreviewParams;
using preview::PreviewStart;

// The authors' soft constraint (Constraint::computeSoft): weight·‖violation‖₂ + offset, the
// offset added once when any bound is violated.
struct SoftConstraint {
  double weight = 1.0e4;
  double offset = 1.0e3;
  double cost(double violation_norm) const {
    return violation_norm > 0.0 ? weight * violation_norm + offset : 0.0;
  }
};
struct CostParams {
  // Weights of (9): velocity (10), terrain (12), CoM energy / MCoT (11) — Sec. VI-A 300/30/10.
  double velocity = 300.0;
  double terrain = 30.0;
  double cot = 10.0;
  // Soft constraints: CoP in the support polygon shrunk by r (13), preview-model pendulum (14),
  // terrain boundary at `terrain_threshold` of the maximum cost (Sec. VI-A), leg reach (ours).
  SoftConstraint cop;
  SoftConstraint model;
  SoftConstraint terrain_boundary{1.0e3, 5.0e2};
  SoftConstraint reach;
  double terrain_threshold = 0.8;
  // A foothold above the threshold also violates by distance_gain × its distance to the nearest
  // cheap cell (ours, 1/m): the direction out of a forbidden band or gap.
  double distance_gain = 1.0;
  // A foothold's terrain cost is the highest at its centre and ±footprint in x and y, m (ours).
  double footprint = 0.0;
  double max_pendulum_length = 0.65;  // ‖x − p‖ upper bound (14), m
  double max_lean = 0.25;             // atan(|x − p|_xy / h) per axis (14), rad
  Vec2 reach_box{0.30, 0.20};         // stance foot offset from its stance-frame point, m
  // Every foot's HFE, from the knee below, at least this far inside its joint range at every
  // phase end, rad (ours; a reach violation of thigh_length·sin(excess) m).
  double hfe_margin = 0.1;
  // The same for the swing leg along its path (at fractions of the swing), rad (ours).
  double swing_hfe_margin = 0.0;
  // Peak vertical speed of a swing foot's path, m/s (ours, issue 27; 0 = no bound).
  double max_swing_vertical_speed = 0.0;
  // Shin keep-out (ours): HyQ's hind knees point forward and its front knees backward, so a
  // hind foot just before a step up (a front foot just after a step down) puts its shin on the
  // edge. Two checks, both terrain_boundary violations:
  //  - at touch-down: within `shin_length` ahead of a hind foothold (behind a front one) the
  //    terrain rises at most `shin_step` above it (tuned in closed loop on the pallet/stairs);
  //  - at every phase end, for every foot: the shin (foot → knee, PreviewParams::knee with the
  //    hip from the predicted trunk pose) sampled at `shin_samples` points, an edge between two
  //    located by bisection, stays `shin_clearance` above the terrain (vertically over the
  //    foot's own ground, across the shin over a raised edge; a stretched hind leg has its knee
  //    0.3 m ahead).
  double shin_length = 0.15;
  double shin_step = 0.06;
  double shin_clearance = 0.03;
  int shin_samples = 3;
  // The touch-down part, as the shared check (planners/common/foothold_checks.h) takes it.
  ShinCheck touchdown_shin() const { return {shin_length, shin_step}; }
};

struct SolverParams {
  int lambda = 24;
  int lambda_retry = 48;  // λ0 of the cold retries (IPOP doubles it at each restart)
  double parent_fraction = 0.5;  // μ/λ of every run (optim::CmaEsOptions::parent_fraction)
  double sigma_warm = 1.0;  // scaled space [0, 10] per variable (linScalingStrategy)
  double sigma_cold = 3.0;
  long max_generations = 120;
  long max_generations_retry = 400;
  int retry_restarts = 2;     // IPOP restarts of the retry
  long min_eigen_gap = 0;     // generations between eigendecompositions of C (0 = Hansen's rule)
  double f_tolerance = 1e-9;  // TolFun of optim::CmaEsOptions (cost units)
  // Stop a run once feasible (best cost below the smallest soft-constraint offset) and its best
  // improved by at most stagnation_tolerance (relative) over this many generations (0 = off).
  long stagnation_generations = 0;
  long stagnation_generations_retry = 0;
  double stagnation_tolerance = 1e-2;
  // Warm start with the covariance shape the previous cycle's warm run learned (ours; see
  // CoupledPlanner::optimize). Off: every warm run starts from the identity.
  bool carry_covariance = true;
  // The forward run (CoupledPlanner::optimize) replaces the warm solution when its new footholds
  // advance further by forward_margin in total (m); it is skipped when the warm solution is
  // feasible and advances at least forward_skip_lead beyond the forward seed already (ours).
  double forward_margin = 0.05;
  double forward_skip_lead = 0.05;
  // A cold retry stops at its first feasible sample and a warm run polishes from there (ours;
  // CoupledPlanner::retry). Off: the retry runs to its stagnation stop or generation cap.
  bool retry_polish = false;
  // Before a cold retry, every touch-down of the infeasible solution above half the terrain
  // threshold, or failing the touch-down shin check, moves to the nearest cheap cell of its
  // foothold region clear of that check and a warm run starts there; the cold search runs only
  // if that ends infeasible (ours; CoupledPlanner::retry).
  bool retry_repair = true;
  double repair_extent = 1.0;  // the repair's search box around the region's centre, in regions
  // Branch and bound over each generation (ours; PreviewProblem::bound_batch/complete_batch): the
  // candidates outside the μ best end at their cost bounds; CMA-ES reads only those μ.
  bool bound_evaluations = true;
  std::uint64_t seed = 1;
};

struct CoupledParams {
  PreviewParams preview;
  CostParams cost;
  SolverParams solver;
  double speed = 0.1;          // commanded speed towards the goal, m/s
  double approach_time = 2.0;  // command = (goal − CoM)/approach_time, capped at speed, s
  // Stop when the predicted CoM is this close to the goal, or this close to the goal's line
  // across the course (the start → goal direction): the crawl sways the CoM sideways, m.
  double goal_tolerance = 0.05;
  double stop_duration = 1.5;    // final four-foot phase to rest at the goal, s
  double hold_duration = 0.8;    // four-foot rest phase after an infeasible cycle, s
  int max_holds = 3;             // consecutive holds before giving up
  double max_course_time = 120;  // s of planned time before giving up
  int commit_phases = 1;         // phases committed per optimization (receding horizon)
  double launch_duration = 1.0;  // four-foot launch phase from rest, s
  // Command feedback (ours): at cruise, the speed handed to (10) is the commanded speed times the
  // ratio of the planner's command to the committed CoM speed over the last committed cycle,
  // within [1 − max_speed_correction, 1 + max_speed_correction] of it (0 = off).
  double max_speed_correction = 0.0;
  // config/coupled.yaml and the robot's kinematic data (updates `model` at its default posture).
  static CoupledParams from_config(const Config& cfg, robot::RobotModel& model);
};

}  // namespace quadstep::planners::coupled
