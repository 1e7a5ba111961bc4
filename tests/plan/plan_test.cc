#include <gtest/gtest.h>

#include <atomic>
#include <cmath>
#include <cstdlib>
#include <new>

#include "quadstep/core/math.h"
#include "quadstep/plan/motion_plan.h"
#include "quadstep/plan/trajectory.h"
#include "support/alloc_counter.h"

namespace quadstep::plan {
namespace {

constexpr double kH = 1e-5;  // finite-difference step

TEST(Quintic, MeetsBoundaryConditions) {
  const Quintic q(0.3, -1.0, 2.0, 1.2, 0.5, -3.0, 0.8);
  EXPECT_NEAR(q.pos(0), 0.3, 1e-12);
  EXPECT_NEAR(q.vel(0), -1.0, 1e-12);
  EXPECT_NEAR(q.acc(0), 2.0, 1e-12);
  EXPECT_NEAR(q.pos(0.8), 1.2, 1e-10);
  EXPECT_NEAR(q.vel(0.8), 0.5, 1e-10);
  EXPECT_NEAR(q.acc(0.8), -3.0, 1e-9);
}

TEST(Quintic, DerivativesMatchFiniteDifferences) {
  const Quintic q(-0.2, 0.4, 1.0, 0.7, -0.1, 0.5, 1.3);
  for (double t = 0.05; t < 1.25; t += 0.1) {
    EXPECT_NEAR(q.vel(t), (q.pos(t + kH) - q.pos(t - kH)) / (2 * kH), 1e-7);
    EXPECT_NEAR(q.acc(t), (q.vel(t + kH) - q.vel(t - kH)) / (2 * kH), 1e-6);
  }
}

TEST(Quintic, ClampsOutsideTheInterval) {
  const Quintic q(0.0, 0.0, 0.0, 1.0, 0.0, 0.0, 2.0);
  EXPECT_DOUBLE_EQ(q.pos(-1.0), q.pos(0.0));
  EXPECT_DOUBLE_EQ(q.pos(5.0), q.pos(2.0));
  // Zero duration holds the end state.
  const Quintic z(0.0, 0.0, 0.0, 2.0, 0.0, 0.0, 0.0);
  EXPECT_DOUBLE_EQ(z.pos(0.3), 2.0);
  EXPECT_DOUBLE_EQ(z.vel(0.3), 0.0);
}

TEST(Quintic3, RestToRest) {
  const Vec3 a(0, 1, 2), b(1, -1, 0.5);
  const auto q = Quintic3::rest_to_rest(a, b, 0.5);
  EXPECT_TRUE(q.pos(0).isApprox(a));
  EXPECT_LT((q.pos(0.5) - b).norm(), 1e-12);
  EXPECT_LT(q.vel(0).norm() + q.vel(0.5).norm() + q.acc(0).norm() + q.acc(0.5).norm(), 1e-9);
  EXPECT_LT((q.pos(0.25) - 0.5 * (a + b)).norm(), 1e-12);  // symmetric profile
}

TEST(CubicSpline, NaturalInterpolatesWithZeroEndCurvature) {
  const auto s = CubicSpline::natural({0, 0.5, 1.0, 2.0}, {0, 1, 0.5, 2});
  EXPECT_NEAR(s.pos(0.5), 1.0, 1e-12);
  EXPECT_NEAR(s.pos(1.0), 0.5, 1e-12);
  EXPECT_NEAR(s.pos(2.0), 2.0, 1e-12);
  EXPECT_NEAR(s.acc(0.0), 0.0, 1e-12);
  EXPECT_NEAR(s.acc(2.0), 0.0, 1e-9);
  // C2 at the knots and derivatives against finite differences.
  for (double k : {0.5, 1.0}) {
    EXPECT_NEAR(s.vel(k - 1e-9), s.vel(k + 1e-9), 1e-6);
    EXPECT_NEAR(s.acc(k - 1e-9), s.acc(k + 1e-9), 1e-6);
  }
  for (double t = 0.05; t < 1.95; t += 0.1) {
    EXPECT_NEAR(s.vel(t), (s.pos(t + kH) - s.pos(t - kH)) / (2 * kH), 1e-6);
    EXPECT_NEAR(s.acc(t), (s.vel(t + kH) - s.vel(t - kH)) / (2 * kH), 1e-5);
  }
}

TEST(CubicSpline, ClampedMeetsEndSlopesAndReproducesCubics) {
  // A clamped spline reproduces a cubic exactly.
  auto f = [](double t) { return 1 + t - 2 * t * t + 0.5 * t * t * t; };
  auto df = [](double t) { return 1 - 4 * t + 1.5 * t * t; };
  const auto s =
      CubicSpline::clamped({0, 0.3, 1.1, 2.0}, {f(0), f(0.3), f(1.1), f(2.0)}, df(0), df(2.0));
  EXPECT_NEAR(s.vel(0), df(0), 1e-10);
  EXPECT_NEAR(s.vel(2.0), df(2.0), 1e-10);
  for (double t = 0; t <= 2.0; t += 0.07) EXPECT_NEAR(s.pos(t), f(t), 1e-10);
  EXPECT_THROW(CubicSpline::natural({0, 0}, {1, 2}), std::invalid_argument);
  // Segments as polynomials in local time match the spline exactly.
  for (int i = 0; i < s.num_segments(); ++i) {
    const Quintic q = s.segment_polynomial(i);
    const double t0 = i == 0 ? 0.0 : (i == 1 ? 0.3 : 1.1);
    for (double u = 0; u <= q.duration(); u += 0.05) {
      EXPECT_NEAR(q.pos(u), s.pos(t0 + u), 1e-12);
      EXPECT_NEAR(q.vel(u), s.vel(t0 + u), 1e-10);
      EXPECT_NEAR(q.acc(u), s.acc(t0 + u), 1e-9);
    }
  }
}

TEST(SwingTrajectory, ApexAndEndpoints) {
  const Vec3 a(0, 0, 0.02), b(0.2, 0.05, 0.12);
  const SwingTrajectory s(a, b, 0.6, 0.1);
  const double dxy = std::hypot(0.2, 0.05);
  const double apex = 0.12 + 0.1 * std::cos(std::atan(0.1 / dxy));
  EXPECT_NEAR(s.apex_height(), apex, 1e-12);
  Vec3 p, v, acc;
  s.eval(0.3, p, v, acc);
  EXPECT_NEAR(p.z(), apex, 1e-12);
  EXPECT_NEAR(v.z(), 0.0, 1e-12);
  // The apex is the highest point.
  for (double t = 0; t <= 0.6; t += 0.01) EXPECT_LE(s.pos(t).z(), apex + 1e-12);
  for (double t : {0.0, 0.6}) {
    s.eval(t, p, v, acc);
    EXPECT_LT(v.norm(), 1e-10);
    EXPECT_LT(acc.norm(), 1e-8);
  }
  EXPECT_LT((s.pos(0) - a).norm(), 1e-12);
  EXPECT_LT((s.pos(0.6) - b).norm(), 1e-12);
  // Flat step: full step height.
  EXPECT_NEAR(SwingTrajectory(a, Vec3(0.2, 0, 0.02), 0.5, 0.1).apex_height(), 0.12, 1e-12);
  // Velocity against finite differences, away from the apex junction.
  for (double t = 0.02; t < 0.6; t += 0.05) {
    s.eval(t, p, v, acc);
    EXPECT_LT((v - (s.pos(t + kH) - s.pos(t - kH)) / (2 * kH)).norm(), 1e-7);
  }
}

TEST(EulerRates, OmegaMatchesRotationFiniteDifferences) {
  const Vec3 rpy0(0.1, -0.2, 0.3), rate(0.5, -0.3, 0.8), accel(0.2, 0.1, -0.4);
  auto rpy_at = [&](double t) -> Vec3 { return rpy0 + rate * t + 0.5 * accel * t * t; };
  auto omega_at = [&](double t) {
    Vec3 w, wd;
    euler_rates_to_omega(rpy_at(t), rate + accel * t, accel, w, wd);
    return std::pair{w, wd};
  };
  const double t = 0.4;
  const Mat3 dR = (rpy_to_matrix(rpy_at(t + kH)) - rpy_to_matrix(rpy_at(t - kH))) / (2 * kH);
  const Mat3 W = dR * rpy_to_matrix(rpy_at(t)).transpose();  // skew(ω) in the world frame
  const auto [w, wd] = omega_at(t);
  EXPECT_LT((Vec3(W(2, 1), W(0, 2), W(1, 0)) - w).norm(), 1e-7);
  const Vec3 wd_fd = (omega_at(t + kH).first - omega_at(t - kH).first) / (2 * kH);
  EXPECT_LT((wd - wd_fd).norm(), 1e-6);
}

// A hand-made plan: 4-foot shift, LF swing, 4-foot shift, with continuous CoM states.
MotionPlan make_plan() {
  FootArray<Vec3> feet{Vec3(0.37, 0.33, 0), Vec3(0.37, -0.33, 0), Vec3(-0.37, 0.33, 0),
                       Vec3(-0.37, -0.33, 0)};
  MotionPlan plan;
  const Vec3 c0(0, 0, 0.58), c1(0.05, -0.08, 0.58), c2(0.1, -0.06, 0.58), c3(0.1, 0, 0.58);
  Phase p;
  p.t_start = 1.0;
  p.duration = 0.4;
  p.com = Quintic3::rest_to_rest(c0, c1, 0.4);
  p.rpy = Quintic3::constant(Vec3::Zero(), 0.4);
  p.foot_start = p.foot_end = feet;
  plan.append(p);

  Phase s;
  s.duration = 0.5;
  s.stance = {false, true, true, true};
  s.com = Quintic3::rest_to_rest(c1, c2, 0.5);
  s.rpy = Quintic3::rest_to_rest(Vec3::Zero(), Vec3(0, -0.05, 0), 0.5);
  s.foot_start = feet;
  feet[0] += Vec3(0.2, 0, 0);
  s.foot_end = feet;
  s.swing[0] = SwingTrajectory(s.foot_start[0], s.foot_end[0], 0.5, 0.1);
  plan.append(s);

  Phase e;
  e.duration = 0.3;
  e.com = Quintic3::rest_to_rest(c2, c3, 0.3);
  e.rpy = Quintic3::constant(Vec3(0, -0.05, 0), 0.3);
  e.foot_start = e.foot_end = feet;
  plan.append(e);
  return plan;
}

TEST(MotionPlan, TimesAndClamping) {
  const MotionPlan plan = make_plan();
  EXPECT_FALSE(plan.empty());
  EXPECT_DOUBLE_EQ(plan.t_start(), 1.0);
  EXPECT_NEAR(plan.duration(), 1.2, 1e-12);
  EXPECT_NEAR(plan.phase(2).t_start, 1.9, 1e-12);
  Reference r;
  plan.sample(10.0, r);
  EXPECT_EQ(r.phase_index, 2);
  EXPECT_LT((r.com_pos - Vec3(0.1, 0, 0.58)).norm(), 1e-12);
  EXPECT_LT(r.com_vel.norm(), 1e-12);
  plan.sample(0.0, r);
  EXPECT_EQ(r.phase_index, 0);
  EXPECT_LT((r.com_pos - Vec3(0, 0, 0.58)).norm(), 1e-12);
  EXPECT_TRUE(MotionPlan().empty());
  EXPECT_DOUBLE_EQ(MotionPlan().duration(), 0.0);
}

TEST(MotionPlan, SampleIsContinuousAcrossPhases) {
  const MotionPlan plan = make_plan();
  Reference a, b;
  for (int k = 1; k < plan.num_phases(); ++k) {
    const double tb = plan.phase(k).t_start;
    plan.sample(tb - 1e-9, a);
    plan.sample(tb + 1e-9, b);
    EXPECT_EQ(a.phase_index, k - 1);
    EXPECT_EQ(b.phase_index, k);
    EXPECT_LT((a.com_pos - b.com_pos).norm(), 1e-7);
    EXPECT_LT((a.com_vel - b.com_vel).norm(), 1e-6);
    EXPECT_LT((a.base_rot - b.base_rot).norm(), 1e-7);
    EXPECT_LT((a.base_omega - b.base_omega).norm(), 1e-6);
    for (int f = 0; f < kNumLegs; ++f) {
      EXPECT_LT((a.foot_pos[f] - b.foot_pos[f]).norm(), 1e-7);
      EXPECT_LT((a.foot_vel[f] - b.foot_vel[f]).norm(), 1e-6);
    }
  }
}

TEST(MotionPlan, ContactTiming) {
  const MotionPlan plan = make_plan();
  Reference r;
  plan.sample(1.1, r);
  EXPECT_TRUE(r.in_contact[0]);
  EXPECT_NEAR(r.time_to_liftoff[0], 0.3, 1e-12);
  EXPECT_TRUE(std::isinf(r.time_to_liftoff[1]));
  EXPECT_TRUE(std::isinf(r.time_since_touchdown[1]));
  plan.sample(1.6, r);
  EXPECT_FALSE(r.in_contact[0]);
  EXPECT_EQ(r.time_to_liftoff[0], 0.0);
  plan.sample(2.0, r);
  EXPECT_TRUE(r.in_contact[0]);
  EXPECT_NEAR(r.time_since_touchdown[0], 0.1, 1e-12);
  EXPECT_TRUE(std::isinf(r.time_to_liftoff[0]));
}

TEST(MotionPlan, TrimKeepsTouchdownHistoryAndShiftMovesTimes) {
  MotionPlan plan = make_plan();
  plan.trim_before(1.95);
  ASSERT_EQ(plan.num_phases(), 1);
  Reference r;
  plan.sample(2.0, r);
  EXPECT_NEAR(r.time_since_touchdown[0], 0.1, 1e-12);
  plan.shift_time(1.0);
  EXPECT_NEAR(plan.t_start(), 2.9, 1e-12);
  plan.sample(3.0, r);
  EXPECT_NEAR(r.time_since_touchdown[0], 0.1, 1e-12);
  // Trimming past the end keeps the last phase, so the final state is still held.
  plan.trim_before(100.0);
  EXPECT_EQ(plan.num_phases(), 1);
}

TEST(MotionPlan, SampleAllocatesNothing) {
  const MotionPlan plan = make_plan();
  Reference r;
  const quadstep::testing::AllocationCounter allocations;
  for (double t = 0.5; t < 3.0; t += 0.001) plan.sample(t, r);
  EXPECT_EQ(allocations.count(), 0);
}

}  // namespace
}  // namespace quadstep::plan
