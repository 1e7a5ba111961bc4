#include "quadstep/planners/preview/cart_table.h"

#include <gtest/gtest.h>

#include <cmath>
#include <numbers>
#include <random>
#include <stdexcept>

namespace quadstep::planners::preview {
namespace {

struct RandomPhase {
  State s0;
  double duration;
  Vec2 shift;
  Vec3 normal;
};

RandomPhase random_phase(std::mt19937_64& rng) {
  std::uniform_real_distribution<double> u(-1.0, 1.0);
  RandomPhase p;
  p.s0.cop = Vec3(u(rng), u(rng), 0.1 * u(rng));
  p.s0.com_pos = p.s0.cop + Vec3(0.2 * u(rng), 0.2 * u(rng), 0.6 + 0.2 * u(rng));
  p.s0.com_vel = Vec3(0.5 * u(rng), 0.5 * u(rng), 0.0);
  p.duration = 0.55 + 0.45 * u(rng);  // (0.1, 1.0) s
  p.shift = Vec2(0.3 * u(rng), 0.3 * u(rng));
  p.normal = Vec3(0.3 * u(rng), 0.3 * u(rng), 1.0).normalized();
  return p;
}

// Oracle: RK4 on the horizontal cart-table ODE c̈ = ω²(c − u(t)), u(t) = u0 + (t/T)Δu.
void integrate_rk4(const RandomPhase& p, double t_end, Vec2& pos, Vec2& vel) {
  const double h = p.s0.com_pos.z() - p.s0.cop.z();
  const double w2 = kGravity / h;
  const Vec2 u0 = p.s0.cop.head<2>();
  auto cop = [&](double t) -> Vec2 { return u0 + (t / p.duration) * p.shift; };
  pos = p.s0.com_pos.head<2>();
  vel = p.s0.com_vel.head<2>();
  const int steps = static_cast<int>(std::ceil(t_end / 1e-4));
  const double dt = t_end / steps;
  for (int i = 0; i < steps; ++i) {
    const double t = i * dt;
    const Vec2 k1x = vel, k1v = w2 * (pos - cop(t));
    const Vec2 k2x = vel + 0.5 * dt * k1v, k2v = w2 * (pos + 0.5 * dt * k1x - cop(t + 0.5 * dt));
    const Vec2 k3x = vel + 0.5 * dt * k2v, k3v = w2 * (pos + 0.5 * dt * k2x - cop(t + 0.5 * dt));
    const Vec2 k4x = vel + dt * k3v, k4v = w2 * (pos + dt * k3x - cop(t + dt));
    pos += dt / 6.0 * (k1x + 2.0 * k2x + 2.0 * k3x + k4x);
    vel += dt / 6.0 * (k1v + 2.0 * k2v + 2.0 * k3v + k4v);
  }
}

TEST(CartTable, MatchesNumericalIntegration) {
  // Eq. (3) against RK4 of the model's ODE, at the phase end and mid-phase, over random phases.
  std::mt19937_64 rng(3);
  for (int trial = 0; trial < 100; ++trial) {
    const RandomPhase p = random_phase(rng);
    for (const double frac : {0.37, 1.0}) {
      const double t = frac * p.duration;
      Vec2 pos, vel;
      integrate_rk4(p, t, pos, vel);
      const State s = sample(p.s0, p.duration, p.shift, p.normal, t);
      EXPECT_LT((s.com_pos.head<2>() - pos).norm(), 1e-6) << "trial " << trial;
      EXPECT_LT((s.com_vel.head<2>() - vel).norm(), 1e-6) << "trial " << trial;
    }
    State s1;
    propagate(p.s0, p.duration, p.shift, p.normal, s1);
    Vec2 pos, vel;
    integrate_rk4(p, p.duration, pos, vel);
    EXPECT_LT((s1.com_pos.head<2>() - pos).norm(), 1e-6);
    EXPECT_LT((s1.com_vel.head<2>() - vel).norm(), 1e-6);
  }
}

TEST(CartTable, StartsAtInitialStateAndEndsAtShiftedCop) {
  std::mt19937_64 rng(5);
  for (int trial = 0; trial < 20; ++trial) {
    const RandomPhase p = random_phase(rng);
    const CartTablePhase phase(p.s0, p.duration, p.shift, p.normal);
    const State a = phase.at(0.0);
    EXPECT_LT((a.com_pos - p.s0.com_pos).norm(), 1e-12);
    EXPECT_LT((a.com_vel.head<2>() - p.s0.com_vel.head<2>()).norm(), 1e-12);
    EXPECT_LT((a.cop - p.s0.cop).norm(), 1e-12);
    const State b = phase.end();
    EXPECT_LT((b.cop.head<2>() - (p.s0.cop.head<2>() + p.shift)).norm(), 1e-12);
  }
}

TEST(CartTable, DerivativesMatchFiniteDifferences) {
  // Velocity = d pos/dt and acceleration = d vel/dt (central differences), in x, y and z; and
  // the acceleration satisfies the model, c̈ = ω²(c − u).
  std::mt19937_64 rng(11);
  const double dt = 1e-6;
  for (int trial = 0; trial < 50; ++trial) {
    const RandomPhase p = random_phase(rng);
    const CartTablePhase phase(p.s0, p.duration, p.shift, p.normal);
    for (const double frac : {0.1, 0.5, 0.9}) {
      const double t = frac * p.duration;
      const State s = phase.at(t), sp = phase.at(t + dt), sm = phase.at(t - dt);
      const Vec3 fd_vel = (sp.com_pos - sm.com_pos) / (2.0 * dt);
      const Vec3 fd_acc = (sp.com_vel - sm.com_vel) / (2.0 * dt);
      EXPECT_LT((s.com_vel - fd_vel).norm(), 1e-6 * (1.0 + s.com_vel.norm()));
      EXPECT_LT((s.com_acc - fd_acc).norm(), 1e-5 * (1.0 + s.com_acc.norm()));
      const Vec2 model = phase.omega() * phase.omega() * (s.com_pos - s.cop).head<2>();
      EXPECT_LT((s.com_acc.head<2>() - model).norm(), 1e-9 * (1.0 + model.norm()));
    }
  }
}

TEST(CartTable, ZeroDurationLeavesStateUnchanged) {
  State s0;
  s0.com_pos = Vec3(0.1, -0.2, 0.65);
  s0.com_vel = Vec3(0.3, 0.1, 0.0);
  s0.com_acc = Vec3(1.0, -2.0, 0.0);
  s0.cop = Vec3(0.05, -0.1, 0.02);
  const Vec3 n = Vec3(0.2, -0.1, 1.0).normalized();
  State s1;
  propagate(s0, 0.0, Vec2(0.3, -0.2), n, s1);
  EXPECT_EQ(s1.com_pos, s0.com_pos);
  EXPECT_EQ(s1.com_vel, s0.com_vel);
  EXPECT_EQ(s1.com_acc, s0.com_acc);
  EXPECT_EQ(s1.cop, s0.cop);
  const State s = sample(s0, 0.0, Vec2(0.3, -0.2), n, 0.5);
  EXPECT_EQ(s.com_pos, s0.com_pos);
  // In place: the output may alias the input.
  State s2 = s0;
  propagate(s2, 0.4, Vec2(0.1, 0.0), n, s2);
  State s3;
  propagate(s0, 0.4, Vec2(0.1, 0.0), n, s3);
  EXPECT_EQ(s2.com_pos, s3.com_pos);
}

TEST(CartTable, FollowsTiltedSupportPlane) {
  // A 15° ramp rising along +x (normal tilted back) and a roll: the CoP stays on the plane, the
  // CoM rises by the same amount (constant pendulum height), ż = Δz/T, z̈ = 0.
  const double a = 15.0 * std::numbers::pi / 180.0;
  const Vec3 n = Vec3(-std::sin(a), 0.1, std::cos(a)).normalized();
  State s0;
  s0.cop = Vec3(0.0, 0.0, 0.1);
  s0.com_pos = Vec3(0.02, 0.01, 0.7);
  s0.com_vel = Vec3(0.1, 0.0, 0.0);
  const double T = 0.6;
  const Vec2 shift(0.2, -0.05);
  const CartTablePhase phase(s0, T, shift, n);
  const double h0 = s0.com_pos.z() - s0.cop.z();
  for (const double t : {0.0, 0.2, 0.45, T}) {
    const State s = phase.at(t);
    EXPECT_NEAR(n.dot(s.cop - s0.cop), 0.0, 1e-12) << "t " << t;
    EXPECT_NEAR(s.com_pos.z() - s.cop.z(), h0, 1e-12);
    EXPECT_NEAR(s.com_vel.z(), phase.cop_dz() / T, 1e-12);
    EXPECT_EQ(s.com_acc.z(), 0.0);
  }
  // Moving up the ramp (+x) raises the CoP: Δz = tan(15°)·0.2 corrected by the roll term.
  const double dz = -(n.x() * shift.x() + n.y() * shift.y()) / n.z();
  EXPECT_NEAR(phase.cop_dz(), dz, 1e-15);
  EXPECT_GT(phase.cop_dz(), 0.0);
  // A flat plane keeps the heights.
  const State flat = CartTablePhase(s0, T, shift, Vec3::UnitZ()).end();
  EXPECT_EQ(flat.cop.z(), s0.cop.z());
  EXPECT_EQ(flat.com_pos.z(), s0.com_pos.z());
}

TEST(CartTable, ShiftToWorldRotatesByYaw) {
  const Vec2 w = shift_to_world(Vec2(1.0, 0.0), std::numbers::pi / 2.0);
  EXPECT_NEAR(w.x(), 0.0, 1e-15);
  EXPECT_NEAR(w.y(), 1.0, 1e-15);
}

TEST(CartTable, RejectsInvalidPhases) {
  State s0;
  s0.com_pos = Vec3(0.0, 0.0, 0.0);  // CoM at the CoP height: no pendulum
  EXPECT_THROW(CartTablePhase(s0, 0.5, Vec2::Zero(), Vec3::UnitZ()), std::invalid_argument);
  s0.com_pos.z() = 0.6;
  EXPECT_THROW(CartTablePhase(s0, -0.1, Vec2::Zero(), Vec3::UnitZ()), std::invalid_argument);
  EXPECT_THROW(CartTablePhase(s0, 0.5, Vec2::Zero(), Vec3::UnitX()), std::invalid_argument);
}


// Heading's rotations are shift_to_world's by the yaw and by minus the yaw, bit for bit, over
// yaws around the circle and past it (the coupled cost computes them once per start).
TEST(CartTable, HeadingRotatesAsShiftToWorld) {
  std::mt19937 rng(9);
  std::uniform_real_distribution<double> yaw(-7.0, 7.0), u(-1.0, 1.0);
  for (int k = 0; k < 2000; ++k) {
    const double a = yaw(rng);
    const Heading h(a);
    const Vec2 v(u(rng), u(rng));
    ASSERT_EQ(h.to_world(v), shift_to_world(v, a)) << a;
    ASSERT_EQ(h.to_horizontal(v), shift_to_world(v, -a)) << a;
  }
}

}  // namespace
}  // namespace quadstep::planners::preview
