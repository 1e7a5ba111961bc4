#pragma once
// RunRecorder: watches every step of a closed-loop run and turns it into the run's metrics
// (metrics.json) and time series (log.csv). It measures from the simulation (MuJoCo's contact
// forces and actuator torques), never from what the controller believes.
#include <filesystem>
#include <limits>
#include <nlohmann/json.hpp>
#include <string>
#include <vector>

#include "quadstep/eval/estimation_errors.h"
#include "quadstep/eval/joint_work.h"
#include "quadstep/eval/touchdowns.h"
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
  // Swing-foot tracking: the distance of each swinging foot (the reference says not in contact)
  // from its reference position, RMS over the swing samples and the maximum, m (issue 27: how
  // short a swing the controller can track).
  double swing_error_rms = 0, swing_error_max = 0;
  // Joint speeds: the largest |q̇| measured, rad/s, and the steps where one exceeds the model's
  // joint_velocity_limit (models/hyq/hyq.xml: 12 rad/s, the hydraulic joints').
  double max_joint_speed = 0;
  long joint_speed_violations = 0;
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
  // -1 = not counted (left out of the JSON). The RunRecorder counts them (its own detector);
  // the paper's "# of footholds" (Table II) counts the same steps, so there is no second key.
  long touchdowns = -1;
  double max_touchdown_cost = 0;
  // Table II (docs/metrics.md). Undefined figures are NaN (null in the JSON): a run without a
  // step has no walking part, a run without travel no cost of transport.
  double robot_mass = 0;  // kg, the robot's subtree in the simulated model
  double com_travel = 0;  // d: the CoM's horizontal travel, start to end (xy norm), m
  // Joint work from the simulated joints, every physics step: ∫ Σ |τ q̇| dt, ∫ Σ max(τ q̇, 0) dt.
  double joint_work = 0, joint_positive_work = 0;  // J
  double mcot = NAN, mcot_positive = NAN;          // work / (m g d)
  // The paper's point-mass estimate (11) on the executed CoM: ½ m ‖ẋ_xy‖² at the end of each
  // executed phase, summed and divided by m g d; and the planner's own sum (11) of per-phase
  // ½ ‖ẋ_xy‖² / (g d_phase) (d_phase ≥ 1 cm, as in PreviewProblem).
  double mcot_planner = NAN, mcot_planner_eq11 = NAN;
  long executed_phases = 0;
  // The walking part, first lift-off to last touch-down: its time (s), the CoM's horizontal
  // travel over it / that time (m/s), and MCoT ÷ that speed in the paper's unit, s/cm.
  double walking_time = NAN, walking_speed = NAN, mcot_per_speed = NAN;
  double footholds_per_metre = NAN;  // touch-downs / d
  // Executed touch-downs against the planner's footholds (eval::CourseRun::foothold_error), m,
  // and the paper's success (judged courses only; see CourseRecorder::finish).
  double foothold_error_median = NAN, foothold_error_max = NAN;
  bool paper_success = false;
  long gap_steps = 0;  // executed touch-downs in a gap (below the terrain's min_allowed_height)
  // The course's bar (eval::CourseRun::crossed: a coupled-planner run of `quadstep run`, `bench`,
  // `demo`); left out of the JSON when not judged. `course_result`: "crossed", or what failed.
  bool course_judged = false, crossed = false, planner_reached = false;
  double goal_x = 0, x_end = 0;
  std::string course_result;
  // The sensed map's figures (eval::MapStats::to_json) on map = "sensed"; null (left out) else.
  nlohmann::json map;
  // The state estimator's errors (eval::EstimationErrors::to_json) with --estimator ekf; null
  // (left out) with the truth.
  nlohmann::json estimation;

  nlohmann::json to_json() const;
  // Only the Table II keys of to_json() (mcot, walking_speed, footholds_per_metre, ...; the
  // judged course's foothold error and successes), for a summary such as bench.json's runs.
  nlohmann::json table2_json() const;
};

class RunRecorder {
 public:
  // `log_rate_hz` rows per simulated second in log.csv (0 = no log). `estimating`: the loop runs
  // on a state estimate; log.csv then has the estimate beside the truth (est_* columns) and the
  // metrics its errors.
  RunRecorder(const sim::World& world, double log_rate_hz, bool estimating = false);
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
  JointWork work_;
  TouchdownDetector detector_;
  double gravity_ = 9.81;
  Vec3 com_start_ = Vec3::Zero(), com_end_ = Vec3::Zero(), com_prev_ = Vec3::Zero();
  Vec3 com_vel_ = Vec3::Zero();  // over the last step
  // The walking part's ends: the CoM at each foot's last lift-off, at the first lift-off of a
  // counted touch-down, and at the last touch-down.
  FootArray<Vec3> com_at_liftoff_{};
  Vec3 walk_start_com_ = Vec3::Zero(), walk_end_com_ = Vec3::Zero();
  double walk_start_t_ = std::numeric_limits<double>::infinity();
  // The executed phases for (11): the reference's phase index, the CoM where it began.
  int phase_ = -1;
  Vec3 phase_start_com_ = Vec3::Zero();
  double phase_energy_ = 0, phase_cot_sum_ = 0;  // Σ ½ ‖ẋ‖² (per kg), Σ ½ ‖ẋ‖² / (g d_phase)
  void end_phase(const Vec3& com, const Vec3& com_vel);
  long steps_ = 0, com_samples_ = 0;
  double com_err_sum_ = 0, com_err_sq_sum_ = 0;
  long swing_samples_ = 0;
  double swing_err_sq_sum_ = 0;
  double joint_speed_limit_ = std::numeric_limits<double>::infinity();
  bool first_ = true;
  FootArray<bool> in_contact_{};
  FootArray<Vec3> anchor_{};
  FootArray<double> slid_{};
  VecJ last_tau_ = VecJ::Zero();
  bool estimating_ = false;
  EstimationErrors estimation_;
};

// Writes metrics.json and log.csv into `dir` (created), each through a temporary name.
void write_run_outputs(const std::filesystem::path& dir, const RunMetrics& metrics,
                       const std::string& csv);

}  // namespace quadstep::eval
