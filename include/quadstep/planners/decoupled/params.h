#pragma once
// The decoupled planner's parameters (config/decoupled.yaml; paper Sec. II-A and its refs [1, 2],
// Sec. VI-A): the body lattice and its edge cost, the heuristic and goal region, the ARA*
// schedule, the foothold selection, the CoM QP and the pre-configured phase durations.
#include <array>
#include <string>
#include <vector>

#include "quadstep/core/config.h"
#include "quadstep/core/types.h"
#include "quadstep/optim/ara_star.h"
#include "quadstep/planners/common/foothold_checks.h"
#include "quadstep/planners/preview/preview_model.h"

namespace quadstep::robot {
class RobotModel;
}

namespace quadstep::planners::decoupled {

// A body action of the lattice, in the body frame (authors' BodyMotorPrimitives).
struct Primitive {
  double dx = 0.0, dy = 0.0, dyaw = 0.0;
  double cost = 0.0;
};

struct LatticeParams {
  double resolution_xy = 0.04;
  double resolution_yaw = 0.015707963267948967;  // π/200
  std::vector<Primitive> primitives;
  // Edge cost: per-leg window around the nominal stance foot (base frame, |x|, |y|).
  Vec2 nominal_stance{0.36, 0.32};
  Vec2 window_x{-0.225, 0.225};
  Vec2 window_y{-0.085, 0.15};  // inward, outward (left legs)
  double window_resolution = 0.04;
  double window_yaw_bucket = 0.05;  // rad: windows rotated by yaws this close share a cost
  int cheapest = 10;
  double unknown_cost = 0.5;
  double terrain_weight = 1.0;
  // A leg window without a single known cell below the foothold threshold adds this (per leg).
  double no_foothold_cost = 10.0;
  double foothold_threshold = 0.8;  // = FootholdParams::terrain_threshold
  double leg_collision_weight = 2.0, leg_collision_clearance = 0.04, leg_collision_max = 0.2;
  Vec2 leg_workspace{0.15, 0.125};
  double leg_workspace_resolution = 0.04;
  double orientation_weight = 2.0, orientation_flat = 0.0174533, orientation_max = 0.523599;
  double raster_resolution = 0.02, raster_margin = 1.5;
  // Heuristic and goal region.
  bool authors_heuristic = false;
  double authors_xy = 5.0, authors_yaw = 2.5, authors_uncertainty = 1.15, authors_offset = 0.1;
  double goal_xy_tolerance = 0.1, goal_yaw_tolerance = 0.1;
};

struct FootholdParams {
  std::array<Foot, 4> order{Foot::LF, Foot::RH, Foot::RF, Foot::LH};
  Vec2 region_x{-0.10, 0.10};
  Vec2 region_y{-0.085, 0.15};  // inward, outward (left legs)
  double resolution = 0.02;
  double terrain_threshold = 0.8;
  double margin = 0.02;
  double terrain_spread = 0.0;
  double min_step = 0.06;
  Vec2 reach{0.30, 0.20};
  double stable_inradius = 0.15, unstable_inradius = 0.12;
  double weight_terrain = 1.0, weight_triangle = 1.0, weight_leg_collision = 5.0,
         weight_posture = 0.2;
  double leg_collision_clearance = 0.04, leg_collision_max = 0.2;
  Vec2 leg_workspace{0.15, 0.125};
  ShinCheck shin{0.15, 0.06};
  // The shin in stance (ours): at the body's poses at touch-down and at the next lift-off, the
  // shin (foot → knee, the knee from the trunk on the support plane) stays `shin_clearance`
  // above the terrain at `shin_samples` points.
  double shin_clearance = 0.03;
  int shin_samples = 8;
  // Fractions of the swing at which the shin of the foot coming down is checked.
  std::vector<double> swing_shin_fractions{0.7, 0.85};
};

struct ComParams {
  double body_height = 0.58;
  double gravity = preview::kGravity;
  double stability_margin = 0.1;
  int samples = 8, max_samples = 32;
  double extra_margin = 0.003;
  double verify_dt = 0.002;
  double weight_acceleration = 1.0, weight_tracking = 1.0, regularization = 1e-9;
  double weight_final = 1000.0;  // tracking of the goal at the plan's last instant, 1/m²
  int window_phases = 8, commit_phases = 4;
  double retry_stretch = 1.5;
  int max_retries = 2;
};

struct TimingParams {
  double swing = 0.6, four_leg = 0.35, launch = 1.0, stop = 1.2;
};

struct DecoupledParams {
  LatticeParams lattice;
  optim::AraStarOptions search;
  FootholdParams footholds;
  ComParams com;
  TimingParams timing;
  // Trunk height/attitude (4)-(7), swings and the robot's kinematic data (stance frame relative
  // to the CoM, hips, leg length), shared with the coupled planner's preview model.
  preview::PreviewParams preview;
  double replan_foothold_error = 0.04;
  int replan_frontier_steps = 4;  // a plan short of the goal is extended this many steps before its end

  // config/decoupled.yaml (+ the robot's kinematic data through coupled.preview's model part;
  // the decoupled keys override body height, margin, step height and clearance).
  static DecoupledParams from_config(const Config& cfg, robot::RobotModel& model);
  // Defaults without a robot model (tests on hand-made terrain): the authors' primitive set and
  // the PreviewParams defaults.
  static DecoupledParams defaults();
};

// The authors' primitive set (reference/decoupled-planner.md), as config/decoupled.yaml lists it.
std::vector<Primitive> authors_primitives();

}  // namespace quadstep::planners::decoupled
