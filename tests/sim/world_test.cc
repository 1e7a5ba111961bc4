// Closed-loop checks of the simulation: the scene assembles for every built-in terrain, the
// placeholder stand controller holds the default posture, a robot without torques falls and
// the loop says so, and pushes act on the trunk.
#include <gtest/gtest.h>

#include <cmath>

#include "quadstep/control/stand_controller.h"
#include "quadstep/core/config.h"
#include "quadstep/core/paths.h"
#include "quadstep/robot/robot_model.h"
#include "quadstep/sim/runner.h"
#include "quadstep/terrain/terrain_spec.h"

namespace quadstep::sim {
namespace {

class Hold final : public ReferenceSource {
 public:
  void reference(const control::RobotState&, plan::Reference& ref) override {
    ref = plan::Reference{};
  }
  bool finished(double) const override { return false; }
};

// A controller that sends no torque at all: the robot must collapse.
class Limp final : public control::Controller {
 public:
  const char* name() const override { return "limp"; }
  void update(const control::RobotState&, const plan::Reference&) override {}
  void torques(const control::RobotState&, VecJ& tau) const override { tau.setZero(); }
  const control::ControllerStats& stats() const override { return stats_; }

 private:
  control::ControllerStats stats_;
};

std::string robot_xml() { return data_path("models/hyq/hyq.xml").string(); }

TEST(World, StartsWithFeetOnTheGroundOfEveryBuiltInTerrain) {
  robot::RobotModel model(robot_xml());
  for (const auto& name : terrain::TerrainSpec::builtin_names()) {
    SCOPED_TRACE(name);
    const auto terrain = terrain::TerrainSpec::load(name);
    World world(terrain, robot_xml());
    world.reset(model.default_posture());
    for (Foot f : kFeet) {
      const Vec3 p = world.foot_position(f);
      const double ground = terrain.height(p.x(), p.y());
      ASSERT_TRUE(std::isfinite(ground));
      // Sphere bottom within 1 cm above the ground (the feet are not all at one height on uneven
      // start areas) and never below it.
      EXPECT_GE(p.z() - model.foot_radius() - ground, -1e-3);
      EXPECT_LE(p.z() - model.foot_radius() - ground, 0.01);
    }
  }
}

// HyQ at its default posture on flat ground, with the placeholder stand controller.
struct FlatStand {
  Config cfg = Config::load_default();
  robot::RobotModel model{robot_xml()};
  terrain::TerrainSpec terrain = terrain::TerrainSpec::load("flat");
  World world{terrain, robot_xml()};
  control::StandController ctrl{model, control::JointPdGains::from_config(cfg, "stand")};
  Hold hold;
  FlatStand() { world.reset(model.default_posture()); }
  RunOptions options(double duration) const {
    RunOptions opt;
    opt.duration = duration;
    opt.stop_when_finished = false;
    return opt;
  }
};

TEST(World, StandControllerHoldsThePostureOnFlatGround) {
  FlatStand fx;
  Runner runner(fx.world, fx.ctrl, fx.hold);
  double z_min = 1e9, z_max = -1e9;
  const RunSummary s = runner.run(fx.options(2.0), [&](const StepSample& st) {
    z_min = std::min(z_min, st.state.q[2]);
    z_max = std::max(z_max, st.state.q[2]);
  });
  EXPECT_FALSE(s.fell) << s.stop_reason;
  EXPECT_NEAR(s.sim_time, 2.0, 1e-6);
  EXPECT_GT(z_min, 0.5);
  EXPECT_LT(z_max - z_min, 0.05);
  // At rest at the end: feet loaded with about the robot's weight.
  double fz = 0;
  for (const auto& c : fx.world.foot_contacts()) fz += c.force.z();
  const double weight = fx.model.total_mass() * 9.81;
  EXPECT_NEAR(fz, weight, 0.05 * weight);
}

TEST(World, RobotWithoutTorquesFallsAndTheLoopStops) {
  FlatStand fx;
  Limp limp;
  Runner runner(fx.world, limp, fx.hold);
  const RunSummary s = runner.run(fx.options(5.0));
  EXPECT_TRUE(s.fell);
  EXPECT_LT(s.sim_time, 5.0);
}

TEST(World, PushMovesTheTrunkSideways) {
  FlatStand fx;
  Runner runner(fx.world, fx.ctrl, fx.hold);
  RunOptions opt = fx.options(0.4);
  opt.pushes.push_back(Push{0.1, Vec3(0, 150, 0), 0.2});
  const double y0 = fx.world.state().q[1];
  double y_max = y0;
  runner.run(opt, [&](const StepSample& st) { y_max = std::max(y_max, st.state.q[1]); });
  EXPECT_GT(y_max - y0, 0.002);
}

}  // namespace
}  // namespace quadstep::sim
