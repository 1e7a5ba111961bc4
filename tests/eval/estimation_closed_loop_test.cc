// The state estimator in the loop (issue 25): the EKF on the simulated IMU, encoders and
// torques, first only listening to a loop that reads the truth (its drift over 10 m of flat
// ground against the bars), then driving the controller and the planner.
#include <gtest/gtest.h>

#include <cmath>
#include <cstdio>
#include <string>

#include "quadstep/core/config.h"
#include "quadstep/core/paths.h"
#include "quadstep/eval/course_run.h"
#include "quadstep/eval/family_suite.h"
#include "quadstep/terrain/terrain_spec.h"

namespace quadstep {
namespace {

eval::CourseRun walk(const std::string& terrain, bool drives, const std::string& map = "exact",
                     int seed = 1) {
  Config cfg = Config::load_default();
  cfg.set("coupled.solver.seed=" + std::to_string(seed));
  cfg.set("estimation.sensors.seed=" + std::to_string(seed));
  eval::ScenarioOptions o;
  o.terrain = terrain;
  o.log = false;
  o.map = map;
  o.estimator = "ekf";
  o.estimator_drives = drives;
  const auto spec = terrain::TerrainSpec::load(o.terrain);
  o.goal_x = spec.goal().x();
  o.duration = eval::course_duration(spec, cfg);
  return eval::run_course(o, cfg);
}

double at(const nlohmann::json& j, const char* block, const char* key) {
  return j.at(block).at(key).get<double>();
}

// Open loop against the truth over 10 m of flat ground: horizontal drift ≤ 1 % of the distance,
// height ≤ 2 cm, roll/pitch ≤ 0.5°, velocity RMS ≤ 2 cm/s, and the roll and pitch gyro biases
// learned to 20 % (the run lasts well over 30 s). At three seeds of the planner and the sensors'
// noise, each held to the bars.
TEST(StateEstimation, OpenLoopOverTenMetresOfFlatGroundStaysWithinTheBars) {
  for (int seed = 1; seed <= 3; ++seed) {
    SCOPED_TRACE("seed " + std::to_string(seed));
    const eval::CourseRun r = walk(data_path("tests/data/terrains/flat_long.yaml").string(),
                                   /*drives=*/false, "exact", seed);
    const eval::RunMetrics& m = r.result.metrics;
    ASSERT_FALSE(m.fell) << m.stop_reason;
    ASSERT_TRUE(m.estimation.is_object());
    const nlohmann::json& e = m.estimation;
    std::printf(
        "seed %d: drift %.1f mm over %.2f m, height %.1f mm, roll/pitch max %.3f deg, velocity "
        "rms %.1f mm/s, gyro bias x %.5f (%.5f) y %.5f (%.5f)\n",
        seed, 1e3 * at(e, "horizontal_m", "end"), e.at("distance_m").get<double>(),
        1e3 * at(e, "height_m", "end"), at(e, "roll_pitch_deg", "max"),
        1e3 * at(e, "velocity_mps", "rms"), e["gyro_bias"]["estimated"][0].get<double>(),
        e["gyro_bias"]["true"][0].get<double>(), e["gyro_bias"]["estimated"][1].get<double>(),
        e["gyro_bias"]["true"][1].get<double>());
    const double distance = e.at("distance_m").get<double>();
    ASSERT_GE(distance, 10.0);
    ASSERT_GE(m.sim_time, 30.0);
    EXPECT_LE(at(e, "horizontal_m", "end"), 0.01 * distance);
    EXPECT_LE(at(e, "height_m", "end"), 0.02);
    EXPECT_LE(at(e, "roll_pitch_deg", "max"), 0.5);
    EXPECT_LE(at(e, "velocity_mps", "rms"), 0.02);
    for (int k = 0; k < 2; ++k) {  // roll and pitch rates
      const double est = e.at("gyro_bias").at("estimated")[k].get<double>();
      const double truth = e.at("gyro_bias").at("true")[k].get<double>();
      EXPECT_NEAR(est, truth, 0.2 * std::abs(truth)) << "gyro bias " << k;
    }
  }
}

// The estimate drives the WBC and the coupled planner across the stepping stones (exact map):
// crossed, the executed footholds within the paper's ~2 cm of the planned ones (median), and no
// sample of the simulated sensors rejected on a clean run.
TEST(StateEstimation, TheEstimateDrivesTheRobotAcrossTheSteppingStones) {
  const eval::CourseRun r = walk("stepping_stones", /*drives=*/true);
  const eval::RunMetrics& m = r.result.metrics;
  EXPECT_TRUE(r.crossed(0.1)) << r.verdict(0.1);
  const auto [median, max] = r.foothold_error();
  std::printf("foothold error median %.3f max %.3f m; %s\n", median, max,
              m.estimation.dump().c_str());
  EXPECT_LE(median, 0.02);
  EXPECT_EQ(m.estimation.at("rejected").at("imu_samples").get<long>(), 0);
  EXPECT_EQ(m.estimation.at("rejected").at("encoder_samples").get<long>(), 0);
  // The estimated contacts agree with MuJoCo's nearly always (they differ around touch-downs
  // and lift-offs, by the debounce and the force thresholds).
  EXPECT_LE(m.estimation.at("contact_disagreement_share").get<double>(), 0.05);
}

}  // namespace
}  // namespace quadstep
