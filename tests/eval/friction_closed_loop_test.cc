// Friction that is real (issue 26 item 4): the terrain's coefficient, per terrain and per element
// (terrains/*.yaml `friction`), is what MuJoCo's contacts use, what the WBC's cones use at each
// foot (wbc.friction.from_terrain), and what the exact costmap prices (cells below
// mapping.terrain.features.friction.min cost the maximum). Terrains: tests/data/terrains/.
#include <gtest/gtest.h>

#include <cstdio>
#include <string>

#include "quadstep/control/stand_controller.h"
#include "quadstep/core/config.h"
#include "quadstep/core/paths.h"
#include "quadstep/eval/course_run.h"
#include "quadstep/eval/family_suite.h"
#include "quadstep/robot/robot_model.h"
#include "quadstep/sim/world.h"
#include "quadstep/terrain/terrain_spec.h"

namespace quadstep {
namespace {

std::string test_terrain(const std::string& name) {
  return data_path("tests/data/terrains/" + name + ".yaml").string();
}

// The robot standing at its default posture: every foot's contact carries the terrain's
// coefficient, not the robot's (MuJoCo takes the larger of the two geoms'; the feet's is 0.05).
TEST(Friction, FootContactsTakeTheTerrainsCoefficient) {
  const std::string robot = data_path("models/hyq/hyq.xml").string();
  robot::RobotModel model(robot);
  const Config cfg = Config::load_default();
  for (const auto& [file, mu] : {std::pair<std::string, double>{"flat_mu04", 0.4},
                                 std::pair<std::string, double>{"ramp15_mu05", 0.5}}) {
    SCOPED_TRACE(file);
    const auto terrain = terrain::TerrainSpec::load(test_terrain(file));
    sim::World world(terrain, robot);
    world.reset(model.default_posture());
    // Standing on the placeholder stand controller (joint PD + gravity compensation) for 0.2 s.
    control::StandController ctrl(model, control::JointPdGains::from_config(cfg, "stand"));
    const plan::Reference ref{};
    VecJ tau = VecJ::Zero();
    for (int k = 0; k < 200; ++k) {
      const control::RobotState st = world.state();
      ctrl.update(st, ref);
      ctrl.torques(st, tau);
      world.step(tau);
    }
    int touching = 0;
    for (Foot f : kFeet) {
      const sim::FootContact& c = world.foot_contacts()[idx(f)];
      if (!c.active) continue;
      ++touching;
      EXPECT_NEAR(c.friction, mu, 1e-9) << foot_name(f);
    }
    EXPECT_EQ(touching, 4);
  }
}

eval::CourseRun walk(const std::string& terrain, int seed) {
  Config cfg = Config::load_default();
  cfg.set("coupled.solver.seed=" + std::to_string(seed));
  eval::ScenarioOptions o;
  o.terrain = test_terrain(terrain);
  o.log = false;
  o.map = "exact";
  const auto spec = terrain::TerrainSpec::load(o.terrain);
  o.goal_x = spec.goal().x();
  o.duration = eval::course_duration(spec, cfg);
  eval::CourseRun r = eval::run_course(o, cfg);
  const eval::RunMetrics& m = r.result.metrics;
  std::printf("%-16s seed %d: %s; slip %.4f m, friction ratio %.2f, cone violations %d\n",
              terrain.c_str(), seed, r.verdict(0.1).c_str(), m.max_slip, m.max_friction_ratio,
              m.friction_cone_violations);
  return r;
}

// μ 0.4 on flat ground and μ 0.5 on the 15° ramp (tan 15° = 0.27): crossed, every stance foot
// sliding at most 1 cm, the WBC's cones (μ from the terrain) never exceeded by MuJoCo's contact.
TEST(Friction, LowFrictionGroundIsCrossedWithoutSlip) {
  for (const std::string terrain : {"flat_mu04", "ramp15_mu05"})
    for (int seed : {1, 2}) {
      SCOPED_TRACE(terrain + " seed " + std::to_string(seed));
      const eval::CourseRun r = walk(terrain, seed);
      EXPECT_TRUE(r.crossed(0.1)) << r.verdict(0.1);
      EXPECT_FALSE(r.result.metrics.fell);
      EXPECT_LE(r.result.metrics.max_slip, 0.01);
      EXPECT_EQ(r.result.metrics.friction_cone_violations, 0);
    }
}

// An icy patch (μ 0.1) on the way: the exact costmap prices it at the maximum, so no foot touches
// down on it and the course is still crossed. flat_icy_patch: 0.3 × 0.4 m on the left feet's
// straight line; stepping_stones_icy: the square stone 6 (with the rule off, `--set
// mapping.terrain.features.friction.min=0`, seeds 1-3 put 1, 4 and 1 touch-downs on it; the flat
// patch got 2 at seed 1: measured).
TEST(Friction, AnIcyPatchIsSteppedAround) {
  Config cfg = Config::load_default();
  ASSERT_GT(cfg.get_positive("mapping.terrain.features.friction.min"), 0.1);
  for (const std::string terrain : {"flat_icy_patch", "stepping_stones_icy"}) {
    const auto spec = terrain::TerrainSpec::load(test_terrain(terrain));
    for (int seed : {1, 2, 3}) {
      SCOPED_TRACE(terrain + " seed " + std::to_string(seed));
      const eval::CourseRun r = walk(terrain, seed);
      EXPECT_TRUE(r.crossed(0.1)) << r.verdict(0.1);
      int on_ice = 0;
      for (const auto& td : r.touchdowns)
        if (spec.friction(td.pos.x(), td.pos.y()) < 0.2) ++on_ice;
      EXPECT_EQ(on_ice, 0);
    }
  }
}

}  // namespace
}  // namespace quadstep
