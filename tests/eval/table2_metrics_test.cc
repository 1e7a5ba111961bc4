// The Table II figures of a run (issue 24) in a real closed loop: the coupled planner and the WBC
// across the flat course, every figure checked against what can be recomputed from the run's own
// records (log.csv at the physics rate, the CoM's path, the touch-downs), and the keys of
// metrics.json and the columns of log.csv the report reads.
#include <gtest/gtest.h>
#include <unistd.h>

#include <algorithm>
#include <cmath>
#include <cstdlib>
#include <cstring>
#include <filesystem>
#include <fstream>
#include <map>
#include <nlohmann/json.hpp>
#include <sstream>
#include <string>
#include <vector>

#include "quadstep/core/paths.h"
#include "quadstep/eval/course_run.h"
#include "quadstep/eval/run_recorder.h"
#include "quadstep/robot/robot_model.h"
#include "support/alloc_counter.h"

namespace quadstep {
namespace {

// The flat course at solver seed 1, logged at the physics rate (one log row per step).
eval::CourseRun flat_run() {
  const eval::CourseRun run = [] {
    Config cfg = Config::load_default();
    cfg.set("sim.log_rate_hz=1000");
    eval::ScenarioOptions o;
    o.terrain = "flat";
    o.duration = 40.0;  // config/bench.yaml's flat course
    o.log = true;
    o.map = "exact";
    return eval::run_course(o, cfg);
  }();
  return run;
}

// The columns of log.csv whose names start with one of `prefixes`, by name (the others are only
// counted, so each row is checked for its width).
std::map<std::string, std::vector<double>> parse_csv(const std::string& csv,
                                                     const std::vector<std::string>& prefixes) {
  std::istringstream in(csv);
  std::string line;
  std::getline(in, line);
  std::vector<std::string> names;
  std::vector<bool> wanted;
  std::stringstream header(line);
  for (std::string c; std::getline(header, c, ',');) {
    names.push_back(c);
    wanted.push_back(std::any_of(prefixes.begin(), prefixes.end(),
                                 [&](const std::string& p) { return c.rfind(p, 0) == 0; }));
  }
  std::map<std::string, std::vector<double>> cols;
  while (std::getline(in, line)) {
    // Fields split by hand (strtod): 30 000 rows of 70 fields at the physics rate.
    std::size_t k = 0;
    for (const char* c = line.c_str();; ++k) {
      const char* end = std::strchr(c, ',');
      if (k < names.size() && wanted[k]) cols[names[k]].push_back(std::strtod(c, nullptr));
      if (end == nullptr) break;
      c = end + 1;
    }
    EXPECT_EQ(k + 1, names.size()) << "a row of " << k + 1 << " fields";
  }
  return cols;
}

const char* const kJoints[] = {"lf_haa", "lf_hfe", "lf_kfe", "rf_haa", "rf_hfe", "rf_kfe",
                               "lh_haa", "lh_hfe", "lh_kfe", "rh_haa", "rh_hfe", "rh_kfe"};

// The joint work recomputed from log.csv (τ and q̇ of every physics step) is the recorder's, to
// the log's 6 significant digits; so are the MCoT figures, over the CoM's travel in the log.
void check_joint_work_and_mcot(const eval::CourseRun& r) {
  const eval::RunMetrics& m = r.result.metrics;
  ASSERT_TRUE(r.crossed(1.0)) << m.course_result;
  const auto cols = parse_csv(r.result.csv, {"tau_", "qd_", "com_x", "com_y"});
  double work = 0, positive = 0;
  for (const char* j : kJoints) {
    const auto& tau = cols.at(std::string("tau_") + j);
    const auto& qd = cols.at(std::string("qd_") + j);
    ASSERT_EQ(tau.size(), qd.size());
    for (std::size_t k = 0; k < tau.size(); ++k) {
      work += std::abs(tau[k] * qd[k]) * 1e-3;
      positive += std::max(tau[k] * qd[k], 0.0) * 1e-3;
    }
  }
  std::printf(
      "joint work %.2f J (log %.2f J), positive %.2f J, CoM travel %.3f m, mass %.2f kg: "
      "MCoT %.3f, positive %.3f, point-mass %.4f (eq. 11 sum %.3f over %ld phases)\n",
      m.joint_work, work, m.joint_positive_work, m.com_travel, m.robot_mass, m.mcot,
      m.mcot_positive, m.mcot_planner, m.mcot_planner_eq11, m.executed_phases);
  EXPECT_NEAR(work, m.joint_work, 1e-4 * m.joint_work);
  EXPECT_NEAR(positive, m.joint_positive_work, 1e-4 * m.joint_positive_work);
  // d: the CoM's horizontal travel, first row to last.
  const auto& cx = cols.at("com_x");
  const auto& cy = cols.at("com_y");
  const double d = std::hypot(cx.back() - cx.front(), cy.back() - cy.front());
  EXPECT_NEAR(m.com_travel, d, 1e-5);
  EXPECT_GT(m.com_travel, 2.0);  // the flat course is 2.5 m
  const double g = 9.81;
  EXPECT_NEAR(m.mcot, m.joint_work / (m.robot_mass * g * d), 1e-4 * m.mcot);
  EXPECT_NEAR(m.mcot_positive, m.joint_positive_work / (m.robot_mass * g * d), 1e-4 * m.mcot);
  const robot::RobotModel model(data_path("models/hyq/hyq.xml").string());
  EXPECT_NEAR(m.robot_mass, model.total_mass(), 1e-9);
  // Plausible: joint work is positive, the positive part less than all of it, the point-mass
  // estimate (kinetic energy only) far below the joint work.
  EXPECT_GT(m.mcot, 0.0);
  EXPECT_TRUE(std::isfinite(m.mcot));
  EXPECT_GT(m.mcot_positive, 0.0);
  EXPECT_LT(m.mcot_positive, m.mcot);
  EXPECT_GT(m.mcot_planner, 0.0);
  EXPECT_LT(m.mcot_planner, m.mcot);
  EXPECT_GT(m.executed_phases, static_cast<long>(r.touchdowns.size()));
}

// The walking part: from the first lift-off to the last touch-down. Its speed is the CoM's travel
// over it, as the CoM's x path of the course shows it, above the whole run's average (which counts
// the standing start and the stop); the footholds and their error against the plan.
void check_walking_speed_footholds_and_success(const eval::CourseRun& r) {
  const eval::RunMetrics& m = r.result.metrics;
  ASSERT_FALSE(r.touchdowns.empty());
  const double t_end = r.touchdowns.back().t;
  const double t_start = t_end - m.walking_time;
  std::printf(
      "walking %.2f..%.2f s (%.2f of %.2f s), %.4f m/s (whole run %.4f m/s); %ld "
      "footholds, %.2f per m; foothold error median %.2f max %.2f cm; MCoT/speed %.4f "
      "s/cm\n",
      t_start, t_end, m.walking_time, m.sim_time, m.walking_speed, m.average_speed, m.touchdowns,
      m.footholds_per_metre, 100 * m.foothold_error_median, 100 * m.foothold_error_max,
      m.mcot_per_speed);
  // The first touch-down comes one swing after the first lift-off (at least min_air 0.1 s).
  EXPECT_GE(r.touchdowns.front().t - t_start, 0.1);
  EXPECT_LT(r.touchdowns.front().t - t_start, 1.5);
  EXPECT_GT(t_start, 0.0);
  EXPECT_LT(m.walking_time, m.sim_time);
  // The CoM's x travel over the walking part, from the course's CoM path.
  auto x_at = [&](double t) {
    const auto it = std::lower_bound(r.com_x.begin(), r.com_x.end(), std::make_pair(t, -1e9));
    return it == r.com_x.end() ? r.com_x.back().second : it->second;
  };
  const double speed_x = (x_at(t_end) - x_at(t_start)) / m.walking_time;
  EXPECT_GT(m.walking_speed, 0.5 * speed_x);
  EXPECT_LT(m.walking_speed, 1.5 * speed_x);
  EXPECT_GT(m.walking_speed, m.average_speed);
  EXPECT_NEAR(m.mcot_per_speed, m.mcot / (100 * m.walking_speed), 1e-12);
  // Footholds: the course's executed touch-downs, per metre of the CoM's travel.
  EXPECT_EQ(m.touchdowns, static_cast<long>(r.touchdowns.size()));
  EXPECT_NEAR(m.footholds_per_metre, m.touchdowns / m.com_travel, 1e-9);
  // Foothold error as CourseRun computes it; on flat ground the feet land within 5 cm.
  const auto [median, max] = r.foothold_error();
  EXPECT_EQ(m.foothold_error_median, median);
  EXPECT_EQ(m.foothold_error_max, max);
  EXPECT_LE(median, max);
  EXPECT_LT(max, 0.05);
  // The flat course crossed by both definitions; no step in a gap (flat has none).
  EXPECT_TRUE(m.crossed);
  EXPECT_EQ(m.gap_steps, 0);
  EXPECT_TRUE(m.paper_success);
}

// metrics.json holds every Table II key the report reads; log.csv the joint columns.
void check_metrics_json_and_log_csv(const eval::CourseRun& r) {
  const std::filesystem::path dir =
      std::filesystem::temp_directory_path() / ("quadstep_table2_" + std::to_string(getpid()));
  eval::write_run_outputs(dir, r.result.metrics, r.result.csv);
  std::ifstream in(dir / "metrics.json");
  const nlohmann::json j = nlohmann::json::parse(in);
  for (const char* key :
       {"mcot", "mcot_positive", "mcot_planner", "mcot_per_speed", "walking_speed", "walking_time",
        "touchdowns", "footholds_per_metre", "foothold_error_median", "foothold_error_max",
        "paper_success", "crossed", "average_speed_mps"}) {
    ASSERT_TRUE(j.contains(key)) << key;
    EXPECT_FALSE(j[key].is_null()) << key;
  }
  EXPECT_DOUBLE_EQ(j["mcot"].get<double>(), r.result.metrics.mcot);
  // table2_json (for summaries such as bench.json's runs) is a part of metrics.json.
  const nlohmann::json t = r.result.metrics.table2_json();
  EXPECT_GE(t.size(), 17u);
  for (const auto& [key, value] : t.items()) EXPECT_EQ(j.at(key), value) << key;
  EXPECT_EQ(j["paper_success"].get<bool>(), r.result.metrics.paper_success);
  std::ifstream log(dir / "log.csv");
  std::string header;
  std::getline(log, header);
  for (const char* jn : kJoints)
    for (const char* prefix : {",tau_", ",q_", ",qd_"})
      EXPECT_NE(header.find(prefix + std::string(jn)), std::string::npos) << prefix << jn;
  std::filesystem::remove_all(dir);
}

// One run for the three (ctest runs each test in its own process: one run of the course, not
// three).
TEST(Table2Metrics, FlatCourseFiguresHoldAgainstTheRunsRecords) {
  const eval::CourseRun r = flat_run();
  {
    SCOPED_TRACE("joint work and MCoT");
    check_joint_work_and_mcot(r);
  }
  {
    SCOPED_TRACE("walking speed, footholds, success");
    check_walking_speed_footholds_and_success(r);
  }
  {
    SCOPED_TRACE("metrics.json and log.csv");
    check_metrics_json_and_log_csv(r);
  }
}

// The recorder's step allocates nothing without a log (its touch-downs are reserved).
TEST(Table2Metrics, RecorderStepAllocatesNothing) {
  const Config cfg = Config::load_default();
  const terrain::TerrainSpec flat = terrain::TerrainSpec::load("flat");
  sim::World world(flat, data_path(cfg.get<std::string>("sim.robot_model")).string());
  const robot::RobotModel model(data_path(cfg.get<std::string>("sim.robot_model")).string());
  world.reset(model.default_posture());
  eval::RunRecorder recorder(world, 0.0);
  const VecJ tau = VecJ::Zero();
  plan::Reference ref;
  ref.phase_index = 0;
  for (int k = 0; k < 50; ++k) {
    world.step(tau);
    const control::RobotState st = world.state();
    ref.phase_index = k / 10;  // phase changes too
    const sim::StepSample s{st, ref, tau, world, false};
    testing::AllocationCounter count;
    recorder.observe(s);
    ASSERT_EQ(count.count(), 0) << "step " << k;
  }
}

// A step in a gap: a touch-down on ground below the terrain's min_allowed_height, not one on a
// platform's edge with its centre over the gap; and the paper's success fails on it.
TEST(Table2Metrics, StepsInAGapAreTheOnesDownInIt) {
  const terrain::TerrainSpec gap = terrain::TerrainSpec::load("gap25");  // gap x 0.60..0.85
  const double r = 0.02;
  std::vector<eval::Touchdown> tds = {
      {1.0, Foot::LF, Vec3(0.30, 0.2, 0.02 + r), 0.0},         // on the start platform
      {2.0, Foot::RF, Vec3(0.61, -0.2, 0.02 + 0.5 * r), 0.0},  // on its edge, centre over the gap
      {3.0, Foot::LH, Vec3(0.72, 0.2, -0.12 + r), 1.0},        // down on the gap's bottom
      {4.0, Foot::RH, Vec3(1.20, -0.2, 0.02 + r), 0.0}};       // on the goal platform
  EXPECT_EQ(eval::count_gap_steps(tds, gap, r), 1);
  EXPECT_EQ(eval::count_gap_steps(tds, terrain::TerrainSpec::load("flat"), r), 0);
  eval::CourseRun run;
  run.goal_x = 1.45;
  run.x_end = 1.50;
  EXPECT_TRUE(run.paper_success(0.1));
  run.gap_steps = 1;
  EXPECT_FALSE(run.paper_success(0.1));
  run.gap_steps = 0;
  run.result.metrics.max_torque_ratio = 1.0;  // a joint at its torque limit
  EXPECT_FALSE(run.paper_success(0.1));
  run.result.metrics.max_torque_ratio = 0.9;
  run.x_end = 1.2;  // short of the goal line
  EXPECT_FALSE(run.paper_success(0.1));
}

}  // namespace
}  // namespace quadstep
