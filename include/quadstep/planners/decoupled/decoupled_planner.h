#pragma once
// The decoupled motion and foothold planner (paper Sec. II-A, its refs [1, 2]; the baseline of
// Sec. VI-A and Table II): ARA* (optim::AraStar) on the body lattice to the goal → footholds
// along the body path in the crawl order → a fifth-order CoM per phase with the cart-table CoP in
// the shrunk support polygon (sliding-window QP) → a plan::MotionPlan with the trunk height and
// attitude from the support plane (the preview model's (4)-(7) rule) and the swings of
// plan::SwingTrajectory with the coupled planner's terrain clearance. Swing and four-leg
// durations are pre-configured (paper Sec. VI-A). DecoupledReferenceSource runs it in the loop:
// it plans once at the start and replans when a touch-down lands off its foothold or the map
// changes under a planned foothold.
#include <functional>
#include <string>
#include <vector>

#include "quadstep/optim/ara_star.h"
#include "quadstep/plan/motion_plan.h"
#include "quadstep/plan/planner_source.h"
#include "quadstep/planners/decoupled/body_lattice.h"
#include "quadstep/planners/decoupled/com_motion.h"
#include "quadstep/planners/decoupled/footholds.h"
#include "quadstep/planners/decoupled/params.h"

namespace quadstep::planners::decoupled {

// Where a plan starts: the CoM state, attitude and feet (sphere centres, world), the time, and
// the next leg to swing (index into FootholdParams::order).
struct DecoupledStart {
  double t = 0.0;
  Vec3 com_pos = Vec3(0.0, 0.0, 0.58), com_vel = Vec3::Zero(), com_acc = Vec3::Zero();
  Vec3 rpy = Vec3::Zero();
  FootArray<Vec3> feet{Vec3::Zero(), Vec3::Zero(), Vec3::Zero(), Vec3::Zero()};
  int next = 0;
  // Duration of the first four-leg phase, s (< 0: timing.launch, a start from rest). A replan
  // continues a walk already under way: one ordinary four-leg phase.
  double first_phase = -1.0;
  // From the coupled planner's standing start (planners::coupled::preview_start).
  static DecoupledStart from_preview(const preview::PreviewStart& s);
};

struct SearchIteration {
  double epsilon = 0.0, cost = 0.0, bound = 0.0, seconds = 0.0;
  long expansions = 0;
  bool complete = true;
};

struct DecoupledResult {
  bool reached_goal = false;
  std::string reason;  // empty when the goal was reached; otherwise the stage and where
  // Stage 1: the body path (poses, path[0] = the start) and the search.
  std::vector<Pose> body_path;
  bool path_found = false;
  double path_cost = 0.0, path_bound = 0.0;
  long expansions = 0;
  long states = 0;
  std::vector<SearchIteration> iterations;
  // Stage 2: the footholds (every step with its cost) and how the sequence ended.
  std::vector<Step> steps;
  bool footholds_complete = false;
  int held = 0, fallbacks = 0;
  double max_foothold_cost = 0.0;
  // Stage 3: the CoM QP and the plan's phases as it saw them (support polygons, durations).
  bool com_ok = false;
  ComReport com;
  std::vector<ComPhase> phases;
  plan::MotionPlan plan;
  Vec3 final_com = Vec3::Zero();
  // Planning time per stage and in total, s; first = the search's first solution.
  double seconds_first_solution = 0.0, seconds_path = 0.0, seconds_footholds = 0.0,
         seconds_com = 0.0, seconds_total = 0.0;
};

class DecoupledPlanner {
 public:
  DecoupledPlanner(const DecoupledParams& params, const terrain::TerrainModel& terrain);

  // Plans from `start` to the goal (the CoM's goal; the body pose's goal region is there with
  // the heading start → goal). The result stays valid until the next call.
  const DecoupledResult& plan(const DecoupledStart& start, const Vec2& goal);

  // The body pose of a CoM position with yaw (the CoM sits at com_offset in the base frame).
  Pose body_pose(const Vec2& com, double yaw) const;
  Vec2 com_of(const Pose& pose) const;
  BodyLattice& lattice() { return lattice_; }
  optim::AraStar& search() { return search_; }
  const DecoupledParams& params() const { return p_; }
  const DecoupledResult& result() const { return result_; }

 private:
  void build_plan(const DecoupledStart& start, const std::vector<ComSegment>& segs,
                  const std::vector<double>& yaw_end, const std::vector<FootArray<Vec3>>& feet_end);

  DecoupledParams p_;
  const terrain::TerrainModel& terrain_;
  BodyLattice lattice_;
  optim::AraStar search_;
  FootholdPlanner footholds_;
  ComPlanner com_;
  Vec2 com_offset_ = Vec2::Zero();
  DecoupledResult result_;
};

// A replan and why.
struct ReplanEvent {
  double t = 0.0;
  std::string why;
  bool ok = false;  // the new plan replaced the old one
};

// The closed loop's reference source: plans the whole course at the start and samples it every
// control tick; replans from the current reference state at the start of a four-leg phase (all
// feet down) when
// - the touch-down that began it landed farther than replan_foothold_error from its planned
//   foothold (measured with `feet`, the robot's foot positions from its state; none: no check),
// - map_changed() found a planned foothold ahead unknown or at or above the terrain threshold,
// - or, with a plan that stops short of the goal (its footholds ran into ground the map does not
//   know yet), the map changed at all: the sensed map grows as the robot walks.
class DecoupledReferenceSource final : public plan::PlannerSource {
 public:
  using FeetFn = std::function<FootArray<Vec3>(const RobotState&)>;
  DecoupledReferenceSource(const DecoupledParams& params, const terrain::TerrainModel& terrain,
                           const DecoupledStart& start, const Vec2& goal, FeetFn feet = {});
  void reference(const RobotState& state, plan::Reference& ref) override;
  bool finished(double t) const override;
  // The map under the plan changed (the loop calls it after a map update).
  void map_changed() override;

  // plan::PlannerSource.
  const char* name() const override { return "decoupled"; }
  bool reached_goal() const override { return reached_; }
  const std::string& stop_reason() const override { return stop_reason_; }
  const std::vector<double>& planning_seconds() const override { return seconds_; }
  const std::vector<plan::PlannedTouchdown>& planned_touchdowns() const override {
    return touchdowns_;
  }

  const plan::MotionPlan& plan() const { return plan_; }
  const DecoupledResult& first_result() const { return first_; }
  const DecoupledPlanner& planner() const { return planner_; }
  const std::vector<ReplanEvent>& replans() const { return replans_; }

 private:
  void replan(const RobotState& state, int phase, const FootArray<Vec3>& feet,
              const std::string& why);
  // Takes `r` as the plan from time t on: its touch-downs after t replace the old ones.
  void adopt(const DecoupledResult& r, double t);

  DecoupledPlanner planner_;
  const terrain::TerrainModel& terrain_;
  Vec2 goal_;
  FeetFn feet_;
  plan::MotionPlan plan_;
  DecoupledResult first_;
  int checked_phase_ = 0;  // four-leg phases up to this one have had their touch-down checked
  bool map_dirty_ = false;
  bool reached_ = false;
  std::string stop_reason_;
  std::vector<double> seconds_;
  std::vector<plan::PlannedTouchdown> touchdowns_;
  std::vector<ReplanEvent> replans_;
};

}  // namespace quadstep::planners::decoupled
