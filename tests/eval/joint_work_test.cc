// The mechanical cost of transport (issue 24, Table II) on motions whose joint work is known by
// hand: synthetic samples at constant torque and velocity, and a MuJoCo rotor driven at a known
// torque, whose velocity (and so the work) follows in closed form from MuJoCo's semi-implicit
// Euler step.
#include "quadstep/eval/joint_work.h"

#include <gtest/gtest.h>

#include <cmath>
#include <filesystem>
#include <fstream>
#include <string>

#include "quadstep/core/paths.h"
#include "quadstep/robot/robot_model.h"
#include "quadstep/sim/world.h"
#include "quadstep/terrain/terrain_spec.h"
#include "support/alloc_counter.h"

namespace quadstep {
namespace {

using eval::JointWork;

// Relative error of a against its hand value b.
double rel(double a, double b) { return std::abs(a - b) / std::abs(b); }

// Two joints held at known torques and velocities for known times: joint 0 does positive work,
// joint 1 negative (its torque against its motion), then both swap signs.
TEST(JointWork, ConstantTorqueAndVelocityGiveTheHandWork) {
  JointWork w;
  const double dt = 1e-3;
  // 2 s: joint 0 at 12 N·m and +1.5 rad/s (+18 W), joint 1 at -8 N·m and +2.5 rad/s (-20 W).
  for (int k = 0; k < 2000; ++k) {
    const double tau[2] = {12.0, -8.0}, qd[2] = {1.5, 2.5};
    w.add(tau, qd, 2, dt);
  }
  // 0.5 s: joint 0 at 12 N·m and -0.5 rad/s (-6 W), joint 1 at -8 N·m and -1 rad/s (+8 W).
  for (int k = 0; k < 500; ++k) {
    const double tau[2] = {12.0, -8.0}, qd[2] = {-0.5, -1.0};
    w.add(tau, qd, 2, dt);
  }
  // By hand: |work| = 18·2 + 20·2 + 6·0.5 + 8·0.5 = 83 J; positive 36 + 4 = 40 J;
  // net 36 − 40 − 3 + 4 = −3 J.
  EXPECT_LT(rel(w.absolute(), 83.0), 1e-6);
  EXPECT_LT(rel(w.positive(), 40.0), 1e-6);
  EXPECT_LT(rel(w.net(), -3.0), 1e-6);
  // MCoT = 83 J / (80 kg · 9.81 m/s² · 1.7 m).
  const double mcot = JointWork::cost_of_transport(w.absolute(), 80.0, 9.81, 1.7);
  EXPECT_LT(rel(mcot, 83.0 / (80.0 * 9.81 * 1.7)), 1e-6);
  // No travel, no transport.
  EXPECT_EQ(JointWork::cost_of_transport(83.0, 80.0, 9.81, 0.0), 0.0);
}

// A rotor (moment of inertia I about its hinge, no gravity, damping, armature or contact) driven
// by its motor at +τ₀ for N steps, then at −τ₀ for N steps. MuJoCo's Euler step gives
// ω_k = k h τ₀ / I while accelerating and ω_{N+k} = (N − k) h τ₀ / I while braking, and the
// recorder's power is τ of the step times ω at its end, so by hand:
//   accelerating: W₊ = τ₀ h Σ_{k=1..N} ω_k = τ₀² h² N (N + 1) / (2 I)  (positive),
//   braking:      W₋ = τ₀ h Σ_{k=1..N} ω_{N+k} = τ₀² h² N (N − 1) / (2 I)  (negative work).
TEST(JointWork, MujocoRotorAtAKnownTorqueDoesTheHandWork) {
  const double inertia = 0.25, tau0 = 3.0, h = 1e-3;
  const int n = 1500;
  const std::filesystem::path xml =
      std::filesystem::temp_directory_path() / "quadstep_joint_work_rotor.xml";
  std::ofstream(xml) << R"(<mujoco>
  <option timestep="0.001" integrator="Euler" gravity="0 0 0"/>
  <worldbody>
    <body name="rotor">
      <joint name="spin" type="hinge" axis="0 0 1" damping="0" armature="0"/>
      <inertial pos="0 0 0" mass="2" diaginertia="0.2 0.2 0.25"/>
      <geom type="cylinder" size="0.1 0.02" contype="0" conaffinity="0" mass="0"/>
    </body>
  </worldbody>
  <actuator><motor joint="spin" gear="1"/></actuator>
</mujoco>)";
  char error[512] = "";
  mjModel* m = mj_loadXML(xml.c_str(), nullptr, error, sizeof error);
  ASSERT_NE(m, nullptr) << error;
  mjData* d = mj_makeData(m);
  JointWork w(m);
  ASSERT_EQ(w.joints(), 1);
  const double q0 = d->qpos[0];
  double q_turn = q0;  // where the torque turns
  for (int k = 1; k <= 2 * n; ++k) {
    d->ctrl[0] = k <= n ? tau0 : -tau0;
    mj_step(m, d);
    w.observe(d, m->opt.timestep);
    // The known velocity of the step (by hand, above).
    const double omega = (k <= n ? k : 2 * n - k) * h * tau0 / inertia;
    ASSERT_NEAR(d->qvel[0], omega, 1e-9 * (1.0 + omega)) << "step " << k;
    if (k == n) q_turn = d->qpos[0];
  }
  const double up = tau0 * tau0 * h * h * n * (n + 1) / (2 * inertia);
  const double down = tau0 * tau0 * h * h * n * (n - 1) / (2 * inertia);
  EXPECT_LT(rel(w.absolute(), up + down), 1e-6);
  EXPECT_LT(rel(w.positive(), up), 1e-6);
  EXPECT_LT(rel(w.net(), up - down), 1e-6);
  // The same work as τ times the displacement, phase by phase (Euler: q⁺ = q + h ω⁺), and the
  // MCoT of it for a 2 kg body carried 0.5 m.
  EXPECT_LT(rel(w.positive(), tau0 * (q_turn - q0)), 1e-6);
  EXPECT_LT(rel(w.absolute() - w.positive(), tau0 * (d->qpos[0] - q_turn)), 1e-6);
  EXPECT_LT(rel(JointWork::cost_of_transport(w.absolute(), 2.0, 9.81, 0.5),
                (up + down) / (2.0 * 9.81 * 0.5)),
            1e-6);
  // One step of the recorder's observation allocates nothing.
  {
    testing::AllocationCounter count;
    w.observe(d, m->opt.timestep);
    EXPECT_EQ(count.count(), 0);
  }
  mj_deleteData(d);
  mj_deleteModel(m);
  std::filesystem::remove(xml);
}

// HyQ in a scene (robot and terrain): twelve joint motors, and the mass of the cost of transport
// is the robot model's, the terrain's geoms left out.
TEST(JointWork, HyqHasTwelveJointsAndItsModelsMass) {
  const std::string xml = data_path("models/hyq/hyq.xml").string();
  const auto terrain =
      terrain::TerrainSpec::load("stepping_stones");  // the world keeps a reference
  const sim::World world(terrain, xml);
  EXPECT_EQ(JointWork(world.model()).joints(), 12);
  const robot::RobotModel model(xml);
  EXPECT_NEAR(eval::robot_mass(world.model()), model.total_mass(), 1e-9);
  EXPECT_GT(eval::robot_mass(world.model()), 70.0);  // HyQ is about 80-90 kg
}

}  // namespace
}  // namespace quadstep
