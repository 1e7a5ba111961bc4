#include "quadstep/eval/run_recorder.h"

#include <algorithm>
#include <cmath>
#include <cstdio>

#include "quadstep/core/math.h"
#include "quadstep/core/paths.h"

namespace quadstep::eval {

// Table II's figures (docs/metrics.md); NaN (undefined) is written as null.
nlohmann::json RunMetrics::table2_json() const {
  nlohmann::json j;
  j["robot_mass_kg"] = robot_mass;
  j["com_travel_m"] = com_travel;
  j["joint_work_J"] = joint_work;
  j["joint_positive_work_J"] = joint_positive_work;
  j["mcot"] = mcot;
  j["mcot_positive"] = mcot_positive;
  j["mcot_planner"] = mcot_planner;
  j["mcot_planner_eq11"] = mcot_planner_eq11;
  j["executed_phases"] = executed_phases;
  j["mcot_per_speed"] = mcot_per_speed;
  j["walking_speed"] = walking_speed;
  j["walking_time"] = walking_time;
  j["footholds_per_metre"] = footholds_per_metre;
  if (touchdowns >= 0) j["touchdowns"] = touchdowns;
  if (course_judged) {
    j["foothold_error_median"] = foothold_error_median;
    j["foothold_error_max"] = foothold_error_max;
    j["paper_success"] = paper_success;
    j["gap_steps"] = gap_steps;
    j["crossed"] = crossed;
  }
  return j;
}

nlohmann::json RunMetrics::to_json() const {
  nlohmann::json j = {{"terrain", terrain},
                      {"controller", controller},
                      {"planner", planner},
                      {"sim_time_s", sim_time},
                      {"wall_time_s", wall_time},
                      {"real_time_factor", real_time_factor},
                      {"base_height_min_m", base_height_min},
                      {"base_height_max_m", base_height_max},
                      {"fell", fell},
                      {"diverged", diverged},
                      {"stop_reason", stop_reason},
                      {"com_error_mean_m", com_error_mean},
                      {"com_error_rms_m", com_error_rms},
                      {"com_error_max_m", com_error_max},
                      {"swing_error_rms_m", swing_error_rms},
                      {"swing_error_max_m", swing_error_max},
                      {"max_joint_speed_radps", max_joint_speed},
                      {"joint_speed_violations", joint_speed_violations},
                      {"max_stance_slip_m", max_slip},
                      {"max_foot_drift_m", max_foot_drift},
                      {"torque_limit_violations", torque_limit_violations},
                      {"friction_cone_violations", friction_cone_violations},
                      {"max_torque_ratio", max_torque_ratio},
                      {"max_torque_step_Nm", max_torque_step},
                      {"max_friction_ratio", max_friction_ratio},
                      {"controller_failures", controller_failures},
                      {"controller_tick_us",
                       {{"median", tick_median_us}, {"p99", tick_p99_us}, {"max", tick_max_us}}},
                      {"distance_x_m", distance_x},
                      {"average_speed_mps", average_speed},
                      {"start_base", {start_base.x(), start_base.y(), start_base.z()}},
                      {"end_base", {end_base.x(), end_base.y(), end_base.z()}}};
  if (touchdowns >= 0) {
    j["touchdowns"] = touchdowns;
    j["max_touchdown_cost"] = max_touchdown_cost;
  }
  j.update(table2_json());
  if (course_judged)
    j["course"] = {{"crossed", crossed},
                   {"result", course_result},
                   {"planner_reached_goal", planner_reached},
                   {"goal_x_m", goal_x},
                   {"com_x_end_m", x_end}};
  if (!map.is_null()) j["map"] = map;
  if (!estimation.is_null()) j["estimation"] = estimation;
  return j;
}

RunRecorder::RunRecorder(const sim::World& world, double log_rate_hz, bool estimating)
    : world_(world), work_(world.model()), detector_(world.terrain()), estimating_(estimating) {
  const mjtNum* g = world.model()->opt.gravity;
  gravity_ = std::sqrt(g[0] * g[0] + g[1] * g[1] + g[2] * g[2]);
  m_.robot_mass = robot_mass(world.model());
  // The joint speed limit the controller enforces (MuJoCo itself has none).
  const int vlim = mj_name2id(world.model(), mjOBJ_NUMERIC, "joint_velocity_limit");
  if (vlim >= 0 && world.model()->numeric_size[vlim] >= 1)
    joint_speed_limit_ = world.model()->numeric_data[world.model()->numeric_adr[vlim]];
  log_period_ = log_rate_hz > 0 ? 1.0 / log_rate_hz : -1.0;
  if (log_period_ > 0) {
    csv_ =
        "t,base_x,base_y,base_z,roll,pitch,yaw,com_x,com_y,com_z,com_ref_x,com_ref_y,com_ref_z,"
        "contact_lf,contact_rf,contact_lh,contact_rh";
    for (Foot f : kFeet)
      for (const char* j : {"haa", "hfe", "kfe"})
        csv_ += ",tau_" + std::string(foot_name(f)) + "_" + j;
    for (Foot f : kFeet) csv_ += ",fz_" + std::string(foot_name(f));
    for (Foot f : kFeet)
      for (const char* axis : {"x", "y", "z"})
        csv_ += ",foot_" + std::string(foot_name(f)) + "_" + axis;
    // Joint positions and velocities, so the joint work can be recomputed from the log.
    for (const char* prefix : {"q_", "qd_"})
      for (Foot f : kFeet)
        for (const char* j : {"haa", "hfe", "kfe"}) {
          csv_ += ',';
          csv_ += prefix;
          csv_ += foot_name(f);
          csv_ += '_';
          csv_ += j;
        }
    // The estimate beside the truth: base position, attitude, velocity and the contacts.
    if (estimating_) {
      csv_ += ",est_x,est_y,est_z,est_roll,est_pitch,est_yaw,est_vx,est_vy,est_vz";
      for (Foot f : kFeet) csv_ += ",est_contact_" + std::string(foot_name(f));
    }
    csv_ += "\n";
  }
}

// (11) on the executed motion: the phase that ends now adds the point mass's kinetic energy at
// its end (per kg) and its own term ½ ‖ẋ‖² / (g d_phase), d_phase floored at 1 cm as the planner
// floors it (PreviewProblem::cost_bound).
void RunRecorder::end_phase(const Vec3& com, const Vec3& com_vel) {
  const double k = 0.5 * com_vel.head<2>().squaredNorm();
  phase_energy_ += k;
  phase_cot_sum_ += k / (gravity_ * std::max((com - phase_start_com_).head<2>().norm(), 0.01));
  ++m_.executed_phases;
}

void RunRecorder::observe(const sim::StepSample& s) {
  const control::RobotState& st = s.state;
  if (s.estimate && s.estimator) estimation_.observe(st, *s.estimate, *s.estimator, world_);
  const double ground = world_.terrain().height(st.q[0], st.q[1]);
  const double base_h = st.q[2] - (std::isfinite(ground) ? ground : 0.0);
  if (first_) {
    m_.base_height_min = m_.base_height_max = base_h;
    m_.start_base = st.q.head<3>();
    first_ = false;
  }
  m_.base_height_min = std::min(m_.base_height_min, base_h);
  m_.base_height_max = std::max(m_.base_height_max, base_h);
  m_.end_base = st.q.head<3>();
  ++steps_;

  // The CoM: where it started, where it is, its velocity over the step just taken (the state is
  // at the step's end).
  const Vec3 com = world_.com_position();
  if (steps_ == 1) com_start_ = com_prev_ = com;
  const double dt = world_.timestep();
  const Vec3 com_vel = (com - com_prev_) / dt;
  com_prev_ = com_end_ = com;
  com_vel_ = com_vel;

  // Joint work at the physics rate (JointWork: τ of the step times q̇ at its end = τ Δq / h).
  work_.observe(world_.data(), dt);

  // Touch-downs and their lift-offs; the walking part's ends. A foot cannot lift off and touch
  // down in one step, so the CoM at this foot's lift-off was recorded at an earlier step.
  if (detector_.update(st.t, world_)) {
    walk_end_com_ = com;
    const Touchdown& td = detector_.touchdowns().back();
    if (detector_.liftoffs().back() < walk_start_t_) {
      walk_start_t_ = detector_.liftoffs().back();
      walk_start_com_ = com_at_liftoff_[idx(td.foot)];
    }
  }
  for (Foot f : kFeet)
    if (detector_.lifted(f)) com_at_liftoff_[idx(f)] = com;

  // Executed phases: the reference's phase index changes at each phase boundary.
  if (s.ref.phase_index != phase_) {
    if (phase_ >= 0) end_phase(com, com_vel);
    phase_ = s.ref.phase_index;
    phase_start_com_ = com;
  }

  // CoM tracking against the reference the controller was given.
  if ((s.ref.phase_index >= 0)) {
    const double e = (com - s.ref.com_pos).norm();
    com_err_sum_ += e;
    com_err_sq_sum_ += e * e;
    ++com_samples_;
    m_.com_error_max = std::max(m_.com_error_max, e);
  }

  // Swing-foot tracking against the same reference.
  if (s.ref.phase_index >= 0)
    for (Foot f : kFeet) {
      if (s.ref.in_contact[idx(f)]) continue;
      const double e = (world_.foot_position(f) - s.ref.foot_pos[idx(f)]).norm();
      swing_err_sq_sum_ += e * e;
      ++swing_samples_;
      m_.swing_error_max = std::max(m_.swing_error_max, e);
    }

  // Measured joint speeds against the limit.
  double joint_speed = 0;
  for (int j = 0; j < kNumJoints; ++j) joint_speed = std::max(joint_speed, std::abs(st.v[6 + j]));
  m_.max_joint_speed = std::max(m_.max_joint_speed, joint_speed);
  m_.joint_speed_violations += joint_speed > joint_speed_limit_ ? 1 : 0;

  // Measured torques (actuator forces) against the model's limits.
  const mjModel* m = world_.model();
  const mjData* d = world_.data();
  bool torque_violation = false;
  for (int a = 0; a < m->nu; ++a) {
    const double limit = m->actuator_ctrlrange[2 * a + 1];
    const double ratio = std::abs(d->actuator_force[a]) / limit;
    m_.max_torque_ratio = std::max(m_.max_torque_ratio, ratio);
    torque_violation |= ratio > 1.0 + 1e-9;
  }
  m_.torque_limit_violations += torque_violation ? 1 : 0;
  for (int a = 0; a < std::min(m->nu, kNumJoints); ++a) {
    // From the third step: the first one goes from the unactuated initial state to the first
    // command, which is not a jump the controller made.
    if (steps_ > 2)
      m_.max_torque_step =
          std::max(m_.max_torque_step, std::abs(d->actuator_force[a] - last_tau_[a]));
    last_tau_[a] = d->actuator_force[a];
  }

  // Friction cones and slip from the contacts MuJoCo solved.
  const auto& contacts = world_.foot_contacts();
  bool cone_violation = false;
  for (Foot f : kFeet) {
    const sim::FootContact& c = contacts[idx(f)];
    const Vec3 p = world_.foot_position(f);
    if (c.active && c.force.dot(c.normal) > 5.0) {
      const double fn = c.force.dot(c.normal);
      const double ft = (c.force - fn * c.normal).norm();
      const double ratio = ft / (c.friction * fn);
      m_.max_friction_ratio = std::max(m_.max_friction_ratio, ratio);
      cone_violation |= ratio > 1.01;
      if (!in_contact_[idx(f)]) {
        anchor_[idx(f)] = p;
        slid_[idx(f)] = 0.0;
      }
      slid_[idx(f)] += c.slip_velocity.norm() * world_.timestep();
      m_.max_slip = std::max(m_.max_slip, slid_[idx(f)]);
      m_.max_foot_drift = std::max(m_.max_foot_drift, (p - anchor_[idx(f)]).head<2>().norm());
      in_contact_[idx(f)] = true;
    } else {
      in_contact_[idx(f)] = false;
    }
  }
  m_.friction_cone_violations += cone_violation ? 1 : 0;

  if (log_period_ > 0 && st.t + 1e-9 >= next_log_) {
    next_log_ += log_period_;
    const Vec3 rpy = matrix_to_rpy(Quat(st.q[3], st.q[4], st.q[5], st.q[6]).toRotationMatrix());
    char buf[128];
    auto add = [&](double v) {
      std::snprintf(buf, sizeof(buf), ",%.6g", v);
      csv_ += buf;
    };
    std::snprintf(buf, sizeof(buf), "%.4f", st.t);
    csv_ += buf;
    for (int i = 0; i < 3; ++i) add(st.q[i]);
    for (int i = 0; i < 3; ++i) add(rpy[i]);
    for (int i = 0; i < 3; ++i) add(com[i]);
    for (int i = 0; i < 3; ++i) add((s.ref.phase_index >= 0) ? s.ref.com_pos[i] : NAN);
    for (Foot f : kFeet) add(contacts[idx(f)].active ? 1 : 0);
    for (int a = 0; a < m->nu; ++a) add(d->actuator_force[a]);
    for (Foot f : kFeet) add(contacts[idx(f)].force.z());
    for (Foot f : kFeet) {
      const Vec3 p = world_.foot_position(f);
      for (int i = 0; i < 3; ++i) add(p[i]);
    }
    for (int j = 0; j < kNumJoints; ++j) add(st.q[7 + j]);
    for (int j = 0; j < kNumJoints; ++j) add(st.v[6 + j]);
    if (estimating_) {
      if (s.estimate && s.estimator) {
        const RobotState& e = *s.estimate;
        const Vec3 erpy = matrix_to_rpy(Quat(e.q[3], e.q[4], e.q[5], e.q[6]).toRotationMatrix());
        for (int i = 0; i < 3; ++i) add(e.q[i]);
        for (int i = 0; i < 3; ++i) add(erpy[i]);
        for (int i = 0; i < 3; ++i) add(e.v[i]);
        for (Foot f : kFeet) add(s.estimator->contact()[idx(f)] ? 1 : 0);
      } else {
        for (int i = 0; i < 13; ++i) add(NAN);
      }
    }
    csv_ += "\n";
  }
}

RunMetrics RunRecorder::finish(const sim::RunSummary& summary,
                               const control::ControllerStats& stats) {
  m_.sim_time = summary.sim_time;
  m_.wall_time = summary.wall_time;
  m_.real_time_factor = summary.wall_time > 0 ? summary.sim_time / summary.wall_time : 0;
  m_.fell = summary.fell;
  m_.diverged = summary.diverged;
  m_.stop_reason = summary.stop_reason;
  m_.controller_failures = stats.failures;
  if (estimating_) m_.estimation = estimation_.to_json();
  if (com_samples_ > 0) {
    m_.com_error_mean = com_err_sum_ / com_samples_;
    m_.com_error_rms = std::sqrt(com_err_sq_sum_ / com_samples_);
  }
  if (swing_samples_ > 0) m_.swing_error_rms = std::sqrt(swing_err_sq_sum_ / swing_samples_);
  std::vector<double> ticks = summary.tick_us;
  if (!ticks.empty()) {
    std::sort(ticks.begin(), ticks.end());
    m_.tick_median_us = ticks[ticks.size() / 2];
    m_.tick_p99_us = ticks[std::min(ticks.size() - 1, ticks.size() * 99 / 100)];
    m_.tick_max_us = ticks.back();
  }
  m_.distance_x = m_.end_base.x() - m_.start_base.x();
  m_.average_speed = m_.sim_time > 0 ? m_.distance_x / m_.sim_time : 0;

  // Table II (docs/metrics.md): the cost of transport over the CoM's horizontal travel d.
  const double d = (com_end_ - com_start_).head<2>().norm();
  const double mgd = m_.robot_mass * gravity_ * d;
  m_.com_travel = d;
  m_.joint_work = work_.absolute();
  m_.joint_positive_work = work_.positive();
  if (d > 0 && mgd > 0) {
    m_.mcot = work_.absolute() / mgd;
    m_.mcot_positive = work_.positive() / mgd;
    // The phase still executing at the end ends there, at the last step's velocity.
    if (phase_ >= 0) end_phase(com_end_, com_vel_);
    phase_ = -1;
    // ½ m ‖ẋ‖² per phase, summed, over m g d; the planner's own sum (11) beside it.
    m_.mcot_planner = phase_energy_ / (gravity_ * d);
    m_.mcot_planner_eq11 = phase_cot_sum_;
  }
  m_.touchdowns = static_cast<long>(detector_.touchdowns().size());
  m_.max_touchdown_cost = detector_.max_cost();
  if (d > 0) m_.footholds_per_metre = m_.touchdowns / d;
  // The walking part (the paper's average speed): first lift-off to last touch-down.
  if (!detector_.touchdowns().empty()) {
    m_.walking_time = detector_.last_touchdown() - detector_.first_liftoff();
    if (m_.walking_time > 0)
      m_.walking_speed = (walk_end_com_ - walk_start_com_).head<2>().norm() / m_.walking_time;
    // Table II's "MCoT / speed [s/cm]": the speed in cm/s.
    if (std::isfinite(m_.mcot) && m_.walking_speed > 0)
      m_.mcot_per_speed = m_.mcot / (100.0 * m_.walking_speed);
  }
  return m_;
}

void write_run_outputs(const std::filesystem::path& dir, const RunMetrics& metrics,
                       const std::string& csv) {
  std::filesystem::create_directories(dir);
  if (!csv.empty()) write_file_atomic(dir / "log.csv", csv);
  write_file_atomic(dir / "metrics.json", metrics.to_json().dump(2) + "\n");
}

}  // namespace quadstep::eval
