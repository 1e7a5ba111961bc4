#pragma once
// The coupled planner's receding horizon (Sec. IV-B, N = 1 cycle): optimize a cycle from the
// predicted state (CoupledPlanner), commit its first phase(s) to the MotionPlan, repeat; stop at
// the goal with four feet down. CoupledReferenceSource runs it in the closed loop.
#include <string>
#include <utility>
#include <vector>

#include "quadstep/core/config.h"

#include "quadstep/plan/motion_plan.h"
#include "quadstep/plan/planner_source.h"
#include "quadstep/planners/coupled/coupled_planner.h"

namespace quadstep::planners::coupled {

// A committed touch-down (for reports and tests).
using Touchdown = plan::PlannedTouchdown;

// What one feasible optimized cycle chose (issue 27: the commanded speed a user gives and what the
// planner made of it; an infeasible cycle commits nothing and has no record): the command along the course after the slow-down at the goal and the command
// feedback, the speed of the cycle that was kept (0.5 or 0 times the command after an infeasible
// full-speed one), the durations of the cycle's phases (8), and the planned CoM speed over them.
struct CycleChoice {
  double t = 0.0;              // start of the cycle (the predicted state's time), s
  double command_speed = 0.0;  // m/s along the course
  double command_scale = 1.0;  // 1, or 0.5 / 0 for the cautious cycles before a hold
  std::array<double, preview::kNumSlots> durations{};  // s, in the cycle's slot order
  double cycle_duration = 0.0;                         // their sum, s
  double planned_speed = 0.0;  // planned CoM travel along the course / cycle_duration, m/s
};

// The stall rule (ours, issue 22): the horizon gives up when the planned CoM has advanced along
// the course (start → goal) by less than `min_progress` over the last `window` seconds of
// planned time or the last `window_cycles` optimizations, whichever comes first (a window of 0 is
// off; both 0: no rule, as a planner built without it). Without it a planner whose every
// full-speed cycle is infeasible steps in place, feasibly, until max_course_time.
struct StallParams {
  double min_progress = 0.0;  // m
  double window = 0.0;        // s of planned time
  int window_cycles = 0;      // optimizations
  bool enabled() const { return min_progress > 0.0 && (window > 0.0 || window_cycles > 0); }
  // coupled.horizon.stall_progress / stall_time / stall_cycles (config/coupled.yaml).
  static StallParams from_config(const Config& cfg);
};

// The receding horizon: optimize a cycle from the predicted state, commit its first phase(s),
// repeat; stop at the goal with four feet down.
class RecedingPlanner {
 public:
  RecedingPlanner(const CoupledParams& params, const terrain::TerrainModel& terrain,
                  const PreviewStart& start, const Vec2& goal);

  // The stall rule (before the first step()).
  void set_stall(const StallParams& s) { stall_ = s; }
  // Plans and commits the next phase(s). Returns false once done.
  bool step();
  // Steps until done (plan-only mode).
  void plan_all();

  const plan::MotionPlan& plan() const { return plan_; }
  plan::MotionPlan& mutable_plan() { return plan_; }
  bool done() const { return done_; }
  bool failed() const { return failed_; }
  bool reached_goal() const { return done_ && !failed_; }
  // Why a failed planner stopped, one line: "stalled at CoM x 0.61 m: ..." (the stall rule, or
  // max_holds infeasible cycles in a row), or "out of planned time ..." (max_course_time);
  // empty otherwise.
  const std::string& stop_reason() const { return stop_reason_; }
  // The CoM's x (world) where the planner stopped (the predicted state at the stop).
  double stop_x() const { return stop_x_; }
  // Start time of the last committed preview phase (the one executing while the next is planned).
  double last_commit_start() const { return last_commit_start_; }
  const PreviewStart& predicted() const { return state_; }
  const CoupledParams& params() const { return planner_.params(); }

