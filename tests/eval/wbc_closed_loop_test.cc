// The whole-body controller (Sec. V) proven in closed loop in MuJoCo, before any planner: push
// recovery, CoM tracking, crawling on flat ground and up a ramp, and contact forces on a 20°
// slope. Every figure is measured from the simulation (MuJoCo's contact forces and actuator
// torques), not from what the controller believes.
#include <gtest/gtest.h>
#include <unistd.h>

#include <cmath>
#include <filesystem>
#include <fstream>
#include <memory>

#include "quadstep/control/whole_body_controller.h"
#include "quadstep/eval/scenario.h"
#include "quadstep/sim/runner.h"

namespace quadstep {
namespace {

using eval::Scenario;
using eval::ScenarioOptions;

eval::ScenarioOptions wbc_options(const std::string& terrain, double duration) {
  ScenarioOptions o;
  o.terrain = terrain;
  o.controller = "wbc";
  o.planner = "none";
  o.duration = duration;
  o.log = false;
  return o;
}

// A plain 20° slope with the robot standing on it, friction 0.7 (paper Sec. VI-D).
std::string slope20_file() {
  const auto path = std::filesystem::temp_directory_path() /
                    ("quadstep_slope20_" + std::to_string(getpid()) + ".yaml");
  std::ofstream(path) << R"(name: slope20
description: a 20 degree slope to stand on
source: test
friction: 0.7
start: {x: 0.0, y: 0.0, yaw_deg: 0.0}
goal: {x: 0.5, y: 0.0}
ramps:
  - {name: slope, from: [-1.5, 0.0, -0.5], length: 3.0, width: 2.0, angle_deg: 20.0, yaw_deg: 0.0, thickness: 0.2}
)";
  return path.string();
}

// (a) Standing, a lateral push of 150 N for 0.2 s on the trunk: no foot steps or slips more
// than 1 cm, and the CoM is back within 1 cm of where it stood 1 s after the push.
TEST(WbcClosedLoop, RejectsLateralPushWithoutStepping) {
  const Config cfg = Config::load_default();
  auto opt = wbc_options("flat", 1.7);  // push 0.5..0.7 s, then 1 s
  opt.pushes.push_back(sim::Push{0.5, Vec3(0.0, 150.0, 0.0), 0.2});
  Scenario sc(opt, cfg);
  const Vec3 com0 = sc.crawl_start().com;
  FootArray<Vec3> feet0;
  for (Foot f : kFeet) feet0[idx(f)] = sc.world().foot_position(f);
  const eval::ScenarioResult r = sc.run();
  ASSERT_FALSE(r.metrics.fell) << r.metrics.stop_reason;
  EXPECT_EQ(r.metrics.controller_failures, 0);
  // The push really moves the robot (the recorder's max CoM error includes the excursion) ...
  EXPECT_GT(r.metrics.com_error_max, 0.005);
  // ... but no foot steps or slips ...
  double foot_move = 0.0;
  for (Foot f : kFeet)
    foot_move = std::max(foot_move, (sc.world().foot_position(f) - feet0[idx(f)]).norm());
  EXPECT_LT(foot_move, 0.01);
  EXPECT_LT(r.metrics.max_slip, 0.01);
  // ... and 1 s after the push the CoM is back within 1 cm.
  const double err = (sc.world().com_position() - com0).norm();
  EXPECT_LT(err, 0.01);
  RecordProperty("push_max_com_deviation_m", std::to_string(r.metrics.com_error_max));
  RecordProperty("push_com_error_after_1s_m", std::to_string(err));
}

// QP failures in closed loop: every 5th controller update gets a NaN reference. Each one is
// caught, counted and answered with the fallback torques; the robot keeps standing where it was.
class NanEveryFifth final : public plan::ReferenceSource {
 public:
  explicit NanEveryFifth(plan::ReferenceSource& inner) : inner_(inner) {}
  void reference(const RobotState& s, plan::Reference& ref) override {
    inner_.reference(s, ref);
    if (++calls_ % 5 == 0) {
      ref.com_pos.x() = std::nan("");
      ++injected_;
    }
  }
  bool finished(double t) const override { return inner_.finished(t); }
  long injected() const { return injected_; }

