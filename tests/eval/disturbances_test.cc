// Model error and disturbances (issue 26 item 5): the payload and the mass error change the
// simulated robot only (the controller's model keeps its masses), and a push campaign draws
// seeded pushes of the configured force inside the walking window.
#include <gtest/gtest.h>

#include <mujoco/mujoco.h>

#include <cmath>

#include "quadstep/core/config.h"
#include "quadstep/core/paths.h"
#include "quadstep/eval/course_run.h"
#include "quadstep/eval/family_suite.h"
#include "quadstep/eval/scenario.h"
#include "quadstep/robot/robot_model.h"
#include "quadstep/sim/world.h"
#include "quadstep/terrain/terrain_spec.h"

namespace quadstep {
namespace {

TEST(ModelError, APayloadAndAMassErrorChangeTheSimulatedRobotOnly) {
  const std::string robot = data_path("models/hyq/hyq.xml").string();
  const auto terrain = terrain::TerrainSpec::load("flat");
  robot::RobotModel model(robot);
  sim::World nominal(terrain, robot);
  nominal.reset(model.default_posture());
  const double m0 = nominal.robot_mass();
  EXPECT_NEAR(m0, model.total_mass(), 1e-9);

  // +9.144 kg (15 % of the trunk) 0.2 m ahead of the trunk's CoM: the whole robot's CoM moves to
  // (m0 c + m_p p) / (m0 + m_p), p the trunk's CoM + 0.2 m (the trunk is level at the start).
  sim::World loaded(terrain, robot);
  loaded.apply_model_error({1.0, 9.144, Vec3(0.2, 0.0, 0.0)});
  loaded.reset(model.default_posture());
  EXPECT_NEAR(loaded.robot_mass(), m0 + 9.144, 1e-9);
  const int trunk = mj_name2id(nominal.model(), mjOBJ_BODY, "trunk");
  ASSERT_GE(trunk, 0);
  const double* tc = nominal.data()->xipos + 3 * trunk;
  const Vec3 p(tc[0] + 0.2, tc[1], tc[2]);
  const Vec3 expected = (m0 * nominal.com_position() + 9.144 * p) / (m0 + 9.144);
  EXPECT_LT((loaded.com_position() - expected).norm(), 1e-6);
  EXPECT_GT(loaded.com_position().x() - nominal.com_position().x(), 0.01);
  // The trunk's inertia about the new CoM is still positive definite (re-diagonalized).
  const mjModel* m = loaded.model();
  for (int b = 1; b < m->nbody; ++b)
    for (int k = 0; k < 3; ++k) EXPECT_GT(m->body_inertia[3 * b + k], 0.0);

  sim::World heavier(terrain, robot);
  heavier.apply_model_error({1.1, 0.0, Vec3::Zero()});
  EXPECT_NEAR(heavier.robot_mass(), 1.1 * m0, 1e-9);
  // The controller's model is built from the same file and knows none of it.
  EXPECT_NEAR(robot::RobotModel(robot).total_mass(), m0, 1e-9);
}

TEST(PushCampaign, DrawsSeededPushesOfTheForceInTheWalkingWindow) {
  Config cfg = Config::load_default();
  EXPECT_TRUE(eval::push_campaign(cfg, "flat", std::nullopt, 1).empty()) << "count 0: none";
  cfg.set("bench.pushes.count=3");
  cfg.set("bench.pushes.force=250");
  const double start = cfg.get_positive("bench.pushes.start");
  const double window = cfg.get_positive("bench.pushes.per_metre") * 2.5;  // flat: 0 → 2.5 m
  const double spacing = cfg.get_positive("bench.pushes.spacing");
  bool differs = false;
  for (int seed = 1; seed <= 20; ++seed) {
    const auto p = eval::push_campaign(cfg, "flat", std::nullopt, seed);
    ASSERT_EQ(p.size(), 3u);
    for (size_t k = 0; k < p.size(); ++k) {
      EXPECT_GE(p[k].start, start);
      EXPECT_LE(p[k].start, start + window + 1e-9);
      EXPECT_NEAR(p[k].force.head<2>().norm(), 250.0, 1e-9);
      EXPECT_EQ(p[k].force.z(), 0.0);
      EXPECT_DOUBLE_EQ(p[k].duration, cfg.get_positive("bench.pushes.duration"));
      if (k > 0) EXPECT_GE(p[k].start - p[k - 1].start, spacing - 1e-9);
    }
    const auto again = eval::push_campaign(cfg, "flat", std::nullopt, seed);
    EXPECT_EQ(again[0].start, p[0].start);
    EXPECT_EQ(again[2].force.x(), p[2].force.x());
    const auto other = eval::push_campaign(cfg, "flat", std::nullopt, seed + 100);
    differs = differs || other[0].start != p[0].start;
  }
  EXPECT_TRUE(differs);
}


eval::CourseRun walk_flat(Config cfg, int seed) {
  cfg.set("coupled.solver.seed=" + std::to_string(seed));
  eval::ScenarioOptions o;
  o.terrain = "flat";
  o.log = false;
  o.map = "exact";
  const auto spec = terrain::TerrainSpec::load("flat");
  o.duration = eval::course_duration(spec, cfg);
  o.pushes = eval::push_campaign(cfg, "flat", std::nullopt, seed);
  return eval::run_course(o, cfg);
}

// Closed loop, flat ground: a 15 % trunk payload the WBC does not know, and a 200 N push for
// 0.2 s at a random time and direction; crossed without a fall (the campaigns over 10 and 50
// seeds are `quadstep report --set sim.model_error.payload_kg=...` and `bench --pushes 1`).
TEST(ModelError, FlatGroundIsCrossedWithAnUnknownPayloadAndUnderAPush) {
  for (int seed : {1, 2}) {
    Config cfg = Config::load_default();
    cfg.set("sim.model_error.payload_kg=9.144");
    const eval::CourseRun loaded = walk_flat(cfg, seed);
    EXPECT_TRUE(loaded.crossed(0.1)) << "payload, seed " << seed << ": " << loaded.verdict(0.1);
    Config pc = Config::load_default();
    pc.set("bench.pushes.count=1");
    pc.set("bench.pushes.force=200");
    const eval::CourseRun pushed = walk_flat(pc, seed);
    EXPECT_TRUE(pushed.crossed(0.1)) << "push, seed " << seed << ": " << pushed.verdict(0.1);
  }
}


// Joint-torque noise (sim.torque_noise): the robot standing under the WBC for 1 s ends elsewhere
// with it than without it, the same with the same seed, elsewhere with another seed.
TEST(TorqueNoise, IsAppliedSeededAndUnknownToTheController) {
  auto end_base = [](double std_nm, int seed) {
    Config cfg = Config::load_default();
    cfg.set("sim.torque_noise.std=" + std::to_string(std_nm));
    cfg.set("sim.torque_noise.seed=" + std::to_string(seed));
    eval::ScenarioOptions o;
    o.terrain = "flat";
    o.controller = "wbc";
    o.planner = "none";
    o.duration = 1.0;
    o.log = false;
    eval::Scenario sc(o, cfg);
    const eval::ScenarioResult r = sc.run();
    EXPECT_FALSE(r.metrics.fell);
    return r.metrics.end_base;
  };
  const Vec3 quiet = end_base(0.0, 1);
  const Vec3 noisy = end_base(5.0, 1);
  EXPECT_GT((noisy - quiet).norm(), 1e-6);
  EXPECT_EQ((end_base(5.0, 1) - noisy).norm(), 0.0);
  EXPECT_GT((end_base(5.0, 2) - noisy).norm(), 1e-6);
}

}  // namespace
}  // namespace quadstep