  // Reports.
  const std::vector<double>& cycle_seconds() const { return cycle_seconds_; }
  const std::vector<long>& cycle_evaluations() const { return cycle_evals_; }
  const std::vector<CycleChoice>& cycle_choices() const { return cycle_choices_; }
  const std::vector<Touchdown>& touchdowns() const { return touchdowns_; }
  // CoP at every committed phase boundary (linear in between), with its time.
  const std::vector<std::pair<double, Vec2>>& cop_path() const { return cop_path_; }
  // Support polygon (stance feet, xy) of every committed preview phase.
  const std::vector<std::vector<Vec2>>& support_polygons() const { return polygons_; }
  // The last optimized cycle (its cost terms say why a cycle was infeasible).
  const CycleResult& last_cycle() const { return last_cycle_; }
  int holds() const { return holds_total_; }
  int infeasible_cycles() const { return infeasible_; }
  int retries() const { return retries_; }
  // The CMA-ES work of all cycles so far.
  const CycleWork& work() const { return work_; }
  // Planned CoM speed along the course over the walking part, from the 4th touch-down to the
  // 4th last (no launch, no stop), m/s; 0 with 8 or fewer touch-downs.
  double steady_speed() const;

 private:
  void commit(const preview::PhaseRollout& ph);
  void rest(const Vec2& target, double duration);
  // Stops the horizon (failed) with `reason` and what the last full-speed cycle tells.
  void give_up(const std::string& reason);

  const terrain::TerrainModel& terrain_;
  CoupledPlanner planner_;
  PreviewStart state_;
  Vec2 goal_;
  Vec2 course_dir_ = Vec2::UnitX();  // start → goal, unit
  Vec2 t0_com_ = Vec2::Zero();       // the start's CoM (the stall rule's progress origin)
  VecX x_;
  plan::MotionPlan plan_;
  double t0_ = 0.0;
  double last_commit_start_ = 0.0;
  bool done_ = false, failed_ = false;
  int holds_ = 0, holds_total_ = 0, infeasible_ = 0, retries_ = 0;
  CycleResult last_cycle_;
  CycleWork work_;
  // The last committed cycle's phases (command feedback): CoM travel along the course and the
  // planner's command along it times the phase duration; a rest empties it.
  struct Committed {
    double travel = 0.0, commanded = 0.0;
  };
  std::array<Committed, preview::kNumSlots> committed_{};
  int committed_count_ = 0;
  double command_along_ = 0.0;  // of the cycle being committed
  // Stall rule: the best progress along the course so far, when and at which cycle it was made.
  StallParams stall_;
  double best_progress_ = 0.0, best_progress_t_ = 0.0;
  long cycles_ = 0, best_progress_cycle_ = 0;
  // The last cycle optimized at the commanded speed (before any slower retry): why the robot
  // could not go on (stop_reason).
  CostBreakdown full_cost_;
  bool full_feasible_ = true;
  VecX full_x_;
  Vec2 full_command_ = Vec2::Zero();
  std::string stop_reason_;
  double stop_x_ = 0.0;
  std::vector<double> cycle_seconds_;
  std::vector<long> cycle_evals_;
  std::vector<CycleChoice> cycle_choices_;
  std::vector<Touchdown> touchdowns_;
  std::vector<std::pair<double, Vec2>> cop_path_;
  std::vector<std::vector<Vec2>> polygons_;
};

// The closed loop's reference source: samples the committed plan every control tick and plans
// the next phase as soon as the last committed one starts executing.
class CoupledReferenceSource final : public plan::PlannerSource {
 public:
  CoupledReferenceSource(const CoupledParams& params, const terrain::TerrainModel& terrain,
                         const PreviewStart& start, const Vec2& goal,
                         const StallParams& stall = {});
  void reference(const RobotState& state, plan::Reference& ref) override;
  bool finished(double t) const override;
  const RecedingPlanner& planner() const { return planner_; }
  // plan::PlannerSource: the horizon's reports (each cycle replans from the latest map, so a map
  // change needs nothing more).
  const char* name() const override { return "coupled"; }
  bool reached_goal() const override { return planner_.reached_goal(); }
  const std::string& stop_reason() const override { return planner_.stop_reason(); }
  const std::vector<double>& planning_seconds() const override {
    return planner_.cycle_seconds();
  }
  const std::vector<plan::PlannedTouchdown>& planned_touchdowns() const override {
    return planner_.touchdowns();
  }

 private:
  RecedingPlanner planner_;
};

// The standing start of a plan: CoM, attitude and feet (world), at rest, CoP under the CoM.
PreviewStart preview_start(double t, const Vec3& com, const Vec3& rpy, const FootArray<Vec3>& feet);

}  // namespace quadstep::planners::coupled
