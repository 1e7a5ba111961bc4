// Closed-loop checks of the simulation: the scene assembles for every built-in terrain, the
// placeholder stand controller holds the default posture, a robot without torques falls and
// the loop says so, and pushes act on the trunk.
#include <gtest/gtest.h>

#include <mujoco/mujoco.h>
#include <unistd.h>

#include <cmath>
#include <cstring>
#include <filesystem>
#include <fstream>
#include <sstream>

#include "quadstep/control/stand_controller.h"
#include "quadstep/core/config.h"
#include "quadstep/core/paths.h"
#include "quadstep/robot/robot_model.h"
#include "quadstep/core/error.h"
#include "quadstep/sim/runner.h"
#include "quadstep/sim/world.h"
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

namespace quadstep::sim {
namespace {

std::string read_file(const std::string& path) {
  std::ifstream in(path);
  std::stringstream ss;
  ss << in.rdbuf();
  return ss.str();
}

// The scene is assembled from the parsed MJCF, not by text search: a comment naming
// "<worldbody>" before the real one and an <asset> inside a comment change nothing, and the
// terrain's geoms land in the real worldbody.
TEST(Scene, IsAssembledFromTheParsedModelNotItsText) {
  const terrain::TerrainSpec stairs = terrain::TerrainSpec::load("stairs");
  std::string robot = read_file(data_path("models/hyq/hyq.xml").string());
  const size_t root = robot.find("<mujoco");
  ASSERT_NE(root, std::string::npos);
  const size_t after_root = robot.find('>', root) + 1;
  robot.insert(after_root, "\n<!-- the terrain goes into <worldbody> ... </asset> -->\n");
  const std::string scene = assemble_scene(robot, stairs);
  // MuJoCo loads it and finds the stairs' geoms and the robot.
  char err[512] = "";
  mjVFS vfs;
  mj_defaultVFS(&vfs);
  ASSERT_EQ(mj_makeEmptyFileVFS(&vfs, "scene.xml", static_cast<int>(scene.size())), 0);
  std::memcpy(vfs.filedata[mj_findFileVFS(&vfs, "scene.xml")], scene.data(), scene.size());
  mjModel* m = mj_loadXML("scene.xml", &vfs, err, sizeof err);
  mj_deleteVFS(&vfs);
  ASSERT_NE(m, nullptr) << err;
  EXPECT_GE(mj_name2id(m, mjOBJ_BODY, "trunk"), 0);
  int terrain_geoms = 0;
  for (int g = 0; g < m->ngeom; ++g) terrain_geoms += m->geom_bodyid[g] == 0;
  EXPECT_GE(terrain_geoms, static_cast<int>(stairs.boxes().size()));
  mj_deleteModel(m);
  // The comment is still there, untouched.
  EXPECT_NE(scene.find("the terrain goes into <worldbody> ... </asset>"), std::string::npos);
}

TEST(Scene, ABrokenModelIsAnInputErrorNamingItsFile) {
  const terrain::TerrainSpec flat = terrain::TerrainSpec::load("flat");
  EXPECT_THROW(assemble_scene("<mujoco><worldbody>", flat, "robot.xml"), InputError);
  try {
    assemble_scene("<robot/>", flat, "robot.xml");
    FAIL();
  } catch (const InputError& e) {
    EXPECT_NE(std::string(e.what()).find("robot.xml"), std::string::npos) << e.what();
    EXPECT_NE(std::string(e.what()).find("<mujoco>"), std::string::npos) << e.what();
  }
  EXPECT_THROW(assemble_scene("<mujoco><option/></mujoco>", flat, "robot.xml"), InputError);
}

// MuJoCo's warnings come back as one line on stderr each and no MUJOCO_LOG.TXT is written into
// the working directory.
TEST(Scene, MujocoWarningsAreRoutedAndWriteNoLogFile) {
  route_mujoco_warnings();
  const auto cwd = std::filesystem::current_path();
  const auto dir = std::filesystem::temp_directory_path() /
                   ("quadstep_mjlog_" + std::to_string(::getpid()));
  std::filesystem::create_directories(dir);
  std::filesystem::current_path(dir);
  const long before = mujoco_warnings();
  mju_warning("a test warning");
  const long after = mujoco_warnings();
  const bool log_written = std::filesystem::exists(dir / "MUJOCO_LOG.TXT");
  std::filesystem::current_path(cwd);
  std::filesystem::remove_all(dir);
  EXPECT_EQ(after, before + 1);
  EXPECT_FALSE(log_written);
}

}  // namespace
}  // namespace quadstep::sim
