#pragma once
// RunRecorder: watches every step of a closed-loop run and turns it into the run's metrics
// (metrics.json) and time series (log.csv). It measures from the simulation (MuJoCo's contact
// forces and actuator torques), never from what the controller believes.
#include <filesystem>
#include <nlohmann/json.hpp>
#include <string>
#include <vector>

#include "quadstep/sim/runner.h"

namespace quadstep::eval {

struct RunMetrics {
  std::string terrain, controller, planner;
  double sim_time = 0, wall_time = 0, real_time_factor = 0;
  double base_height_min = 0, base_height_max = 0;  // base z above the terrain under it
  bool fell = false;
  bool diverged = false;
  std::string stop_reason;
  // Tracking (only over steps where the reference is valid).
  double com_error_mean = 0, com_error_max = 0, com_error_rms = 0;
  // Stance-foot slip: the largest distance a foot slides (its material point at the contact,
  // integrated over one continuous contact). A round foot also rolls, which moves its centre
  // without sliding: that is max_foot_drift, the largest horizontal drift of the foot centre
  // during one contact.
  double max_slip = 0;
  double max_foot_drift = 0;
  // Steps where a measured joint torque exceeds its limit, or a measured contact force leaves
  // its friction cone (tangential > μ·normal, 1 % tolerance for MuJoCo's soft contact).
  long torque_limit_violations = 0;
  long friction_cone_violations = 0;
  double max_torque_ratio = 0;  // max |τ| / τ_max measured
  // Largest change of a measured joint torque from one physics step to the next (N·m per step):
  // contact changes without torque jumps keep this small.
  double max_torque_step = 0;
  double max_friction_ratio = 0;  // max |f_t| / (μ f_n) over loaded contacts
  long controller_failures = 0;
  double tick_median_us = 0, tick_max_us = 0, tick_p99_us = 0;
  // Progress.
  double distance_x = 0, average_speed = 0;
  Vec3 start_base = Vec3::Zero(), end_base = Vec3::Zero();
  // Executed footholds (eval::TouchdownDetector) and the highest exact terrain cost among them;
  // -1 = not counted (left out of the JSON).
  long touchdowns = -1;
  double max_touchdown_cost = 0;
  // The course's bar (eval::CourseRun::crossed: a coupled-planner run of `quadstep run`, `bench`,
  // `demo`); left out of the JSON when not judged. `course_result`: "crossed", or what failed.
  bool course_judged = false, crossed = false, planner_reached = false;
  double goal_x = 0, x_end = 0;
  std::string course_result;
  // The sensed map's figures (eval::MapStats::to_json) on map = "sensed"; null (left out) else.
  nlohmann::json map;

  nlohmann::json to_json() const;
};

class RunRecorder {
 public:
  // `log_rate_hz` rows per simulated second in log.csv (0 = no log).
  RunRecorder(const sim::World& world, double log_rate_hz);
  void observe(const sim::StepSample& s);
  // Fills the metrics that need the run summary (times, fall, tick stats).
  RunMetrics finish(const sim::RunSummary& summary, const control::ControllerStats& stats);
  const std::string& csv() const { return csv_; }

 private:
  const sim::World& world_;
  double log_period_ = 0.01;
  double next_log_ = 0.0;
  std::string csv_;
  RunMetrics m_;
  long steps_ = 0, com_samples_ = 0;
  double com_err_sum_ = 0, com_err_sq_sum_ = 0;
  bool first_ = true;
  FootArray<bool> in_contact_{};
  FootArray<Vec3> anchor_{};
  FootArray<double> slid_{};
  VecJ last_tau_ = VecJ::Zero();
};

// Writes metrics.json and log.csv into `dir` (created), each through a temporary name.
void write_run_outputs(const std::filesystem::path& dir, const RunMetrics& metrics,
                       const std::string& csv);

}  // namespace quadstep::eval
