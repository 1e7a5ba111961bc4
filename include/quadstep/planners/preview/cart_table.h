#pragma once
// The linear-controlled cart-table phase of the coupled planner's preview model (Sec. IV-A 1a,
// eqs. 2–3; ref. §2.3 "Preview model"), in closed form.
//
// Horizontal: the CoP moves linearly, u(t) = u0 + (t/T)·Δu (eq. 2), and the CoM obeys the
// cart-table dynamics c̈ = ω²(c − u(t)) with ω = √(g/h), h = CoM_z − CoP_z at the phase start.
// The solution (eq. 3) is c(t) = β1·e^{ωt} + β2·e^{−ωt} + u0 + (Δu/T)·t with
// β1,2 = (c0 − u0)/2 ± (ċ0·T − Δu)/(2ωT).
// Vertical: the CoP slides on the support plane of normal n, Δz = −(n_xy·Δu)/n_z, and the CoM z
// moves by the same amount, so the pendulum height h stays constant (ż = Δz/T, z̈ = 0).
//
// All quantities are in the world frame; a CoP shift given in the horizontal frame H (the
// decision variables of eq. 8) is rotated by the base yaw first (shift_to_world). Fixed-size
// types only: nothing allocates.
#include <cmath>

#include "quadstep/core/types.h"

namespace quadstep::planners::preview {

inline constexpr double kGravity = 9.81;

// Preview state s = (CoM position, velocity, acceleration, CoP); the support region σ of the
// paper's state is the schedule's business, not the model's.
struct State {
  Vec3 com_pos = Vec3::Zero();
  Vec3 com_vel = Vec3::Zero();
  Vec3 com_acc = Vec3::Zero();
  Vec3 cop = Vec3::Zero();
};

// A CoP shift expressed in the horizontal frame, rotated into the world frame.
Vec2 shift_to_world(const Vec2& shift_h, double yaw);

// A yaw's rotations with the cosines and sines computed once: to_world(v) is
// shift_to_world(v, yaw) and to_horizontal(v) is shift_to_world(v, −yaw), bit for bit (the same
// expressions; a cycle's rollouts rotate by one fixed yaw about fifteen times each).
struct Heading {
  explicit Heading(double yaw = 0.0)
      : c(std::cos(yaw)), s(std::sin(yaw)), c_back(std::cos(-yaw)), s_back(std::sin(-yaw)) {}
  Vec2 to_world(const Vec2& v) const { return {c * v.x() - s * v.y(), s * v.x() + c * v.y()}; }
  Vec2 to_horizontal(const Vec2& v) const {
    return {c_back * v.x() - s_back * v.y(), s_back * v.x() + c_back * v.y()};
  }
  double c, s, c_back, s_back;
};

// One phase: the coefficients of eq. (3) for a start state, duration, CoP shift and support
// plane, evaluated at any t in [0, T] (t is clamped to it). T = 0 is a valid, instantaneous
// phase: the state is returned unchanged. Throws std::invalid_argument if the pendulum height
// is not positive, T < 0, or the plane normal is horizontal.
class CartTablePhase {
 public:
  CartTablePhase(const State& s0, double duration, const Vec2& cop_shift, const Vec3& plane_normal,
                 double gravity = kGravity);

  // State at time t since the phase start.
  State at(double t) const;
  State end() const { return at(duration_); }
  // end() with e^{ωT} given (a caller that has it already: std::exp(omega() * duration())).
  State end(double exp_omega_t) const { return at(duration_, exp_omega_t); }

  double duration() const { return duration_; }
  double omega() const { return omega_; }
  double height() const { return height_; }
  // CoP height change over the phase (the support-plane rule).
  double cop_dz() const { return dz_; }
  const Vec2& beta1() const { return beta1_; }
  const Vec2& beta2() const { return beta2_; }

 private:
  State s0_;
  double duration_;
  Vec2 shift_;
  double height_, omega_, dz_;
  Vec2 beta1_ = Vec2::Zero(), beta2_ = Vec2::Zero();
  State at(double t, double ep) const;  // at(t) with ep = e^{ωt}
};

// End state of a phase (s1 = state at T).
void propagate(const State& s0, double duration, const Vec2& cop_shift, const Vec3& plane_normal,
               State& s1, double gravity = kGravity);

// State at time t in [0, T] of a phase (for trajectories; no allocation).
State sample(const State& s0, double duration, const Vec2& cop_shift, const Vec3& plane_normal,
             double t, double gravity = kGravity);

}  // namespace quadstep::planners::preview