 private:
  plan::ReferenceSource& inner_;
  long calls_ = 0, injected_ = 0;
};

TEST(WbcClosedLoop, SurvivesRepeatedQpFailures) {
  const Config cfg = Config::load_default();
  Scenario sc(wbc_options("flat", 2.0), cfg);
  const Vec3 com0 = sc.crawl_start().com;
  std::unique_ptr<NanEveryFifth> faulty;
  sc.set_source_wrapper([&](plan::ReferenceSource& inner) -> plan::ReferenceSource& {
    faulty = std::make_unique<NanEveryFifth>(inner);
    return *faulty;
  });
  const eval::ScenarioResult r = sc.run();
  ASSERT_FALSE(r.metrics.fell) << r.metrics.stop_reason;
  ASSERT_TRUE(faulty);
  EXPECT_GT(faulty->injected(), 50);
  EXPECT_EQ(r.metrics.controller_failures, faulty->injected());
  EXPECT_LT((sc.world().com_position() - com0).norm(), 0.01);
  EXPECT_EQ(r.metrics.torque_limit_violations, 0);
}

// (b) A 5 cm, 0.5 Hz lateral CoM sinusoid tracked with < 1 cm RMS error.
TEST(WbcClosedLoop, TracksLateralCoMSinusoid) {
  const Config cfg = Config::load_default();
  Scenario sc(wbc_options("flat", 6.0), cfg);
  const planners::ScriptedCrawl crawl(planners::CrawlParams::from_config(cfg));
  sc.set_plan(crawl.sinusoid_plan(sc.crawl_start(), 0.05, 0.5, 6.0, Vec3::UnitY()));
  const eval::ScenarioResult r = sc.run();
  ASSERT_FALSE(r.metrics.fell) << r.metrics.stop_reason;
  EXPECT_LT(r.metrics.com_error_rms, 0.01);
  EXPECT_EQ(r.metrics.controller_failures, 0);
  RecordProperty("sinusoid_com_rms_m", std::to_string(r.metrics.com_error_rms));
}

// (d) Standing on a 20° slope at μ = 0.7: every measured contact force inside its cone, nothing
// slides.
TEST(WbcClosedLoop, StandsOnTwentyDegreeSlopeInsideTheCones) {
  const Config cfg = Config::load_default();
  Scenario sc(wbc_options(slope20_file(), 3.0), cfg);
  const eval::ScenarioResult r = sc.run();
  ASSERT_FALSE(r.metrics.fell) << r.metrics.stop_reason;
  EXPECT_EQ(r.metrics.friction_cone_violations, 0);
  EXPECT_LT(r.metrics.max_friction_ratio, 1.0);
  EXPECT_LT(r.metrics.max_slip, 0.002);
  EXPECT_EQ(r.metrics.controller_failures, 0);
  RecordProperty("slope20_max_friction_ratio", std::to_string(r.metrics.max_friction_ratio));
  RecordProperty("slope20_max_slip_m", std::to_string(r.metrics.max_slip));
}

// (d, comparison) The same controller with friction cones about world z instead of the terrain
// normal: the forces it asks for lean further out of the true cones, up to their boundary.
TEST(WbcClosedLoop, WorldZConesOnTheSlopeUseMoreFriction) {
  Config cfg = Config::load_default();
  Scenario terrain_normal(wbc_options(slope20_file(), 3.0), cfg);
  const eval::ScenarioResult rn = terrain_normal.run();
  cfg.set("wbc.friction.terrain_normal=false");
  Scenario world_z(wbc_options(slope20_file(), 3.0), cfg);
  const eval::ScenarioResult rz = world_z.run();
  ASSERT_FALSE(rn.metrics.fell);
  EXPECT_GT(rz.metrics.max_friction_ratio, rn.metrics.max_friction_ratio);
  RecordProperty("slope20_world_z_max_friction_ratio",
                 std::to_string(rz.metrics.max_friction_ratio));
  RecordProperty("slope20_world_z_max_slip_m", std::to_string(rz.metrics.max_slip));
  RecordProperty("slope20_world_z_fell", rz.metrics.fell ? "true" : "false");
}

// (c) Crawling 3 m on flat ground at ≥ 8 cm/s with no stance-foot slip over 1 cm and no torque
// over its limit, at the paper's 250 Hz.
TEST(WbcClosedLoop, CrawlsThreeMetresOnFlatGround) {
  const Config cfg = Config::load_default();
  ScenarioOptions opt = wbc_options("flat", 60.0);
  opt.planner = "scripted";
  Scenario sc(opt, cfg);
  const double x0 = sc.crawl_start().com.x();
  opt.goal_x = x0 + 3.0;
  Scenario walk(opt, cfg);
  const eval::ScenarioResult r = walk.run();
  ASSERT_FALSE(r.metrics.fell) << r.metrics.stop_reason;
  const double walked = walk.world().com_position().x() - x0;
  EXPECT_GT(walked, 2.95);
  const double speed = walked / walk.plan().duration();
  EXPECT_GE(speed, 0.08);
  EXPECT_LT(r.metrics.max_slip, 0.01);
  EXPECT_EQ(r.metrics.torque_limit_violations, 0);
  EXPECT_EQ(r.metrics.controller_failures, 0);
  RecordProperty("crawl_speed_mps", std::to_string(speed));
  RecordProperty("crawl_max_slip_m", std::to_string(r.metrics.max_slip));
  RecordProperty("crawl_max_foot_drift_m", std::to_string(r.metrics.max_foot_drift));
  RecordProperty("crawl_com_rms_m", std::to_string(r.metrics.com_error_rms));
}

// (c) Up the 10° ramp.
TEST(WbcClosedLoop, CrawlsUpTheTenDegreeRamp) {
  const Config cfg = Config::load_default();
  ScenarioOptions opt = wbc_options("ramp10", 80.0);
  opt.planner = "scripted";
  Scenario sc(opt, cfg);
  const eval::ScenarioResult r = sc.run();
  ASSERT_FALSE(r.metrics.fell) << r.metrics.stop_reason;
  EXPECT_GT(sc.world().com_position().x(), sc.terrain().goal().x() - 0.1);
  EXPECT_LT(r.metrics.max_slip, 0.01);
  EXPECT_EQ(r.metrics.torque_limit_violations, 0);
  EXPECT_EQ(r.metrics.controller_failures, 0);
  RecordProperty("ramp10_max_slip_m", std::to_string(r.metrics.max_slip));
  RecordProperty("ramp10_max_foot_drift_m", std::to_string(r.metrics.max_foot_drift));
}

// Contact changes without torque jumps: the λ_max ramp before lift-off and after touch-down
// halves the largest step-to-step torque change compared with switching contacts at once.
TEST(WbcClosedLoop, LoadRampSmoothsContactChanges) {
  auto crawl = [](const Config& cfg) {
    ScenarioOptions opt = wbc_options("flat", 30.0);
    opt.planner = "scripted";
    opt.goal_x = 1.0;
    Scenario sc(opt, cfg);
    return sc.run().metrics;
  };
  Config cfg = Config::load_default();
  const eval::RunMetrics ramped = crawl(cfg);
  cfg.set("wbc.contact_ramp.time=0.001");
  const eval::RunMetrics abrupt = crawl(cfg);
  ASSERT_FALSE(ramped.fell);
  EXPECT_LT(ramped.max_torque_step, 0.5 * abrupt.max_torque_step);
  RecordProperty("torque_step_ramped_Nm", std::to_string(ramped.max_torque_step));
  RecordProperty("torque_step_abrupt_Nm", std::to_string(abrupt.max_torque_step));
}

// (e, closed-loop part) The same controller at 1 kHz also walks.
TEST(WbcClosedLoop, CrawlsAtOneKilohertz) {
  const Config cfg = Config::load_default();
  ScenarioOptions opt = wbc_options("flat", 30.0);
  opt.planner = "scripted";
  opt.control_rate_hz = 1000.0;
  opt.goal_x = 1.0;
  Scenario sc(opt, cfg);
  const eval::ScenarioResult r = sc.run();
  ASSERT_FALSE(r.metrics.fell) << r.metrics.stop_reason;
  EXPECT_GT(sc.world().com_position().x(), 0.9);
  EXPECT_LT(r.metrics.max_slip, 0.01);
  EXPECT_EQ(r.metrics.controller_failures, 0);
}

}  // namespace
}  // namespace quadstep
