#include "quadstep/planners/decoupled/decoupled_planner.h"

#include <algorithm>
#include <chrono>
#include <cmath>
#include <cstdio>

namespace quadstep::planners::decoupled {
namespace {

using Clock = std::chrono::steady_clock;
double since(Clock::time_point t0) {
  return std::chrono::duration<double>(Clock::now() - t0).count();
}

// Rest-to-rest cubic from a to b over T (the trunk attitude splines of Sec. IV-A1b).
plan::Quintic rest_cubic(double a, double b, double T) {
  if (T <= 0.0) return plan::Quintic::constant(b, 0.0);
  const double d = b - a;
  return plan::Quintic::from_coefficients(
      {a, 0.0, 0.0, 3.0 * d / (T * T), -2.0 * d / (T * T * T), 0.0}, T);
}

}  // namespace

DecoupledStart DecoupledStart::from_preview(const preview::PreviewStart& s) {
  DecoupledStart d;
  d.t = s.t;
  d.com_pos = s.com_pos;
  d.com_vel = s.com_vel;
  d.com_acc = s.com_acc;
  d.rpy = s.rpy;
  d.feet = s.feet;
  d.next = 0;
  return d;
}

DecoupledPlanner::DecoupledPlanner(const DecoupledParams& params,
                                   const terrain::TerrainModel& terrain)
    : p_(params),
      terrain_(terrain),
      lattice_(params.lattice, terrain),
      search_(params.search),
      footholds_(params.footholds, params.lattice, terrain, lattice_.raster(),
                 params.preview.foot_radius),
      com_(params.com) {
  // The CoM in the base frame: the preview stance frame is the default-posture feet relative to
  // the CoM, and the feet are symmetric about the base, so the CoM sits at minus their mean.
  Vec2 mean = Vec2::Zero();
  for (const Vec2& s : p_.preview.stance) mean += 0.25 * s;
  com_offset_ = -mean;
  footholds_.set_trunk(&p_.preview, com_offset_);
}

Pose DecoupledPlanner::body_pose(const Vec2& com, double yaw) const {
  const double c = std::cos(yaw), s = std::sin(yaw);
  return {com.x() - (c * com_offset_.x() - s * com_offset_.y()),
          com.y() - (s * com_offset_.x() + c * com_offset_.y()), yaw};
}

Vec2 DecoupledPlanner::com_of(const Pose& pose) const {
  const double c = std::cos(pose.yaw), s = std::sin(pose.yaw);
  return {pose.x + c * com_offset_.x() - s * com_offset_.y(),
          pose.y + s * com_offset_.x() + c * com_offset_.y()};
}

const DecoupledResult& DecoupledPlanner::plan(const DecoupledStart& start, const Vec2& goal) {
  const auto t0 = Clock::now();
  result_ = DecoupledResult{};
  DecoupledResult& r = result_;
  r.final_com = start.com_pos;

  // ---- stage 1: the body path (ARA* on the lattice) ----
  const Pose s0 = body_pose(start.com_pos.head<2>(), start.rpy.z());
  const Vec2 d = goal - start.com_pos.head<2>();
  const double goal_yaw = d.norm() > 1e-6 ? std::atan2(d.y(), d.x()) : start.rpy.z();
  const Pose g = body_pose(goal, goal_yaw);
  const int sid = lattice_.reset(s0, g);
  const optim::AraStarResult& ar = search_.search(lattice_, sid);
  r.seconds_path = since(t0);
  r.expansions = ar.expansions;
  r.states = lattice_.num_states();
  for (const auto& it : ar.iterations) {
    r.iterations.push_back({it.epsilon, it.cost, it.bound, it.seconds, it.expansions, it.complete});
    if (r.seconds_first_solution == 0.0 && !it.path.empty()) r.seconds_first_solution = it.seconds;
  }
  if (!ar.found) {
    r.reason = std::string("body path: no path to the goal region") +
               (ar.budget_exhausted ? " within the search budget" : " on the lattice");
    r.seconds_total = since(t0);
    return r;
  }
  r.path_found = true;
  r.path_cost = ar.cost;
  r.path_bound = ar.bound;
  for (int id : ar.path) r.body_path.push_back(lattice_.pose(id));
  // The path starts at the exact start pose (the lattice rounds it to its cell).
  r.body_path.front() = s0;
  // It ends at the goal itself: the goal region admits poses up to goal_tolerance short of it,
  // so the last lattice pose is followed by the goal's pose at its heading (the footholds stage
  // checks the steps to it like any other).
  {
    const Pose& last = r.body_path.back();
    const Pose at_goal = body_pose(goal, last.yaw);
    if (std::hypot(at_goal.x - last.x, at_goal.y - last.y) > 1e-3) r.body_path.push_back(at_goal);
  }
  // Yaws unwrapped along the path (the attitude splines interpolate them).
  for (size_t i = 1; i < r.body_path.size(); ++i)
    r.body_path[i].yaw = r.body_path[i - 1].yaw +
                         std::remainder(r.body_path[i].yaw - r.body_path[i - 1].yaw, 2.0 * M_PI);

  // ---- stage 2: footholds along the path ----
  const auto t1 = Clock::now();
  const FootholdResult fr = footholds_.plan(r.body_path, start.feet, start.next);
  r.seconds_footholds = since(t1);
  r.steps = fr.steps;
  r.held = fr.held;
  r.fallbacks = fr.fallbacks;
  r.footholds_complete = fr.complete;
  for (const Step& st : fr.steps) r.max_foothold_cost = std::max(r.max_foothold_cost, st.cost);
  if (!fr.complete) r.reason = "footholds: " + fr.reason;

  // ---- stage 3: phases and the CoM QP ----
  const auto t2 = Clock::now();
  std::vector<ComPhase>& phases = r.phases;
  std::vector<double> yaw_end;
  std::vector<FootArray<Vec3>> feet_end;
  FootArray<Vec3> feet = start.feet;
  auto xy = [](const FootArray<Vec3>& f) {
    FootArray<Vec2> o;
    for (int i = 0; i < kNumLegs; ++i) o[i] = f[i].head<2>();
    return o;
  };
  Vec2 ref = start.com_pos.head<2>();
  double yaw = start.rpy.z();
  // Launch: four feet down, the CoP moves from under the CoM into the first swing's triangle.
  {
    ComPhase ph;
    ph.duration = start.first_phase > 0.0 ? start.first_phase : p_.timing.launch;
    ph.feet = xy(feet);
    ph.ref_start = ph.ref_end = ref;
    phases.push_back(ph);
    yaw_end.push_back(yaw);
    feet_end.push_back(feet);
  }
  for (const Step& st : fr.steps) {
    const Vec2 next_ref = com_of(st.body);
    ComPhase sw;
    sw.duration = p_.timing.swing;
    sw.swing = idx(st.foot);
    sw.feet = xy(feet);
    sw.stance[idx(st.foot)] = false;
    sw.ref_start = ref;
    sw.ref_end = next_ref;
    phases.push_back(sw);
    feet[idx(st.foot)] = st.to;
    yaw_end.push_back(st.body.yaw);
    feet_end.push_back(feet);
    // The four-leg phase after every swing: load transfer, and the CoP crosses from one support
    // triangle into the next (xpp inserts one between disjoint triangles; in the crawl every
    // consecutive pair shares only a diagonal, so one after every swing).
    ComPhase fl;
    fl.duration = p_.timing.four_leg;
    fl.feet = xy(feet);
    fl.ref_start = fl.ref_end = next_ref;
    phases.push_back(fl);
    yaw_end.push_back(st.body.yaw);
    feet_end.push_back(feet);
    ref = next_ref;
    yaw = st.body.yaw;
  }
  // Stop: the last four-leg phase ends at rest at the final body pose's CoM.
  {
    // At the goal itself: the goal region admits body poses up to goal_tolerance short of it,
    // and the CoM may end anywhere inside the final stance polygon (shrunk by r, the QP checks).
    const Vec2 final_ref = fr.complete ? goal : ref;
    if (phases.size() == 1 || phases.back().swing >= 0) {
      ComPhase st;
      st.feet = xy(feet);
      phases.push_back(st);
      yaw_end.push_back(yaw);
      feet_end.push_back(feet);
    }
    ComPhase& last = phases.back();
    last.duration = p_.timing.stop;
    last.ref_end = final_ref;
  }
  ComState cs;
  cs.pos = start.com_pos.head<2>();
  cs.vel = start.com_vel.head<2>();
  cs.acc = start.com_acc.head<2>();
  std::vector<ComSegment> segs;
  std::string why;
  r.com_ok = com_.plan(cs, phases, true, segs, why);
  r.com = com_.report();
  if (!r.com_ok && r.reason.empty()) r.reason = why;
  phases.resize(segs.size());
  build_plan(start, segs, yaw_end, feet_end);
  r.seconds_com = since(t2);
  r.final_com = r.plan.empty() ? start.com_pos
                               : r.plan.phases().back().com.pos(r.plan.phases().back().duration);
  r.reached_goal = r.path_found && r.footholds_complete && r.com_ok;
  r.seconds_total = since(t0);
  return r;
}

void DecoupledPlanner::build_plan(const DecoupledStart& start, const std::vector<ComSegment>& segs,
                                  const std::vector<double>& yaw_end,
                                  const std::vector<FootArray<Vec3>>& feet_end) {
  plan::MotionPlan& plan = result_.plan;
  plan.clear();
  const std::vector<ComPhase>& phases = result_.phases;
  FootArray<Vec3> feet = start.feet;
  Vec3 rpy = start.rpy;
  double z = start.com_pos.z();
  double t = start.t;
  for (size_t i = 0; i < segs.size(); ++i) {
    const ComPhase& ph = phases[i];
    const double T = ph.duration;
    const Vec2 c_end(segs[i].x.pos(T), segs[i].y.pos(T));
    // Trunk height and roll/pitch from the support plane through the feet at the phase end,
    // each change within what ω̇_max allows (Sec. IV-A1b, (4)-(7)); yaw from the body path.
    Vec3 rpy_from = rpy;
    rpy_from.z() = yaw_end[i];
    const preview::PreviewParams::TrunkEnd trunk =
        p_.preview.trunk_end(feet_end[i], c_end, rpy_from, T);
    const Vec3 rpy_end(trunk.rpy.x(), trunk.rpy.y(), yaw_end[i]);
    plan::Phase out;
    out.t_start = t;
    out.duration = T;
    out.stance = ph.stance;
    out.com = plan::Quintic3::from_axes(segs[i].x, segs[i].y,
                                        plan::Quintic(z, 0.0, 0.0, trunk.com_z, 0.0, 0.0, T));
    out.rpy = plan::Quintic3::from_axes(rest_cubic(rpy.x(), rpy_end.x(), T),
                                        rest_cubic(rpy.y(), rpy_end.y(), T),
                                        rest_cubic(rpy.z(), rpy_end.z(), T));
    out.foot_start = feet;
    out.foot_end = feet_end[i];
    if (ph.swing >= 0) {
      const Vec3& from = feet[ph.swing];
      const Vec3& to = feet_end[i][ph.swing];
      out.swing[ph.swing] = plan::SwingTrajectory(
          from, to, T, preview::swing_step_height(p_.preview, terrain_, from, to));
    }
    plan.append(std::move(out));
    feet = feet_end[i];
    rpy = rpy_end;
    z = trunk.com_z;
    t += T;
  }
}

// ---------------------------------------------------------------- reference source

DecoupledReferenceSource::DecoupledReferenceSource(const DecoupledParams& params,
                                                   const terrain::TerrainModel& terrain,
                                                   const DecoupledStart& start, const Vec2& goal,
                                                   FeetFn feet)
    : planner_(params, terrain), terrain_(terrain), goal_(goal), feet_(std::move(feet)) {
  // The whole course is planned before the robot moves.
  first_ = planner_.plan(start, goal);
  adopt(first_, start.t);
}

void DecoupledReferenceSource::adopt(const DecoupledResult& r, double t) {
  plan_ = r.plan;
  seconds_.push_back(r.seconds_total);
  reached_ = r.reached_goal;
  stop_reason_ = r.reason;
  // The touch-downs: those up to t as they were, then the new plan's (each swing phase's end).
  while (!touchdowns_.empty() && touchdowns_.back().t > t) touchdowns_.pop_back();
  for (const plan::Phase& ph : plan_.phases()) {
    const double end = ph.t_start + ph.duration;
    if (ph.num_stance() != 3 || end <= t) continue;
    for (int l = 0; l < kNumLegs; ++l)
      if (!ph.stance[l]) {
        const Vec3& f = ph.foot_end[l];
        touchdowns_.push_back({end, kFeet[l], f, terrain_.cost(f.x(), f.y())});
      }
  }
}

void DecoupledReferenceSource::map_changed() {
  planner_.lattice().raster().invalidate();
  map_dirty_ = true;
}

void DecoupledReferenceSource::replan(const RobotState& state, int phase,
                                      const FootArray<Vec3>& feet, const std::string& why) {
  plan::Reference now;
  plan_.sample(state.t, now);
  DecoupledStart s;
  s.t = state.t;
  s.com_pos = now.com_pos;
  s.com_vel = now.com_vel;
  s.com_acc = now.com_acc;
  s.rpy = now.base_rpy;
  s.feet = feet;
  s.first_phase = planner_.params().timing.four_leg;
  // The crawl goes on with the next planned swing's leg.
  const auto& order = planner_.params().footholds.order;
  s.next = 0;
  for (int i = phase; i < plan_.num_phases(); ++i) {
    const auto& st = plan_.phase(i).stance;
    const int sw = !st[0] ? 0 : !st[1] ? 1 : !st[2] ? 2 : !st[3] ? 3 : -1;
    if (sw < 0) continue;
    for (int k = 0; k < 4; ++k)
      if (idx(order[k]) == sw) s.next = k;
    break;
  }
  const DecoupledResult& r = planner_.plan(s, goal_);
  ReplanEvent e{state.t, why, false};
  // The new plan replaces the old one only if it planned some motion (a failed stage keeps the
  // old plan, whose remaining footholds are still the best known).
  if (!r.plan.empty() && (r.reached_goal || r.plan.num_phases() > 2)) {
    adopt(r, state.t);
    checked_phase_ = 0;
    e.ok = true;
  } else {
    seconds_.push_back(r.seconds_total);
  }
  replans_.push_back(e);
}

void DecoupledReferenceSource::reference(const RobotState& state, plan::Reference& ref) {
  const int i = plan_.phase_at(state.t);
  // Replans happen at the start of a four-leg phase (all feet down), once per phase.
  if (i > checked_phase_ && i >= 1 && plan_.phase(i).num_stance() == 4) {
    checked_phase_ = i;
    const plan::Phase& prev = plan_.phase(i - 1);
    FootArray<Vec3> feet = plan_.phase(i).foot_start;
    std::string why;
    if (feet_ && prev.num_stance() == 3) {
      const FootArray<Vec3> measured = feet_(state);
      for (int l = 0; l < kNumLegs; ++l)
        if (!prev.stance[l]) {
          const double err = (measured[l] - prev.foot_end[l]).norm();
          if (err > planner_.params().replan_foothold_error) {
            feet[l] = measured[l];
            char buf[96];
            std::snprintf(buf, sizeof buf, "%s touched down %.3f m off its foothold",
                          std::string(foot_name(kFeet[l])).c_str(), err);
            why = buf;
          }
        }
    }
    if (why.empty() && map_dirty_ && !reached_) {
      // A plan short of the goal (its footholds ran into ground not seen yet): once its last
      // frontier_steps swings are all that is left, the map has grown; plan on from here.
      // (Replanning at every map change instead made a new body path every phase on the
      // sensed stepping stones, and the robot stepped about the start for 30 s.)
      int left = 0;
      for (int k = i; k < plan_.num_phases(); ++k) left += plan_.phase(k).num_stance() == 3;
      if (left <= planner_.params().replan_frontier_steps) {
        map_dirty_ = false;
        why = "the map grew: planning on towards the goal";
      }
    }
    if (why.empty() && map_dirty_) {
      map_dirty_ = false;
      // A planned foothold ahead that the map now says is forbidden or unknown.
      const double thr = planner_.params().footholds.terrain_threshold;
      for (int k = i; k < plan_.num_phases() && why.empty(); ++k)
        for (int l = 0; l < kNumLegs; ++l)
          if (!plan_.phase(k).stance[l]) {
            const Vec3& f = plan_.phase(k).foot_end[l];
            if (!terrain_.known(f.x(), f.y()) || terrain_.cost(f.x(), f.y()) >= thr) {
              why = "the map changed under a planned foothold";
              break;
            }
          }
    }
    if (!why.empty()) replan(state, i, feet, why);
  }
  plan_.sample(state.t, ref);
}

bool DecoupledReferenceSource::finished(double t) const { return t >= plan_.t_end(); }

}  // namespace quadstep::planners::decoupled
