#pragma once
// One closed-loop course of a terrain-aware planner (plan::PlannerSource: the coupled planner of
// Sec. IV or the decoupled one of Sec. II-A) and the whole-body controller, measured
// the way the closed-loop tests, the demo and `quadstep bench` count it: the executed touch-downs
// (eval::TouchdownDetector, costed on the exact terrain), the planner's own touch-downs and cycle
// times, the CoM's path, and the bar of a crossing.
#include <optional>
#include <string>
#include <utility>
#include <vector>

#include "quadstep/core/config.h"
#include "quadstep/eval/scenario.h"
#include "quadstep/eval/touchdowns.h"

namespace quadstep::plan {
class PlannerSource;
}

namespace quadstep::eval {

struct CourseRun {
  ScenarioResult result;           // metrics (fell, speeds, controller failures), log
  double goal_x = 0, x_end = 0;    // goal line and the CoM's x at the end, m
  bool planner_reached = false;    // the planner stopped at its goal
  std::vector<Touchdown> touchdowns;  // executed, exact terrain cost
  std::vector<Touchdown> planned;     // the planner's, cost on the map it planned on
  std::vector<double> cycle_seconds;  // the planner's optimization times
  std::vector<std::pair<double, double>> com_x;  // (t, CoM x) at every physics step
  double touchdown_limit = 0.8;  // the terrain boundary (coupled.cost.terrain_constraint)
  // Why the planner stopped when it failed (PlannerSource::stop_reason; the coupled planner's
  // "stalled at CoM x ..." or "out of planned time ...", the decoupled planner's stage that
  // failed), empty otherwise.
  std::string planner_stop;
  double max_cost = 0;           // highest executed touch-down cost

  double max_touchdown_cost() const { return max_cost; }
  double plan_median_ms() const;
  double plan_max_ms() const;
  // Speed of the CoM from the 4th planned touch-down to the 4th last (no launch, no stop), m/s;
  // 0 with fewer than 9 planned touch-downs.
  double steady_speed() const;
  // Horizontal distance of each executed touch-down from the planned foothold of the same foot
  // whose planned time is nearest (within 0.5 s), median and max, m (the paper: about 2 cm).
  std::pair<double, double> foothold_error() const;
  // The bar of a course: no fall, the planner at its goal, the CoM within `goal_margin` of the
  // goal line, every executed touch-down below the terrain boundary, no controller failure.
  bool crossed(double goal_margin) const;
  // "crossed", or the first part of the bar that failed, in words (fell, controller failures, a
  // touch-down above the boundary, the planner short of its goal, the CoM short of the goal line).
  std::string verdict(double goal_margin) const;
  // A failed course's class and place: kind "fell", "controller" (WBC failures), "touchdown" (an
  // executed touch-down at or above the terrain boundary; x is that touch-down's), "stalled" (the
  // planner gave up without progress: its stall rule or max_holds), "short" (anything else short
  // of the goal); x the CoM's at the end otherwise; detail = verdict(). Kind "" when crossed.
  struct Failure {
    std::string kind;
    double x = 0.0;
    std::string detail;
  };
  Failure failure(double goal_margin) const;

  // Executed touch-downs in a gap: on ground below the terrain's min_allowed_height (none without
  // one), i.e. the exact terrain under the foot centre below it and the foot's lowest point
  // (centre z − radius) below it too (a foot on a stone's edge, its centre over the gap, is not in
  // the gap). Filled by CourseRecorder::finish.
  long gap_steps = 0;
  // Success as the paper defines it (Sec. V-A: "crosses the various obstacles of the terrain,
  // e.g. it does not make a step in the gap, reaches torque limits"): no fall, the CoM past the
  // goal line less `goal_margin`, no step in a gap, no joint torque at its limit (measured
  // max |τ|/τ_max below 1 − 1e-6: the actuators clamp at the limit, so reaching it is the
  // event). Beside crossed(), which also wants the planner at its goal, no touch-down above the
  // terrain boundary and no controller failure.
  bool paper_success(double goal_margin) const;
};

// The touch-downs of `touchdowns` in a gap of `terrain` (CourseRun::gap_steps).
long count_gap_steps(const std::vector<Touchdown>& touchdowns, const terrain::TerrainSpec& terrain,
                     double foot_radius);

// The measurements of a course on a Scenario about to run with a terrain-aware planner: construct
// it before Scenario::run (it wraps the reference source to read the planner's reports through
// plan::PlannerSource), hand every step to observe(), and finish() with the run's result.
// run_course is a Scenario with one.
class CourseRecorder {
 public:
  CourseRecorder(Scenario& scenario, const ScenarioOptions& options, const Config& config);
  CourseRecorder(const CourseRecorder&) = delete;
  CourseRecorder& operator=(const CourseRecorder&) = delete;
  void observe(const sim::StepSample& s);
  // The course with `result` (its metrics gain the touch-downs and the bar, `goal_margin`).
  CourseRun finish(ScenarioResult result, double goal_margin);
  // While running: the goal line, the executed touch-downs so far.
  double goal_x() const { return out_.goal_x; }
  std::size_t touchdowns() const { return detector_.touchdowns().size(); }
  // While running: the planner's touch-downs committed so far (the video's planned footholds).
  const std::vector<Touchdown>& planned() const { return out_.planned; }

 private:
  Scenario& scenario_;
  const plan::PlannerSource* planner_ = nullptr;
  TouchdownDetector detector_;
  CourseRun out_;
};

// Runs `options` with the WBC and its planner (a registered planner, planners/registry.h; the
// coupled planner when it names none or the scripted crawl).
CourseRun run_course(ScenarioOptions options, const Config& config);

// A course of the closed-loop suite (config/bench.yaml bench.courses): a built-in terrain (or a
// YAML file), the simulated time allowed, s, and the goal x, m (none: the terrain's).
struct BenchCourse {
  std::string terrain;
  double duration = 0;
  std::optional<double> goal;
};
// bench.courses, checked (each entry a map with a known terrain and a positive duration): a bad
// entry is a one-line input error naming the file, the entry and the problem.
std::vector<BenchCourse> load_bench_courses(const Config& config);

// A push campaign's pushes for one run (config/bench.yaml pushes.*; none when pushes.count is 0):
// count pushes of `force` N for `duration` s, horizontal directions uniform in [0, 2π), times
// uniform in the walking window [start, start + per_metre × (goal x − start x)], at least
// `spacing` apart, sorted; drawn from `seed` and the terrain's name, so every planner of a suite
// meets the same pushes. Throws InputError on out-of-range parameters.
std::vector<sim::Push> push_campaign(const Config& config, const std::string& terrain,
                                     std::optional<double> goal_x, int seed);

}  // namespace quadstep::eval
