#pragma once
// Trajectory primitives shared by every planner: fifth-order polynomials (the CoM and swing
// splines of Sec. IV-A and of the decoupled planner), cubic splines (trunk attitude, Sec.
// IV-A1b) and the authors' swing trajectory. All evaluations are allocation-free.
#include <array>
#include <vector>

#include "quadstep/core/types.h"

namespace quadstep::plan {

// 1-D quintic p(t) = Σ c_k t^k on [0, T]. Evaluation clamps t to [0, T].
class Quintic {
 public:
  // The constant 0 over zero duration.
  Quintic() = default;
  // Boundary position/velocity/acceleration at t = 0 and t = T. T <= 0 gives the end state
  // (p1, v1, a1) held for every t.
  Quintic(double p0, double v0, double a0, double p1, double v1, double a1, double duration);
  // Holds `p` over `duration` (zero velocity and acceleration).
  static Quintic constant(double p, double duration);
  // Any polynomial of degree <= 5 (e.g. one cubic-spline segment: c4 = c5 = 0).
  static Quintic from_coefficients(const std::array<double, 6>& c, double duration);

  double duration() const { return duration_; }
  const std::array<double, 6>& coefficients() const { return c_; }

  double pos(double t) const;
  double vel(double t) const;
  double acc(double t) const;
  void eval(double t, double& pos, double& vel, double& acc) const;

 private:
  std::array<double, 6> c_{};
  double duration_ = 0.0;
};

// Three independent quintics (x, y, z) on a common duration.
class Quintic3 {
 public:
  Quintic3() = default;
  Quintic3(const Vec3& p0, const Vec3& v0, const Vec3& a0, const Vec3& p1, const Vec3& v1,
           const Vec3& a1, double duration);
  // Rest to rest: zero velocity and acceleration at both ends.
  static Quintic3 rest_to_rest(const Vec3& p0, const Vec3& p1, double duration);
  static Quintic3 constant(const Vec3& p, double duration);
  static Quintic3 from_axes(const Quintic& x, const Quintic& y, const Quintic& z);

  double duration() const { return axis_[0].duration(); }
  const Quintic& axis(int i) const { return axis_[i]; }

  Vec3 pos(double t) const;
  Vec3 vel(double t) const;
  Vec3 acc(double t) const;
  void eval(double t, Vec3& pos, Vec3& vel, Vec3& acc) const;

 private:
  std::array<Quintic, 3> axis_{};
};

// Cubic spline through knots (t_i, y_i), t strictly increasing, >= 2 knots. Natural (zero
// second derivative at both ends) or clamped (given end slopes). Evaluation clamps t to the
// knot range and allocates nothing.
class CubicSpline {
 public:
  CubicSpline() = default;
  static CubicSpline natural(std::vector<double> t, std::vector<double> y);
  static CubicSpline clamped(std::vector<double> t, std::vector<double> y, double slope_start,
                             double slope_end);

  bool empty() const { return t_.empty(); }
  int num_segments() const { return empty() ? 0 : static_cast<int>(t_.size()) - 1; }
  // Segment i (knots i, i+1) as a polynomial in local time 0..(t_{i+1} − t_i), exactly, e.g.
  // to put one segment into a Phase.
  Quintic segment_polynomial(int i) const;
  double t_begin() const { return t_.front(); }
  double t_end() const { return t_.back(); }

  double pos(double t) const;
  double vel(double t) const;
  double acc(double t) const;
  void eval(double t, double& pos, double& vel, double& acc) const;

 private:
  // Solves for the knot second derivatives m_ (tridiagonal system).
  void solve(bool clamped, double slope_start, double slope_end);
  // Segment index and local time for t.
  int segment(double t, double& local) const;

  std::vector<double> t_;
  std::vector<double> y_;
  std::vector<double> m_;  // second derivatives at the knots
};

// Swing-foot trajectory of the authors (FootSplinePatternGenerator, reference Sec. 2.3):
// x and y are one quintic each over the swing duration T; z is two quintic pieces, a lift over
// T/2 to the apex and a touch-down over T/2 to the target, with
//   apex = max(z_start, z_target) + step_height·cos(atan(|Δz| / ‖Δxy‖)).
// Zero velocity and acceleration at lift-off, at the apex (z) and at touch-down. World frame;
// time is local, 0 = lift-off, clamped to [0, T].
class SwingTrajectory {
 public:
  SwingTrajectory() = default;
  SwingTrajectory(const Vec3& start, const Vec3& target, double duration, double step_height);

  double duration() const { return x_.duration(); }
  const Vec3& start() const { return start_; }
  const Vec3& target() const { return target_; }
  double apex_height() const { return apex_; }

  void eval(double t, Vec3& pos, Vec3& vel, Vec3& acc) const;
  Vec3 pos(double t) const;

 private:
  Vec3 start_ = Vec3::Zero();
  Vec3 target_ = Vec3::Zero();
  double apex_ = 0.0;
  Quintic x_, y_, z_lift_, z_down_;
};

}  // namespace quadstep::plan
