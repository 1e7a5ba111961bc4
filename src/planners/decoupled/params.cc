#include "quadstep/planners/decoupled/params.h"

#include <algorithm>
#include <cmath>

#include "quadstep/core/error.h"
#include "quadstep/robot/robot_model.h"

namespace quadstep::planners::decoupled {
namespace {

void add_forward(std::vector<Primitive>& out, const std::vector<double>& steps, double cost) {
  for (double d : steps) {
    out.push_back({d, 0.0, 0.0, cost});
    out.push_back({-d, 0.0, 0.0, cost});
  }
}
void add_lateral(std::vector<Primitive>& out, const std::vector<double>& steps, double cost) {
  for (double d : steps) {
    out.push_back({0.0, d, 0.0, cost});
    out.push_back({0.0, -d, 0.0, cost});
  }
}
// The authors' sign pattern of an arc: (+dx, +dy, +dyaw), (+dx, −dy, −dyaw), (−dx, +dy, −dyaw),
// (−dx, −dy, +dyaw).
void add_arc(std::vector<Primitive>& out, double dx, double dy, double dyaw, double cost) {
  out.push_back({dx, dy, dyaw, cost});
  out.push_back({dx, -dy, -dyaw, cost});
  out.push_back({-dx, dy, -dyaw, cost});
  out.push_back({-dx, -dy, dyaw, cost});
}
void add_turns(std::vector<Primitive>& out, const std::vector<double>& steps, double cost) {
  for (double d : steps) {
    out.push_back({0.0, 0.0, d, cost});
    out.push_back({0.0, 0.0, -d, cost});
  }
}

std::vector<double> list(const Config& cfg, const std::string& key) {
  return cfg.get<std::vector<double>>(key);
}
Vec2 pair(const Config& cfg, const std::string& key) {
  const auto v = cfg.get_list(key, 2);
  return {v[0], v[1]};
}

Foot parse_foot(const Config& cfg, const std::string& key, const std::string& name) {
  for (Foot f : kFeet)
    if (foot_name(f) == name) return f;
  cfg.fail(key, "'" + name + "' is not one of: lf, rf, lh, rh");
}

}  // namespace

std::vector<Primitive> authors_primitives() {
  std::vector<Primitive> p;
  add_forward(p, {0.04, 0.08, 0.12, 0.16, 0.20}, 0.5);
  add_lateral(p, {0.04, 0.08, 0.12, 0.16}, 1.0);
  const double arcs[][3] = {{0.04, 0.015, 0.3588},  {0.04, 0.0125, 0.3029}, {0.04, 0.01, 0.255},
                            {0.04, 0.0075, 0.1854}, {0.04, 0.005, 0.1244},  {0.04, 0.0025, 0.0624},
                            {0.08, 0.025, 0.3029},  {0.08, 0.02, 0.255},    {0.08, 0.015, 0.1854},
                            {0.08, 0.01, 0.1244},   {0.08, 0.005, 0.0624},  {0.12, 0.03, 0.255},
                            {0.12, 0.0225, 0.1854}, {0.12, 0.015, 0.1244},  {0.12, 0.0075, 0.0624},
                            {0.16, 0.03, 0.1854},   {0.16, 0.02, 0.1244},   {0.16, 0.01, 0.0624},
                            {0.20, 0.025, 0.1244},  {0.20, 0.0125, 0.0624}};
  for (const auto& a : arcs) add_arc(p, a[0], a[1], a[2], 0.5);
  add_turns(p, {0.04, 0.08, 0.12, 0.16, 0.24, 0.28}, 0.5);
  return p;
}

DecoupledParams DecoupledParams::defaults() {
  DecoupledParams p;
  p.lattice.primitives = authors_primitives();
  p.search.epsilon_initial = 5.0;
  p.search.epsilon_decrement = 0.5;
  p.search.epsilon_final = 1.0;
  p.search.max_seconds = 0.5;
  p.search.max_expansions = 200000;
  return p;
}

DecoupledParams DecoupledParams::from_config(const Config& cfg, robot::RobotModel& model) {
  DecoupledParams p;
  // The robot's kinematic data (stance frame, hips, leg length, inertia) via the preview model.
  p.preview = preview::PreviewParams::from_config(cfg, model);

  const std::string l = "decoupled.lattice.";
  p.lattice.resolution_xy = cfg.get_positive(l + "resolution_xy");
  p.lattice.resolution_yaw = cfg.get_positive(l + "resolution_yaw");
  const std::string pr = l + "primitives.";
  p.lattice.primitives.clear();
  add_forward(p.lattice.primitives, list(cfg, pr + "forward.steps"),
              cfg.get_positive(pr + "forward.cost"));
  add_lateral(p.lattice.primitives, list(cfg, pr + "lateral.steps"),
              cfg.get_positive(pr + "lateral.cost"));
  {
    const double cost = cfg.get_positive(pr + "arcs.cost");
    for (const auto& m : cfg.get<std::vector<std::vector<double>>>(pr + "arcs.moves")) {
      if (m.size() != 3)
        cfg.fail(pr + "arcs.moves",
                          "each move is [dx, dy, dyaw]");
      add_arc(p.lattice.primitives, m[0], m[1], m[2], cost);
    }
  }
  add_turns(p.lattice.primitives, list(cfg, pr + "turns.steps"),
            cfg.get_positive(pr + "turns.cost"));

  const std::string e = "decoupled.edge_cost.";
  p.lattice.nominal_stance = pair(cfg, e + "nominal_stance");
  p.lattice.window_x = pair(cfg, e + "window_x");
  p.lattice.window_y = pair(cfg, e + "window_y");
  p.lattice.window_resolution = cfg.get_positive(e + "window_resolution");
  p.lattice.window_yaw_bucket = cfg.get_positive(e + "window_yaw_bucket");
  p.lattice.cheapest = std::max(1, cfg.get<int>(e + "cheapest"));
  p.lattice.unknown_cost = cfg.get<double>(e + "unknown_cost");
  p.lattice.terrain_weight = cfg.get<double>(e + "terrain_weight");
  p.lattice.no_foothold_cost = cfg.get<double>(e + "no_foothold_cost");
  p.lattice.leg_collision_weight = cfg.get<double>(e + "leg_collision.weight");
  p.lattice.leg_collision_clearance = cfg.get<double>(e + "leg_collision.clearance");
  p.lattice.leg_collision_max = cfg.get_positive(e + "leg_collision.collision");
  p.lattice.leg_workspace = pair(cfg, e + "leg_collision.workspace");
  p.lattice.leg_workspace_resolution = cfg.get_positive(e + "leg_collision.resolution");
  p.lattice.orientation_weight = cfg.get<double>(e + "orientation.weight");
  p.lattice.orientation_flat = cfg.get<double>(e + "orientation.flat");
  p.lattice.orientation_max = cfg.get_positive(e + "orientation.max");
  p.lattice.raster_resolution = cfg.get_positive(e + "raster_resolution");
  p.lattice.raster_margin = cfg.get<double>(e + "raster_margin");
  if (!(p.lattice.leg_collision_max > p.lattice.leg_collision_clearance))
    throw_input_error(cfg.file_of(e + "leg_collision.collision"), 0, e + "leg_collision",
                      "needs collision > clearance");
  if (!(p.lattice.orientation_max > p.lattice.orientation_flat))
    throw_input_error(cfg.file_of(e + "orientation.max"), 0, e + "orientation", "needs max > flat");

  const std::string h = "decoupled.heuristic.";
  const std::string kind = cfg.get<std::string>(h + "kind");
  if (kind == "admissible")
    p.lattice.authors_heuristic = false;
  else if (kind == "authors")
    p.lattice.authors_heuristic = true;
  else
    cfg.fail(h + "kind",
                      "'" + kind + "' is not one of: admissible, authors");
  p.lattice.authors_xy = cfg.get<double>(h + "authors_xy");
  p.lattice.authors_yaw = cfg.get<double>(h + "authors_yaw");
  p.lattice.authors_uncertainty = cfg.get<double>(h + "authors_uncertainty");
  p.lattice.authors_offset = cfg.get<double>(h + "authors_offset");
  p.lattice.goal_xy_tolerance = cfg.get_positive("decoupled.goal.xy_tolerance");
  p.lattice.goal_yaw_tolerance = cfg.get_positive("decoupled.goal.yaw_tolerance");

  const std::string s = "decoupled.search.";
  p.search.epsilon_initial = cfg.get_positive(s + "epsilon_initial");
  p.search.epsilon_decrement = cfg.get_positive(s + "epsilon_decrement");
  p.search.epsilon_final = cfg.get_positive(s + "epsilon_final");
  p.search.max_seconds = cfg.get<double>(s + "max_seconds");
  p.search.max_expansions = cfg.get<long>(s + "max_expansions");

  const std::string f = "decoupled.footholds.";
  {
    const auto names = cfg.get<std::vector<std::string>>(f + "order");
    if (names.size() != 4)
      cfg.fail(f + "order", "needs the four feet");
    FootArray<bool> seen{false, false, false, false};
    for (int i = 0; i < 4; ++i) {
      p.footholds.order[i] = parse_foot(cfg, f + "order", names[i]);
      seen[idx(p.footholds.order[i])] = true;
    }
    for (bool b : seen)
      if (!b) cfg.fail(f + "order", "names a foot twice");
  }
  p.footholds.region_x = pair(cfg, f + "region_x");
  p.footholds.region_y = pair(cfg, f + "region_y");
  p.footholds.resolution = cfg.get_positive(f + "resolution");
  p.footholds.terrain_threshold = cfg.get_positive(f + "terrain_threshold");
  p.lattice.foothold_threshold = p.footholds.terrain_threshold;
  p.footholds.margin = cfg.get<double>(f + "margin");
  p.footholds.terrain_spread = cfg.get_in(f + "terrain_spread", 0.0, 0.1);
  p.footholds.min_step = cfg.get<double>(f + "min_step");
  p.footholds.reach = pair(cfg, f + "reach");
  p.footholds.stable_inradius = cfg.get_positive(f + "stable_inradius");
  p.footholds.unstable_inradius = cfg.get_positive(f + "unstable_inradius");
  if (!(p.footholds.stable_inradius > p.footholds.unstable_inradius))
    cfg.fail(f + "stable_inradius",
                      "needs stable > unstable");
  p.footholds.weight_terrain = cfg.get<double>(f + "weight_terrain");
  p.footholds.weight_triangle = cfg.get<double>(f + "weight_triangle");
  p.footholds.weight_leg_collision = cfg.get<double>(f + "weight_leg_collision");
  p.footholds.weight_posture = cfg.get<double>(f + "weight_posture");
  p.footholds.leg_collision_clearance = cfg.get<double>(f + "leg_collision_clearance");
  p.footholds.leg_collision_max = cfg.get_positive(f + "leg_collision_collision");
  p.footholds.leg_workspace = pair(cfg, f + "leg_workspace");
  p.footholds.shin = {cfg.get_positive(f + "shin_length"), cfg.get_positive(f + "shin_step")};
  p.footholds.shin_clearance = cfg.get_positive(f + "shin_clearance");
  p.footholds.shin_samples = cfg.get<int>(f + "shin_samples");
  if (p.footholds.shin_samples < 1)
    cfg.fail(f + "shin_samples",
                      "must be at least 1");
  p.footholds.swing_shin_fractions = list(cfg, f + "swing_shin_fractions");
  for (double tau : p.footholds.swing_shin_fractions)
    if (!(tau > 0.0 && tau <= 1.0))
      cfg.fail(f + "swing_shin_fractions", "every fraction must be in (0, 1]");

  const std::string c = "decoupled.com.";
  p.com.body_height = cfg.get_positive(c + "body_height");
  p.com.stability_margin = cfg.get_positive(c + "stability_margin");
  p.com.samples = std::max(2, cfg.get<int>(c + "samples"));
  p.com.max_samples = std::max(p.com.samples, cfg.get<int>(c + "max_samples"));
  p.com.extra_margin = cfg.get<double>(c + "extra_margin");
  p.com.verify_dt = cfg.get_positive(c + "verify_dt");
  p.com.weight_acceleration = cfg.get_positive(c + "weight_acceleration");
  p.com.weight_tracking = cfg.get<double>(c + "weight_tracking");
  p.com.weight_final = cfg.get<double>(c + "weight_final");
  p.com.regularization = cfg.get_positive(c + "regularization");
  p.com.window_phases = std::max(2, cfg.get<int>(c + "window_phases"));
  p.com.commit_phases = std::clamp(cfg.get<int>(c + "commit_phases"), 1, p.com.window_phases);
  p.com.retry_stretch = cfg.get_positive(c + "retry_stretch");
  p.com.max_retries = std::max(0, cfg.get<int>(c + "max_retries"));

  const std::string t = "decoupled.timing.";
  p.timing.swing = cfg.get_positive(t + "swing");
  p.timing.four_leg = cfg.get_positive(t + "four_leg");
  p.timing.launch = cfg.get_positive(t + "launch");
  p.timing.stop = cfg.get_positive(t + "stop");

  // The preview model's trunk rules with the decoupled planner's own height, margin and swing.
  p.preview.body_height = p.com.body_height;
  p.preview.stability_margin = p.com.stability_margin;
  p.preview.max_angular_acceleration = preview::max_angular_acceleration(
      model.centroidal_inertia(), model.total_mass(), p.com.stability_margin, p.preview.gravity);
  p.preview.step_height = cfg.get_positive("decoupled.trunk.step_height");
  p.preview.clearance = cfg.get_positive("decoupled.trunk.clearance");
  p.com.gravity = p.preview.gravity;

  p.replan_foothold_error = cfg.get_positive("decoupled.replan.foothold_error");
  p.replan_frontier_steps = cfg.get<int>("decoupled.replan.frontier_steps");
  if (p.replan_frontier_steps < 1)
    cfg.fail("decoupled.replan.frontier_steps", "must be at least 1");
  return p;
}

}  // namespace quadstep::planners::decoupled
