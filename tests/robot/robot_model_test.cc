#include "quadstep/robot/robot_model.h"

#include <gtest/gtest.h>

#include <atomic>
#include <cmath>
#include <cstdlib>
#include <new>
#include <random>

#include "quadstep/core/error.h"
#include "quadstep/core/paths.h"
#include "support/alloc_counter.h"

namespace quadstep::robot {
namespace {

constexpr double kDeg = M_PI / 180.0;

std::string model_path() { return data_path("models/hyq/hyq.xml").string(); }

// One model for the whole suite: loading takes a few milliseconds.
RobotModel& model() {
  static RobotModel rm(model_path());
  return rm;
}

// Random state: base anywhere near the origin with any attitude, joints strictly inside their
// ranges (so that mj_inverse sees no limit constraint), velocities of a few rad/s.
struct State {
  VecQ q;
  VecV v;
};
State random_state(std::mt19937& rng, const RobotModel& rm) {
  std::uniform_real_distribution<double> u(-1.0, 1.0), t(0.05, 0.95);
  State s;
  s.q.head<3>() << u(rng), u(rng), 0.6 + 0.2 * u(rng);
  Quat quat(Vec4(u(rng), u(rng), u(rng), u(rng)));
  quat.normalize();
  s.q.segment<4>(3) << quat.w(), quat.x(), quat.y(), quat.z();
  for (int i = 0; i < kNumJoints; ++i) {
    s.q[7 + i] = rm.joint_min()[i] + t(rng) * (rm.joint_max()[i] - rm.joint_min()[i]);
  }
  for (int i = 0; i < kNv; ++i) s.v[i] = 3.0 * u(rng);
  return s;
}

// q ⊕ v·dt with MuJoCo's own integration (quaternion exponential for the free joint).
VecQ integrate(const RobotModel& rm, const VecQ& q, const VecV& v, double dt) {
  VecQ out = q;
  mj_integratePos(rm.mj_model(), out.data(), v.data(), dt);
  return out;
}

double rel_err(const Eigen::MatrixXd& a, const Eigen::MatrixXd& ref) {
  return (a - ref).norm() / std::max(ref.norm(), 1e-12);
}

// Jacobians (feet, CoM) against central differences of the positions, column by column.
TEST(RobotModel, JacobiansMatchFiniteDifferences) {
  RobotModel& rm = model();
  std::mt19937 rng(1);
  const double eps = 1e-6;
  double worst_foot = 0, worst_com = 0;
  for (int trial = 0; trial < 25; ++trial) {
    const State s = random_state(rng, rm);
    rm.update(s.q, s.v);
    FootArray<Mat3V> J;
    for (Foot f : kFeet) J[idx(f)] = rm.foot_jacobian(f);
    const Mat3V Jc = rm.com_jacobian();
    FootArray<Mat3V> J_fd;
    Mat3V Jc_fd;
    for (int i = 0; i < kNv; ++i) {
      const VecV e = VecV::Unit(i);
      rm.update(integrate(rm, s.q, e, eps), s.v);
      FootArray<Vec3> p_plus;
      for (Foot f : kFeet) p_plus[idx(f)] = rm.foot_position(f);
      const Vec3 c_plus = rm.com_position();
      rm.update(integrate(rm, s.q, e, -eps), s.v);
      for (Foot f : kFeet) {
        J_fd[idx(f)].col(i) = (p_plus[idx(f)] - rm.foot_position(f)) / (2 * eps);
      }
      Jc_fd.col(i) = (c_plus - rm.com_position()) / (2 * eps);
    }
    for (Foot f : kFeet) worst_foot = std::max(worst_foot, rel_err(J[idx(f)], J_fd[idx(f)]));
    worst_com = std::max(worst_com, rel_err(Jc, Jc_fd));
  }
  RecordProperty("worst_foot_jacobian_rel_err", std::to_string(worst_foot));
  RecordProperty("worst_com_jacobian_rel_err", std::to_string(worst_com));
  std::printf("foot J rel err %.2e, CoM J rel err %.2e\n", worst_foot, worst_com);
  EXPECT_LT(worst_foot, 1e-6);
  EXPECT_LT(worst_com, 1e-6);
}

// J̇ v against the central difference of J(q(t)) v along q(t) = q ⊕ v t (v constant).
TEST(RobotModel, DJdqMatchesFiniteDifferences) {
  RobotModel& rm = model();
  std::mt19937 rng(2);
  const double eps = 1e-6;
  double worst = 0;
  for (int trial = 0; trial < 25; ++trial) {
    const State s = random_state(rng, rm);
    rm.update(s.q, s.v);
    FootArray<Vec3> dJdq;
    for (Foot f : kFeet) dJdq[idx(f)] = rm.foot_dJdq(f);
    rm.update(integrate(rm, s.q, s.v, eps), s.v);
    FootArray<Vec3> jv_plus;
    for (Foot f : kFeet) jv_plus[idx(f)] = rm.foot_jacobian(f) * s.v;
    rm.update(integrate(rm, s.q, s.v, -eps), s.v);
    for (Foot f : kFeet) {
      const Vec3 fd = (jv_plus[idx(f)] - rm.foot_jacobian(f) * s.v) / (2 * eps);
      worst = std::max(worst, rel_err(dJdq[idx(f)], fd));
    }
  }
  std::printf("foot dJ/dt v rel err %.2e\n", worst);
  EXPECT_LT(worst, 1e-6);
}

// Foot velocity is J v and the CoM velocity is J_com v (consistency of the cached values).
TEST(RobotModel, VelocitiesAreJacobianTimesV) {
  RobotModel& rm = model();
  std::mt19937 rng(3);
  const State s = random_state(rng, rm);
  rm.update(s.q, s.v);
  for (Foot f : kFeet) {
    EXPECT_LT((rm.foot_velocity(f) - rm.foot_jacobian(f) * s.v).norm(), 1e-12);
  }
  EXPECT_LT((rm.com_velocity() - rm.com_jacobian() * s.v).norm(), 1e-12);
  EXPECT_LT((rm.base_position() - s.q.head<3>()).norm(), 1e-12);
}

// M and h (eq. 15) against MuJoCo's inverse dynamics on the same model with joint damping
// removed (h excludes passive forces): qfrc_inverse = M q̈ + h.
TEST(RobotModel, MassMatrixAndBiasMatchInverseDynamics) {
  RobotModel& rm = model();
  mjModel* m = mj_copyModel(nullptr, rm.mj_model());
  for (int i = 0; i < m->nv; ++i) m->dof_damping[i] = 0;
  mjData* d = mj_makeData(m);
  std::mt19937 rng(4);
  std::uniform_real_distribution<double> u(-5.0, 5.0);
  double worst = 0;
  for (int trial = 0; trial < 25; ++trial) {
    const State s = random_state(rng, rm);
    VecV qacc;
    for (int i = 0; i < kNv; ++i) qacc[i] = u(rng);
    rm.update(s.q, s.v);
    mju_copy(d->qpos, s.q.data(), kNq);
    mju_copy(d->qvel, s.v.data(), kNv);
    mju_copy(d->qacc, qacc.data(), kNv);
    mj_inverse(m, d);
    ASSERT_EQ(d->nefc, 0);
    const VecV ref = Eigen::Map<const VecV>(d->qfrc_inverse);
    const VecV mine = rm.mass_matrix() * qacc + rm.bias_forces();
    worst = std::max(worst, rel_err(mine, ref));
    EXPECT_LT((rm.mass_matrix() - rm.mass_matrix().transpose()).norm(), 1e-12);
  }
  std::printf("M qacc + h rel err %.2e\n", worst);
  EXPECT_LT(worst, 1e-9);
  mj_deleteData(d);
  mj_deleteModel(m);
}

// Centroidal inertia: for a robot translating and rotating rigidly (joints still), the
// angular momentum about the CoM is I_rc ω. MuJoCo's subtree_angmom is the reference.
TEST(RobotModel, CentroidalInertiaGivesAngularMomentum) {
  RobotModel& rm = model();
  mjModel* m = mj_copyModel(nullptr, rm.mj_model());
  mjData* d = mj_makeData(m);
  std::mt19937 rng(5);
  for (int trial = 0; trial < 5; ++trial) {
    State s = random_state(rng, rm);
    s.v.tail<kNumJoints>().setZero();
    rm.update(s.q, s.v);
    mju_copy(d->qpos, s.q.data(), kNq);
    mju_copy(d->qvel, s.v.data(), kNv);
    mj_forward(m, d);
    mj_subtreeVel(m, d);
    const Vec3 omega_world = rm.base_rotation() * s.v.segment<3>(3);
    const Vec3 ref(d->subtree_angmom + 3 * mj_name2id(m, mjOBJ_BODY, "trunk"));
    EXPECT_LT((rm.centroidal_inertia() * omega_world - ref).norm(), 1e-9 * ref.norm());
  }
  mj_deleteData(d);
  mj_deleteModel(m);
}

// Fact-sheet numbers (hyq-and-authors-parameters.md §4).
TEST(RobotModel, MatchesFactSheet) {
  RobotModel& rm = model();
  EXPECT_GE(rm.total_mass(), 85.0);
  EXPECT_LE(rm.total_mass(), 87.0);
  EXPECT_NEAR(rm.foot_radius(), 0.02175, 1e-12);
  const mjModel* m = rm.mj_model();
  for (Foot f : kFeet) {
    const std::string leg(foot_name(f));
    const int hip = mj_name2id(m, mjOBJ_BODY, (leg + "_hipassembly").c_str());
    ASSERT_GE(hip, 0);
    const Vec3 o(m->body_pos + 3 * hip);
    EXPECT_NEAR(o.x(), is_front(f) ? 0.3735 : -0.3735, 1e-12);
    EXPECT_NEAR(o.y(), is_left(f) ? 0.207 : -0.207, 1e-12);
    EXPECT_NEAR(o.z(), 0.0, 1e-12);
    const int l = idx(f);
    // HAA [-70, 25] deg; HFE front [-50, 70], hind [-70, 50]; KFE front [-140, -20], hind
    // [20, 140].
    EXPECT_NEAR(rm.joint_min()[3 * l], -70 * kDeg, 1e-6);
    EXPECT_NEAR(rm.joint_max()[3 * l], 25 * kDeg, 1e-6);
    EXPECT_NEAR(rm.joint_min()[3 * l + 1], (is_front(f) ? -50 : -70) * kDeg, 1e-6);
    EXPECT_NEAR(rm.joint_max()[3 * l + 1], (is_front(f) ? 70 : 50) * kDeg, 1e-6);
    EXPECT_NEAR(rm.joint_min()[3 * l + 2], (is_front(f) ? -140 : 20) * kDeg, 1e-6);
    EXPECT_NEAR(rm.joint_max()[3 * l + 2], (is_front(f) ? -20 : 140) * kDeg, 1e-6);
  }
  for (int i = 0; i < kNumJoints; ++i) {
    EXPECT_DOUBLE_EQ(rm.torque_limit()[i], 150.0);
    EXPECT_DOUBLE_EQ(rm.velocity_limit()[i], 12.0);
  }
}

// Link lengths from MuJoCo's FK at random postures: HAA→HFE 0.08, HFE→KFE 0.35, KFE→foot 0.346.
TEST(RobotModel, LinkLengthsFromFk) {
  RobotModel& rm = model();
  const mjModel* m = rm.mj_model();
  mjData* d = mj_makeData(m);
  std::mt19937 rng(6);
  for (int trial = 0; trial < 5; ++trial) {
    const State s = random_state(rng, rm);
    mju_copy(d->qpos, s.q.data(), kNq);
    mj_kinematics(m, d);
    for (Foot f : kFeet) {
      const std::string leg(foot_name(f));
      auto pos = [&](const std::string& body) {
        return Vec3(d->xpos + 3 * mj_name2id(m, mjOBJ_BODY, body.c_str()));
      };
      const Vec3 foot(d->site_xpos + 3 * mj_name2id(m, mjOBJ_SITE, (leg + "_foot").c_str()));
      EXPECT_NEAR((pos(leg + "_upperleg") - pos(leg + "_hipassembly")).norm(), 0.08, 1e-12);
      EXPECT_NEAR((pos(leg + "_lowerleg") - pos(leg + "_upperleg")).norm(), 0.35, 1e-12);
      EXPECT_NEAR((foot - pos(leg + "_lowerleg")).norm(), 0.346, 1e-12);
    }
  }
  mj_deleteData(d);
}

// The default posture spreads the feet symmetrically at (±0.3708, ±0.3241, −0.5775).
TEST(RobotModel, DefaultPosture) {
  RobotModel& rm = model();
  for (Foot f : kFeet) {
    const Vec3 p = rm.default_foot_in_base(f);
    EXPECT_NEAR(p.x(), is_front(f) ? 0.3708 : -0.3708, 1e-2);
    EXPECT_NEAR(p.y(), is_left(f) ? 0.3241 : -0.3241, 1e-2);
    EXPECT_NEAR(p.z(), -0.5775, 1e-2);
    const Vec3 q = rm.default_posture().segment<3>(3 * idx(f));
    EXPECT_DOUBLE_EQ(q[0], -0.2);
    EXPECT_DOUBLE_EQ(q[1], is_front(f) ? 0.75 : -0.75);
    EXPECT_DOUBLE_EQ(q[2], is_front(f) ? -1.5 : 1.5);
  }
  EXPECT_NEAR(rm.default_base_height(), 0.5775 + 0.02175, 1e-3);
}

// Analytic leg FK equals MuJoCo's (through update(), back in the base frame); the analytic leg
// Jacobian equals central differences of leg_fk and the joint columns of the foot Jacobian.
TEST(RobotModel, LegKinematicsMatchMujoco) {
  RobotModel& rm = model();
  std::mt19937 rng(7);
  const double eps = 1e-6;
  for (int trial = 0; trial < 20; ++trial) {
    const State s = random_state(rng, rm);
    rm.update(s.q, s.v);
    const Mat3& R = rm.base_rotation();
    for (Foot f : kFeet) {
      const Vec3 ql = s.q.segment<3>(7 + 3 * idx(f));
      const Vec3 p_base = R.transpose() * (rm.foot_position(f) - rm.base_position());
      EXPECT_LT((rm.leg_fk(f, ql) - p_base).norm(), 1e-12);
      Mat3 J_fd;
      for (int k = 0; k < 3; ++k) {
        const Vec3 dq = eps * Vec3::Unit(k);
        J_fd.col(k) = (rm.leg_fk(f, ql + dq) - rm.leg_fk(f, ql - dq)) / (2 * eps);
      }
      const Mat3 J = rm.leg_jacobian(f, ql);
      EXPECT_LT(rel_err(J, J_fd), 1e-8);
      const Mat3 J_world = rm.foot_jacobian(f).block<3, 3>(0, 6 + 3 * idx(f));
      EXPECT_LT(rel_err(R * J, J_world), 1e-12);
    }
  }
}

// The analytic knee (leg_fk without the shin) and hip are MuJoCo's lowerleg and upperleg body
// origins (the KFE and HFE axes).
TEST(RobotModel, HipAndKneeMatchMujoco) {
  RobotModel& rm = model();
  const mjModel* m = rm.mj_model();
  mjData* d = mj_makeData(m);
  std::mt19937 rng(11);
  const char* names[kNumLegs] = {"lf_lowerleg", "rf_lowerleg", "lh_lowerleg", "rh_lowerleg"};
  const char* hips[kNumLegs] = {"lf_upperleg", "rf_upperleg", "lh_upperleg", "rh_upperleg"};
  for (int trial = 0; trial < 20; ++trial) {
    const State s = random_state(rng, rm);
    for (int i = 0; i < m->nq; ++i) d->qpos[i] = s.q[i];
    mj_kinematics(m, d);
    const Mat3 R = Quat(s.q[3], s.q[4], s.q[5], s.q[6]).normalized().toRotationMatrix();
    for (Foot f : kFeet) {
      const int b = mj_name2id(m, mjOBJ_BODY, names[idx(f)]);
      ASSERT_GE(b, 0);
      const Vec3 knee_world(d->xpos[3 * b], d->xpos[3 * b + 1], d->xpos[3 * b + 2]);
      const Vec3 knee_base = R.transpose() * (knee_world - Vec3(s.q[0], s.q[1], s.q[2]));
      EXPECT_LT((rm.knee_in_base(f, s.q.segment<3>(7 + 3 * idx(f))) - knee_base).norm(), 1e-9);
      const int h = mj_name2id(m, mjOBJ_BODY, hips[idx(f)]);
      ASSERT_GE(h, 0);
      const Vec3 hip_world(d->xpos[3 * h], d->xpos[3 * h + 1], d->xpos[3 * h + 2]);
      const Vec3 hip_base = R.transpose() * (hip_world - Vec3(s.q[0], s.q[1], s.q[2]));
      EXPECT_LT((rm.hip_in_base(f, s.q.segment<3>(7 + 3 * idx(f))) - hip_base).norm(), 1e-9);
    }
  }
  mj_deleteData(d);
}

// IK round trip near the stance; far targets are reported unreachable.
TEST(RobotModel, LegIkRoundTrip) {
  RobotModel& rm = model();
  std::mt19937 rng(8);
  std::uniform_real_distribution<double> u(-0.08, 0.08);
  for (int trial = 0; trial < 50; ++trial) {
    for (Foot f : kFeet) {
      const Vec3 target = rm.default_foot_in_base(f) + Vec3(u(rng), u(rng), u(rng));
      Vec3 q = Vec3::Zero();
      ASSERT_TRUE(rm.leg_ik(f, target, q)) << foot_name(f) << " " << target.transpose();
      EXPECT_LT((rm.leg_fk(f, q) - target).norm(), 1e-9);
      for (int k = 0; k < 3; ++k) {
        EXPECT_GE(q[k], rm.joint_min()[3 * idx(f) + k]);
        EXPECT_LE(q[k], rm.joint_max()[3 * idx(f) + k]);
      }
      // Knee direction of the default posture.
      EXPECT_GT(q[2] * rm.default_posture()[3 * idx(f) + 2], 0.0);
    }
  }
  // The default posture is its own solution.
  for (Foot f : kFeet) {
    Vec3 q;
    ASSERT_TRUE(rm.leg_ik(f, rm.default_foot_in_base(f), q));
    EXPECT_LT((q - rm.default_posture().segment<3>(3 * idx(f))).norm(), 1e-9);
  }
  for (Foot f : kFeet) {
    Vec3 q = Vec3::Zero();
    EXPECT_FALSE(rm.leg_ik(f, rm.default_foot_in_base(f) + Vec3(0, 0, -0.5), q));
    EXPECT_FALSE(rm.leg_ik(f, Vec3(0, 0, -2.0), q));
    // Reachable in length but off the HAA range (foot far inside, under the other side).
    EXPECT_FALSE(
        rm.leg_ik(f, rm.default_foot_in_base(f) + Vec3(0, is_left(f) ? -0.8 : 0.8, 0.2), q));
  }
}

TEST(RobotModel, UpdateDoesNotAllocate) {
  RobotModel& rm = model();
  std::mt19937 rng(9);
  const State s = random_state(rng, rm);
  rm.update(s.q, s.v);
  {
    // The counter sees allocations at all (otherwise the check below would be vacuous).
    const quadstep::testing::AllocationCounter probe;
    int* volatile p = new int(3);  // volatile: the allocation cannot be elided
    delete p;
    ASSERT_GT(probe.count(), 0);
  }
  const quadstep::testing::AllocationCounter allocations;
  for (int i = 0; i < 100; ++i) rm.update(s.q, s.v);
  Vec3 q = rm.default_posture().head<3>();
  bool ok = rm.leg_ik(Foot::LF, rm.default_foot_in_base(Foot::LF), q);
  EXPECT_TRUE(ok);
  EXPECT_EQ(allocations.count(), 0);
}

TEST(RobotModel, TrunkMassScale) {
  const RobotModel heavy(model_path(), 1.1);
  EXPECT_NEAR(heavy.total_mass() - model().total_mass(), 0.1 * 60.96, 1e-9);
}

TEST(RobotModel, BadFileNamesIt) {
  try {
    RobotModel rm("/nonexistent/hyq.xml");
    FAIL() << "expected InputError";
  } catch (const InputError& e) {
    EXPECT_NE(std::string(e.what()).find("/nonexistent/hyq.xml"), std::string::npos);
  }
  EXPECT_THROW(RobotModel(model_path(), -1.0), InputError);
}

}  // namespace
}  // namespace quadstep::robot
