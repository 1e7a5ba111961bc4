#include "quadstep/planners/coupled/receding_planner.h"

#include <algorithm>
#include <cmath>
#include <cstdio>
#include <limits>
#include <string>

#include "quadstep/core/error.h"

namespace quadstep::planners::coupled {

using preview::kNumSlots;
using preview::Layout;
using preview::shift_to_world;

PreviewStart preview_start(double t, const Vec3& com, const Vec3& rpy,
                           const FootArray<Vec3>& feet) {
  PreviewStart s;
  s.t = t;
  s.slot = 0;
  s.com_pos = com;
  s.cop = com.head<2>();
  s.rpy = rpy;
  s.feet = feet;
  return s;
}

StallParams StallParams::from_config(const Config& cfg) {
  StallParams s;
  s.min_progress = cfg.get<double>("coupled.horizon.stall_progress");
  s.window = cfg.get<double>("coupled.horizon.stall_time");
  s.window_cycles = cfg.get<int>("coupled.horizon.stall_cycles");
  if (s.min_progress < 0.0 || s.window < 0.0 || s.window_cycles < 0)
    throw_input_error(cfg.file_of("coupled.horizon.stall_progress"), 0,
                      "coupled.horizon.stall_*", "must be >= 0 (0 turns the rule off)");
  return s;
}

RecedingPlanner::RecedingPlanner(const CoupledParams& params, const terrain::TerrainModel& terrain,
                                 const PreviewStart& start, const Vec2& goal)
    : terrain_(terrain), planner_(params, terrain), state_(start), goal_(goal) {
  x_ = params.preview.nominal();
  const Vec2 d = goal - start.com_pos.head<2>();
  if (d.norm() > 1e-9) course_dir_ = d.normalized();
  t0_ = start.t;
  t0_com_ = start.com_pos.head<2>();
  best_progress_t_ = start.t;
  full_x_ = x_;
  last_commit_start_ = start.t;
  cop_path_.emplace_back(start.t, start.cop);
}

void RecedingPlanner::commit(const preview::PhaseRollout& ph) {
  const double t = state_.t;
  if (ph.duration > 1e-9) {
    last_commit_start_ = t;
    std::vector<Vec2> poly;
    for (int k : {idx(Foot::LF), idx(Foot::RF), idx(Foot::RH), idx(Foot::LH)})
      if (k != ph.swing) poly.push_back(state_.feet[k].head<2>());
    polygons_.push_back(std::move(poly));
  }
  preview::append_phase(planner_.params().preview, terrain_, ph, state_, plan_);
  if (ph.duration > 1e-9) {
    cop_path_.emplace_back(state_.t, state_.cop);
    if (ph.swing >= 0) {
      const Vec3& f = state_.feet[ph.swing];
      touchdowns_.push_back({state_.t - planner_.params().preview.load_transfer,
                             static_cast<Foot>(ph.swing), f, terrain_.cost(f.x(), f.y())});
    }
  }
}

void RecedingPlanner::rest(const Vec2& target, double duration) {
  committed_count_ = 0;
  last_commit_start_ = state_.t;
  std::vector<Vec2> poly;
  for (int k : {idx(Foot::LF), idx(Foot::RF), idx(Foot::RH), idx(Foot::LH)})
    poly.push_back(state_.feet[k].head<2>());
  polygons_.push_back(std::move(poly));
  preview::append_rest_phase(planner_.params().preview, target, duration, state_, plan_);
  cop_path_.emplace_back(state_.t, state_.cop);
}

void RecedingPlanner::give_up(const std::string& reason) {
  const CoupledParams& P = planner_.params();
  stop_x_ = state_.com_pos.x();
  std::string why = reason;
  // What stopped it: the last cycle at the commanded speed, and its costliest new foothold (its
  // foothold region had no cheap cell when that cost is above the terrain boundary).
  char buf[256];
  preview::Rollout ro;
  preview::rollout(P.preview, state_, full_x_, ro);
  double worst = -1.0;
  int worst_foot = -1;
  Vec2 worst_pos = Vec2::Zero();
  for (const auto& ph : ro)
    if (ph.swing >= 0 && ph.duration > 1e-9) {
      const Vec2& f = ph.feet_end[ph.swing];
      const double c = terrain_.cost(f.x(), f.y());
      if (c > worst) {
        worst = c;
        worst_foot = ph.swing;
        worst_pos = f;
      }
    }
  if (!full_feasible_) {
    std::snprintf(buf, sizeof buf,
                  "; the last cycle at %.2f m/s was infeasible (terrain violation %.2f, highest "
                  "touch-down cost %.2f, reach %.2f, CoP %.2f, model %.2f)",
                  full_command_.norm(), full_cost_.terrain_violation,
                  full_cost_.max_touchdown_cost, full_cost_.reach_violation,
                  full_cost_.cop_violation, full_cost_.model_violation);
    why += buf;
  }
  if (worst_foot >= 0) {
    std::snprintf(buf, sizeof buf, "; its costliest foothold %s at (%.2f, %.2f), cost %.2f%s",
                  std::string(foot_name(static_cast<Foot>(worst_foot))).c_str(), worst_pos.x(),
                  worst_pos.y(), worst,
                  worst > P.cost.terrain_threshold ? " (no cheap cell in reach)" : "");
    why += buf;
  }
  stop_reason_ = why;
  done_ = failed_ = true;
}

bool RecedingPlanner::step() {
  if (done_) return false;
  const CoupledParams& P = planner_.params();
  const Vec2 com = state_.com_pos.head<2>();
  const Vec2 to_goal = goal_ - com;
  // At the goal: four feet down, the CoM to rest at the goal (inside the support polygon).
  if (to_goal.norm() < P.goal_tolerance || to_goal.dot(course_dir_) < P.goal_tolerance) {
    rest(goal_, P.stop_duration);
    done_ = true;
    return false;
  }
  if (state_.t - t0_ > P.max_course_time) {
    char buf[96];
    std::snprintf(buf, sizeof buf, "out of planned time (%.0f s) at CoM x %.2f m",
                  P.max_course_time, com.x());
    give_up(buf);
    rest(com, P.stop_duration);
    return false;
  }
  // The stall rule (StallParams): no progress along the course over the window.
  if (stall_.enabled()) {
    const double progress = (com - t0_com_).dot(course_dir_);
    if (progress > best_progress_ + stall_.min_progress) {
      best_progress_ = progress;
      best_progress_t_ = state_.t;
      best_progress_cycle_ = cycles_;
    } else if ((stall_.window > 0.0 && state_.t - best_progress_t_ >= stall_.window) ||
               (stall_.window_cycles > 0 &&
                cycles_ - best_progress_cycle_ >= stall_.window_cycles)) {
      char buf[192];
      std::snprintf(buf, sizeof buf,
                    "stalled at CoM x %.2f m: less than %.2f m of progress along the course in "
                    "%.1f s of planned time (%ld cycles, %d holds)",
                    com.x(), stall_.min_progress, state_.t - best_progress_t_,
                    cycles_ - best_progress_cycle_, holds_total_);
      give_up(buf);
      rest(com, P.stop_duration);
      return false;
    }
  }
  // From rest, a linear CoP cannot put the CoP inside the next support triangle and keep the
  // cart-table bounded in one phase; launch first (ours, as the scripted crawl): a four-foot phase
  // whose CoP steps back to p_a at once and then moves linearly to the target p_b, with p_a such
  // that the divergent component ξ ends on p_b: c0 = p_a + (p_b − p_a)(1 − e^{−ωT})/(ωT).
  if (state_.com_vel.head<2>().norm() < 1e-9 && state_.com_acc.head<2>().norm() < 1e-9) {
    FootArray<Vec2> f;
    for (int i = 0; i < kNumLegs; ++i) f[i] = state_.feet[i].head<2>();
    // The launch ends where the next swing needs the CoP; it stands in for a stance slot.
    int next = state_.slot;
    while (!Layout::is_swing(next)) next = (next + 1) % kNumSlots;
    const int prev = (next + kNumSlots - 1) % kNumSlots;
    const Vec2 pb = crawl_cop_target(prev, f);
    const double T = P.launch_duration;
    const double wT = std::sqrt(P.preview.gravity / P.preview.body_height) * T;
    const double k = (1.0 - std::exp(-wT)) / wT;
    const Vec2 pa = (com - k * pb) / (1.0 - k);
    preview::PhaseRollout ph;
    ph.slot = prev;
    ph.swing = -1;
    ph.duration = T;
    ph.cop_shift = pb - pa;
    ph.feet_start = ph.feet_end = f;
    state_.cop = pa;
    cop_path_.emplace_back(state_.t, pa);
    commit(ph);
    return true;
  }
  // The user command (10): along the course (start → goal) at the commanded speed, slowing
  // down on approach, and back onto the course line (ours: the planner otherwise walks around
  // an obstacle whose edges cost more than the floor beside it).
  const Vec2 perp(-course_dir_.y(), course_dir_.x());
  double along = std::clamp(to_goal.dot(course_dir_) / P.approach_time, -P.speed, P.speed);
  // Command feedback (ours): at cruise, the command is scaled by the ratio of the planner's
  // command to the committed speed over the last committed cycle.
  if (P.max_speed_correction > 0.0 && committed_count_ == kNumSlots && along >= P.speed) {
    double travel = 0.0, commanded = 0.0;
    for (const Committed& c : committed_) {
      travel += c.travel;
      commanded += c.commanded;
    }
    if (travel > 1e-3 && commanded > 0.0)
      along = P.speed * std::clamp(commanded / travel, 1.0 - P.max_speed_correction,
                                   1.0 + P.max_speed_correction);
  }
  command_along_ = along;
  const double across = std::clamp(to_goal.dot(perp) / P.approach_time, -P.speed, P.speed);
  const Vec2 command = along * course_dir_ + across * perp;

  last_cycle_ = planner_.optimize(state_, command, x_);
  ++cycles_;
  // Kept for stop_reason (no allocation: full_x_ has the decision vector's size).
  full_cost_ = last_cycle_.cost;
  full_feasible_ = last_cycle_.feasible;
  full_x_ = last_cycle_.x;
  full_command_ = command;
  // A cautious cycle before a hold (ours): if no cycle at the commanded speed is feasible, one at
  // half the speed, then one in place. A one-cycle horizon can steer into states from which the
  // full-speed cycle (a long step across a gap) is out of reach while a shorter one that brings
  // the feet back under the body still is; holding there would replan the same state again.
  for (double scale : {0.5, 0.0}) {
    if (last_cycle_.feasible) break;
    CycleResult slow = planner_.optimize(state_, scale * command, x_);
    slow.seconds += last_cycle_.seconds;
    slow.evaluations += last_cycle_.evaluations;
    slow.work.add(last_cycle_.work);
    ++slow.work.slow_cycles;
    slow.retried = true;
    last_cycle_ = std::move(slow);
  }
  const CycleResult& res = last_cycle_;
  cycle_seconds_.push_back(res.seconds);
  cycle_evals_.push_back(res.evaluations);
  work_.add(res.work);
  retries_ += res.retried ? 1 : 0;
  if (!res.feasible) {
    // Never execute an infeasible plan: hold (four feet down, CoM to rest inside the polygon),
    // then replan from rest; give up after max_holds in a row.
    ++infeasible_;
    ++holds_;
    ++holds_total_;
    planner_.reseed(static_cast<std::uint64_t>(holds_total_));
    // Rest where the four feet are in the stance frame (ours): the cycle from rest then starts
    // from the nominal posture, not from the sideways sway of the phase that failed.
    Vec2 nominal_com = Vec2::Zero();
    const double yaw = state_.rpy.z();
    for (int i = 0; i < kNumLegs; ++i)
      nominal_com += 0.25 * (state_.feet[i].head<2>() - shift_to_world(P.preview.stance[i], yaw));
    rest(nominal_com, P.hold_duration);
    if (holds_ > P.max_holds) {
      char buf[128];
      std::snprintf(buf, sizeof buf, "stalled at CoM x %.2f m: no feasible cycle in %d tries in a row",
                    state_.com_pos.x(), holds_);
      give_up(buf);
      return false;
    }
    return true;
  }
  holds_ = 0;
  x_ = res.x;
  // Commit the first phase(s); a zero-duration phase takes the next one with it.
  preview::Rollout ro = planner_.problem().last_rollout();
  planner_.problem().set_start(state_);
  planner_.problem().evaluate(x_);
  ro = planner_.problem().last_rollout();
  // What the cycle chose (reports: plan.json "cycles").
  CycleChoice choice;
  choice.t = state_.t;
  choice.command_speed = command_along_;
  // The cautious cycles (above) that were needed: none, the half-speed one, or both.
  choice.command_scale = !res.retried ? 1.0 : (res.work.slow_cycles > 1 ? 0.0 : 0.5);
  for (int i = 0; i < kNumSlots; ++i) {
    choice.durations[i] = ro[i].duration;
    choice.cycle_duration += ro[i].duration;
  }
  if (choice.cycle_duration > 1e-9)
    choice.planned_speed =
        (ro[kNumSlots - 1].end.com_pos.head<2>() - state_.com_pos.head<2>()).dot(course_dir_) /
        choice.cycle_duration;
  cycle_choices_.push_back(choice);
  int committed = 0;
  for (int i = 0; i < kNumSlots && committed < P.commit_phases; ++i) {
    const Vec2 from = state_.com_pos.head<2>();
    commit(ro[i]);
    if (ro[i].duration > 1e-9) {
      ++committed;
      std::rotate(committed_.begin(), committed_.begin() + 1, committed_.end());
      committed_.back() = {(state_.com_pos.head<2>() - from).dot(course_dir_),
                           command_along_ * ro[i].duration};
      committed_count_ = std::min(committed_count_ + 1, kNumSlots);
    }
  }
  return true;
}

double RecedingPlanner::steady_speed() const {
  if (touchdowns_.size() <= 8u) return 0.0;
  const double ta = touchdowns_[3].t, tb = touchdowns_[touchdowns_.size() - 4].t;
  plan::Reference a, b;
  plan_.sample(ta, a);
  plan_.sample(tb, b);
  return (b.com_pos - a.com_pos).head<2>().dot(course_dir_) / (tb - ta);
}

void RecedingPlanner::plan_all() {
  while (step()) {
  }
}

// ---------------------------------------------------------------- reference source

CoupledReferenceSource::CoupledReferenceSource(const CoupledParams& params,
                                               const terrain::TerrainModel& terrain,
                                               const PreviewStart& start, const Vec2& goal,
                                               const StallParams& stall)
    : planner_(params, terrain, start, goal) {
  planner_.set_stall(stall);
  // The first phase is planned before the robot moves.
  planner_.step();
}

void CoupledReferenceSource::reference(const RobotState& state, plan::Reference& ref) {
  // Plan the next phase as soon as the last committed one starts executing (the optimization
  // runs "while the current phase executes"; simulated time does not wait for it).
  for (int guard = 0; guard < 8 && !planner_.done() && state.t >= planner_.last_commit_start();
       ++guard)
    planner_.step();
  planner_.plan().sample(state.t, ref);
}

bool CoupledReferenceSource::finished(double t) const {
  return planner_.done() && t >= planner_.plan().t_end();
}

}  // namespace quadstep::planners::coupled
