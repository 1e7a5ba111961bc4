#include "quadstep/planners/preview/preview_model.h"

#include <algorithm>
#include <cmath>
#include <limits>

#include "quadstep/core/math.h"
#include "quadstep/robot/robot_model.h"

namespace quadstep::planners::preview {
namespace {

double cross2(const Vec2& a, const Vec2& b) { return a.x() * b.y() - a.y() * b.x(); }

// Feet in order around the body (LF, RF, RH, LH), so consecutive stance feet form the edges.
constexpr std::array<int, 4> kRing = {idx(Foot::LF), idx(Foot::RF), idx(Foot::RH), idx(Foot::LH)};

Vec2 rotate(const Vec2& v, double yaw) { return shift_to_world(v, yaw); }

// Rest-to-rest cubic from a to b over T (trunk attitude, Sec. IV-A1b): peak acceleration 6Δ/T².
plan::Quintic rest_cubic(double a, double b, double T) {
  if (T <= 0.0) return plan::Quintic::constant(b, 0.0);
  const double d = b - a;
  return plan::Quintic::from_coefficients(
      {a, 0.0, 0.0, 3.0 * d / (T * T), -2.0 * d / (T * T * T), 0.0}, T);
}

// Horizontal cart-table state with the virtual vertical of the model (CoM h above the CoP).
State horizontal_state(const PreviewParams& p, const Vec3& com_pos, const Vec3& com_vel,
                       const Vec3& com_acc, const Vec2& cop) {
  State s;
  s.com_pos << com_pos.x(), com_pos.y(), p.body_height;
  s.com_vel << com_vel.x(), com_vel.y(), 0.0;
  s.com_acc << com_acc.x(), com_acc.y(), 0.0;
  s.cop << cop.x(), cop.y(), 0.0;
  return s;
}

double ground_or(const terrain::TerrainModel& terrain, const Vec2& xy, double fallback) {
  const double h = terrain.height(xy.x(), xy.y());
  return std::isfinite(h) ? h : fallback;
}

}  // namespace

// ---------------------------------------------------------------- parameters

Vec2 max_angular_acceleration(const Mat3& inertia, double mass, double margin, double gravity) {
  // (4)-(5): Δp_y = τ_x/(m g), Δp_x = −τ_y/(m g), τ = I ω̇; (7) with |Δp| = r per axis.
  const double moment = margin * mass * gravity;
  return {moment / inertia(0, 0), moment / inertia(1, 1)};
}

PreviewParams PreviewParams::from_config(const Config& cfg, robot::RobotModel& model) {
  PreviewParams p;
  const std::string s = "coupled.preview.";
  p.body_height = cfg.get_positive(s + "body_height");
  p.foot_radius = model.foot_radius();
  auto pair = [&](const std::string& key) {
    const auto v = cfg.get_list(s + key, 2);
    return Vec2(v[0], v[1]);
  };
  p.stance_duration = pair("stance_duration");
  p.swing_duration = pair("swing_duration");
  p.cop_shift = pair("cop_shift");
  p.footshift = pair("foothold_region") / 2.0;
  const std::string fv = cfg.get<std::string>(s + "foothold_variable");
  if (fv == "com")
    p.foothold_variable = FootholdVariable::kCom;
  else if (fv == "liftoff")
    p.foothold_variable = FootholdVariable::kLiftoff;
  else
    cfg.fail(s + "foothold_variable",
                      "'" + fv + "' is not one of: com, liftoff");
  p.step_x = pair("step_x");
  p.step_y = cfg.get_positive(s + "step_y");
  if (!(p.step_x[0] < p.step_x[1]))
    cfg.fail(s + "step_x", "needs min < max");
  p.load_transfer = cfg.get_positive(s + "load_transfer");
  p.stability_margin = cfg.get_positive(s + "stability_margin");
  p.step_height = cfg.get_positive(s + "step_height");
  p.clearance = cfg.get_positive(s + "clearance");
  p.clearance_samples = std::max(2, cfg.get<int>(s + "clearance_samples"));
  if (!(p.stance_duration[0] >= 0 && p.stance_duration[1] > p.stance_duration[0] &&
        p.swing_duration[0] > p.load_transfer && p.swing_duration[1] > p.swing_duration[0]))
    throw_input_error(cfg.file_of(s + "swing_duration"), 0, s + "*_duration",
                      "needs 0 <= stance min < max and load_transfer < swing min < max");
  // Kinematic data of the robot at its default posture: the stance frame relative to the CoM
  // (Fig. 7) and the centroidal inertia of eq. (5).
  VecQ q = VecQ::Zero();
  q[2] = model.default_base_height();
  q[3] = 1.0;
  q.tail<kNumJoints>() = model.default_posture();
  model.update(q, VecV::Zero());
  const Vec3 com_in_base = model.com_position() - model.base_position();
  for (Foot f : kFeet) p.stance[idx(f)] = (model.default_foot_in_base(f) - com_in_base).head<2>();
  // Leg segment lengths for the shin keep-out's knee.
  {
    const Vec3 q0 = model.default_posture().segment<3>(0);
    const Vec3 knee = model.knee_in_base(Foot::LF, q0);
    p.thigh_length = (knee - model.hip_in_base(Foot::LF, q0)).norm();
    p.shin_length = (model.leg_fk(Foot::LF, q0) - knee).norm();
  }
  for (Foot f : kFeet)
    p.hfe_range[idx(f)] =
        Vec2(model.joint_min()[3 * idx(f) + 1], model.joint_max()[3 * idx(f) + 1]);
  // Hips and the leg length limit (the straightest knee within its joint range).
  double full_length = std::numeric_limits<double>::infinity();
  for (Foot f : kFeet) {
    const Vec3 q0 = model.default_posture().segment<3>(3 * idx(f));
    const Vec3 hip = model.hip_in_base(f, q0);
    p.hip_from_com[idx(f)] = hip - com_in_base;
    const int kfe = 3 * idx(f) + 2;
    Vec3 straight = q0;
    straight[2] = std::abs(model.joint_min()[kfe]) < std::abs(model.joint_max()[kfe])
                      ? model.joint_min()[kfe]
                      : model.joint_max()[kfe];
    full_length = std::min(full_length, (model.leg_fk(f, straight) - hip).norm());
  }
  p.max_leg_length = cfg.get_positive(s + "max_leg_extension") * full_length;
  p.max_angular_acceleration = preview::max_angular_acceleration(
      model.centroidal_inertia(), model.total_mass(), p.stability_margin, p.gravity);
  return p;
}

PreviewParams::TrunkEnd PreviewParams::trunk_end(const FootArray<Vec3>& feet_end,
                                                 const Vec2& com_xy, const Vec3& rpy_start,
                                                 double t_move) const {
  return trunk_end(feet_end, com_xy, rpy_start, t_move,
                   Vec2(std::cos(rpy_start.z()), std::sin(rpy_start.z())));
}

PreviewParams::TrunkEnd PreviewParams::trunk_end(const FootArray<Vec3>& feet_end,
                                                 const Vec2& com_xy, const Vec3& rpy_start,
                                                 double t_move, const Vec2& heading) const {
  const Vec3 plane = fit_plane(feet_end);
  const Vec2 rp_target = plane_roll_pitch(plane, heading);
  TrunkEnd out{rpy_start, Mat3::Identity(), 0.0};
  for (int a = 0; a < 2; ++a) {
    const double limit = max_angular_acceleration[a] * t_move * t_move / 6.0;
    out.rpy[a] = rpy_start[a] + std::clamp(rp_target[a] - rpy_start[a], -limit, limit);
  }
  out.R = rpy_to_matrix(out.rpy.x(), out.rpy.y(), heading.x(), heading.y());
  out.com_z = std::min(plane_com_height(plane, com_xy), max_com_height(com_xy, out.R, feet_end));
  return out;
}

double PreviewParams::max_com_height(const Vec2& com_xy, const Vec3& rpy,
                                     const FootArray<Vec3>& feet) const {
  return max_com_height(com_xy, rpy_to_matrix(rpy), feet);
}

double PreviewParams::max_com_height(const Vec2& com_xy, const Mat3& R,
                                     const FootArray<Vec3>& feet) const {
  double z_max = std::numeric_limits<double>::infinity();
  for (int l = 0; l < kNumLegs; ++l) {
    // Hip at CoM height 0; |hip + (0, 0, z) − foot| ≤ L ⇔ z ≤ foot_z − hip_z + √(L² − d²).
    const Vec3 hip = Vec3(com_xy.x(), com_xy.y(), 0.0) + R * hip_from_com[l];
    const double d2 = (hip.head<2>() - feet[l].head<2>()).squaredNorm();
    const double L2 = max_leg_length * max_leg_length;
    z_max = std::min(z_max, feet[l].z() - hip.z() + std::sqrt(std::max(L2 - d2, 0.0)));
  }
  return z_max;
}

void PreviewParams::bounds(VecX& lower, VecX& upper) const {
  lower.resize(kNumVariables);
  upper.resize(kNumVariables);
  for (int k = 0; k < kNumSlots; ++k) {
    const Vec2& dur = Layout::is_swing(k) ? swing_duration : stance_duration;
    lower[Layout::duration(k)] = dur[0];
    upper[Layout::duration(k)] = dur[1];
    lower.segment<2>(Layout::cop_shift(k)) = -cop_shift;
    upper.segment<2>(Layout::cop_shift(k)) = cop_shift;
    if (Layout::is_swing(k)) {
      const int f = Layout::footshift(k);
      if (foothold_variable == FootholdVariable::kCom) {
        lower.segment<2>(f) = -footshift;
        upper.segment<2>(f) = footshift;
      } else {
        lower.segment<2>(f) = Vec2(step_x[0], -step_y);
        upper.segment<2>(f) = Vec2(step_x[1], step_y);
      }
    }
  }
}

VecX PreviewParams::nominal() const {
  VecX x = VecX::Zero(kNumVariables);
  for (int k = 0; k < kNumSlots; ++k)
    x[Layout::duration(k)] =
        Layout::is_swing(k) ? std::max(swing_duration[0], 0.6) : std::max(stance_duration[0], 0.3);
  return x;
}

// ---------------------------------------------------------------- rollout

Vec2 foothold_xy(const PreviewParams& p, Foot f, const Vec2& com_xy, const Vec2& liftoff_xy,
                 const Vec2& v, double yaw) {
  return foothold_xy(p, f, com_xy, liftoff_xy, v, Heading(yaw));
}

Vec2 foothold_xy(const PreviewParams& p, Foot f, const Vec2& com_xy, const Vec2& liftoff_xy,
                 const Vec2& v, const Heading& heading) {
  // Authors: CoM at the end of the phase + stance posture + footshift (horizontal frame).
  if (p.foothold_variable == PreviewParams::FootholdVariable::kCom)
    return com_xy + heading.to_world(p.stance[idx(f)] + v);
  // Ours: lift-off position + step (horizontal frame).
  return liftoff_xy + heading.to_world(v);
}

Vec2 foothold_variables(const PreviewParams& p, Foot f, const Vec2& com_xy, const Vec2& liftoff_xy,
                        const Vec2& target_xy, double yaw) {
  if (p.foothold_variable == PreviewParams::FootholdVariable::kCom)
    return rotate(target_xy - com_xy, -yaw) - p.stance[idx(f)];
  return rotate(target_xy - liftoff_xy, -yaw);
}

Vec2 region_excess(const PreviewParams& p, Foot f, const Vec2& com_xy, const Vec2& foothold_xy,
                   double yaw) {
  return region_excess(p, f, com_xy, foothold_xy, Heading(yaw));
}

Vec2 region_excess(const PreviewParams& p, Foot f, const Vec2& com_xy, const Vec2& foothold_xy,
                   const Heading& heading) {
  const Vec2 off = heading.to_horizontal(foothold_xy - com_xy) - p.stance[idx(f)];
  return (off.cwiseAbs() - p.footshift).cwiseMax(0.0);
}

Vec2 stabilizing_shift(const PreviewParams& p, const State& s, double duration) {
  if (duration <= 1e-9) return Vec2::Zero();
  const double omega = std::sqrt(p.gravity / p.body_height);
  return stabilizing_shift(s, omega, duration, std::exp(omega * duration));
}

Vec2 stabilizing_shift(const State& s, double omega, double duration, double exp_omega_t) {
  // With e = ξ − p (ξ = x + ẋ/ω, the divergent component of the cart-table) and p(t) = p0 + δp
  // t/T, e(T) = e^{ωT}(e0 − δp/(ωT)) + δp/(ωT); this δp gives e(T) = 0.
  if (duration <= 1e-9) return Vec2::Zero();
  const Vec2 e0 = s.com_pos.head<2>() + s.com_vel.head<2>() / omega - s.cop.head<2>();
  const double E = exp_omega_t;
  return (omega * duration * E / (E - 1.0)) * e0;
}

void rollout(const PreviewParams& p, const PreviewStart& start, const Eigen::Ref<const VecX>& x,
             Rollout& out) {
  rollout(p, start, Heading(start.rpy.z()), x, out);
}

void rollout(const PreviewParams& p, const PreviewStart& start, const Heading& heading,
             const Eigen::Ref<const VecX>& x, Rollout& out) {
  const Vec3 up = Vec3::UnitZ();
  // The model's ω: every phase's pendulum is body_height tall (horizontal_state, and a level
  // support plane keeps it), so e^{ωT} serves the stabilizing shift and the phase's end state
  // alike (checked against the phase's own ω; the same values as with two exponentials).
  const double omega = std::sqrt(p.gravity / p.body_height);
  State s = horizontal_state(p, start.com_pos, start.com_vel, start.com_acc, start.cop);
  FootArray<Vec2> feet;
  for (int i = 0; i < kNumLegs; ++i) feet[i] = start.feet[i].head<2>();
  for (int i = 0; i < kNumSlots; ++i) {
    PhaseRollout& ph = out[i];
    ph.slot = (start.slot + i) % kNumSlots;
    ph.swing = kScheduleSwing[ph.slot];
    ph.duration = std::max(0.0, x[Layout::duration(ph.slot)]);
    const double E = std::exp(omega * ph.duration);
    ph.cop_shift = heading.to_world(x.segment<2>(Layout::cop_shift(ph.slot))) +
                   stabilizing_shift(s, omega, ph.duration, E);
    ph.start = s;
    ph.feet_start = feet;
    // Eqs. (2)-(3) in closed form; the vertical is the model's constant pendulum height.
    const CartTablePhase phase(s, ph.duration, ph.cop_shift, up, p.gravity);
    ph.end = phase.omega() == omega ? phase.end(E) : phase.end();
    s = ph.end;
    if (ph.swing >= 0)
      feet[ph.swing] = foothold_xy(p, static_cast<Foot>(ph.swing), s.com_pos.head<2>(),
                                   feet[ph.swing], x.segment<2>(Layout::footshift(ph.slot)),
                                   heading);
    ph.feet_end = feet;
  }
}

// ---------------------------------------------------------------- geometry

SupportEdges::SupportEdges(const FootArray<Vec2>& feet, const FootArray<bool>& stance) {
  for (int k : kRing)
    if (stance[k]) v[n++] = feet[k];
  if (n < 3) {
    n = 0;
    return;
  }
  double area = 0.0;
  for (int i = 0; i < n; ++i) area += cross2(v[i], v[(i + 1) % n]);
  orient = area >= 0.0 ? 1.0 : -1.0;
  for (int i = 0; i < n; ++i) {
    e[i] = v[(i + 1) % n] - v[i];
    len[i] = e[i].norm();
  }
}

int SupportEdges::margins(const Vec2& q, std::array<double, 4>& out) const {
  for (int i = 0; i < n; ++i)
    out[i] = len[i] > 1e-9 ? orient * cross2(e[i], q - v[i]) / len[i]
                           : -std::numeric_limits<double>::infinity();
  return n;
}

int support_margins(const FootArray<Vec2>& feet, const FootArray<bool>& stance, const Vec2& q,
                    std::array<double, 4>& margins) {
  return SupportEdges(feet, stance).margins(q, margins);
}

Vec3 fit_plane(const FootArray<Vec3>& points) {
  // Least squares z = a x + b y + c about the centroid: a 2×2 system in closed form (no
  // allocation); collinear points (no plane) give the level plane through the centroid.
  Vec3 mean = Vec3::Zero();
  for (const Vec3& pt : points) mean += pt;
  mean /= static_cast<double>(points.size());
  double sxx = 0, sxy = 0, syy = 0, sxz = 0, syz = 0;
  for (const Vec3& pt : points) {
    const Vec3 d = pt - mean;
    sxx += d.x() * d.x();
    sxy += d.x() * d.y();
    syy += d.y() * d.y();
    sxz += d.x() * d.z();
    syz += d.y() * d.z();
  }
  const double det = sxx * syy - sxy * sxy;
  if (!(std::abs(det) > 1e-12 * std::max(1.0, (sxx + syy) * (sxx + syy))))
    return {0.0, 0.0, mean.z()};
  const double a = (syy * sxz - sxy * syz) / det, b = (sxx * syz - sxy * sxz) / det;
  return {a, b, mean.z() - a * mean.x() - b * mean.y()};
}

Vec2 plane_roll_pitch(const Vec3& plane, double yaw) {
  return plane_roll_pitch(plane, Vec2(std::cos(yaw), std::sin(yaw)));
}

Vec2 plane_roll_pitch(const Vec3& plane, const Vec2& heading) {
  // A slope rising ahead pitches the nose up (pitch < 0 for R = Rz·Ry·Rx); rising to the left
  // rolls left-up (roll > 0).
  const Vec2 g = plane.head<2>();
  const Vec2 fwd = heading, left(-heading.y(), heading.x());
  const double pitch = -std::atan(g.dot(fwd));
  const double roll = std::atan(g.dot(left) * std::cos(pitch));
  return {roll, pitch};
}

Vec2 clamp_into_support(const FootArray<Vec3>& feet, const Vec2& q, double margin) {
  FootArray<Vec2> xy;
  for (int i = 0; i < kNumLegs; ++i) xy[i] = feet[i].head<2>();
  const FootArray<bool> all{true, true, true, true};
  const Vec2 centroid = 0.25 * (xy[0] + xy[1] + xy[2] + xy[3]);
  std::array<double, 4> m;
  auto inside = [&](const Vec2& c) {
    const int n = support_margins(xy, all, c, m);
    for (int i = 0; i < n; ++i)
      if (m[i] < margin) return false;
    return true;
  };
  if (inside(q)) return q;
  if (!inside(centroid)) return centroid;
  // Bisection on the segment centroid → q (the shrunk polygon is convex).
  double lo = 0.0, hi = 1.0;
  for (int it = 0; it < 40; ++it) {
    const double mid = 0.5 * (lo + hi);
    (inside(centroid + mid * (q - centroid)) ? lo : hi) = mid;
  }
  return centroid + lo * (q - centroid);
}

// ---------------------------------------------------------------- trajectories

double swing_step_height(const PreviewParams& p, const terrain::TerrainModel& terrain,
                         const Vec3& from, const Vec3& to) {
  // The apex of the SwingTrajectory is max(z_start, z_target) + h·cos(atan(|Δz|/‖Δxy‖)).
  const double base = std::max(from.z(), to.z());
  const double dxy = (to - from).head<2>().norm();
  const double c = std::max(std::cos(std::atan2(std::abs(to.z() - from.z()), std::max(dxy, 1e-9))),
                            0.1);
  // Rest-to-rest quintic profile 10s³ − 15s⁴ + 6s⁵ of the trajectory's x, y and z pieces.
  auto profile = [](double s) { return s * s * s * (10.0 + s * (-15.0 + 6.0 * s)); };
  double apex = base + p.step_height * c;
  // (1) The apex above the highest terrain point between lift-off and touch-down (foot-sphere
  // centres) by the clearance.
  // (2) The foot centre above every obstacle under its path by the clearance (ours, issue 27):
  // the path descends from the apex over the swing's second half, so a foot stepping down past
  // an edge crosses the edge below the apex; the faster the swing, the less a WBC's tracking lag
  // leaves of a clearance kept only at the apex. An obstacle is terrain more than the clearance
  // above the end point of that half of the swing (lift-off for the lift, touch-down for the
  // descent): the ground the foot leaves from or lands on is not one. Each sample bounds the
  // apex from below (z is linear in the apex); the first and last 5 % of each half's profile,
  // where the foot is over its end points, are left to (1).
  const double z0 = from.z(), z1 = to.z();
  // The apex that puts the path's point at time fraction tau above `ground` by the clearance.
  auto bound_at = [&](double tau, double ground) {
    const double need = ground + p.foot_radius + p.clearance;
    if (tau < 0.5) {
      const double sigma = profile(2.0 * tau);  // lift: z = z0 + (apex − z0)·σ
      if (ground + p.foot_radius > z0 + p.clearance && sigma > 0.05)
        apex = std::max(apex, z0 + (need - z0) / sigma);
    } else {
      const double sigma = profile(2.0 * tau - 1.0);  // touch-down: z = apex − (apex − z1)·σ
      if (ground + p.foot_radius > z1 + p.clearance && sigma < 0.95)
        apex = std::max(apex, (need - z1 * sigma) / (1.0 - sigma));
    }
  };
  const int n = p.clearance_samples;
  double prev_ground = -std::numeric_limits<double>::infinity();
  for (int i = 0; i <= n; ++i) {
    const double tau = static_cast<double>(i) / n;
    // (1): the segment's point at this fraction.
    const Vec3 r = from + (to - from) * tau;
    const double ground_r = terrain.height(r.x(), r.y());
    if (std::isfinite(ground_r)) apex = std::max(apex, ground_r + p.foot_radius + p.clearance);
    // (2): the path's point; between two samples the terrain is taken as the higher of the two,
    // at both (z is monotonic on each half, so the lower end of the interval is one of them).
    const Vec3 q = from + (to - from) * profile(tau);
    double ground = terrain.height(q.x(), q.y());
    if (!std::isfinite(ground)) ground = -std::numeric_limits<double>::infinity();
    const double interval = std::max(ground, prev_ground);
    if (i > 0 && std::isfinite(interval)) {
      bound_at(static_cast<double>(i - 1) / n, interval);
      bound_at(tau, interval);
    }
    prev_ground = ground;
  }
  return (apex - base) / c;
}

void append_phase(const PreviewParams& p, const terrain::TerrainModel& terrain,
                  const PhaseRollout& ph, PreviewStart& state, plan::MotionPlan& plan) {
  const double yaw = state.rpy.z();
  const double T = ph.duration;
  state.slot = (ph.slot + 1) % kNumSlots;
  if (T <= 1e-9) {
    if (ph.swing >= 0) {
      // A zero-duration swing moves no foot (the foot is not stepped this cycle).
    }
    return;
  }
  const State s0 = horizontal_state(p, state.com_pos, state.com_vel, state.com_acc, state.cop);
  const Vec3 up = Vec3::UnitZ();
  const CartTablePhase model(s0, T, ph.cop_shift, up, p.gravity);

  // Footholds: xy from the rollout, z from the terrain (+ the foot radius: sphere centres).
  FootArray<Vec3> feet_end = state.feet;
  if (ph.swing >= 0) {
    const Vec2 xy = ph.feet_end[ph.swing];
    feet_end[ph.swing] =
        Vec3(xy.x(), xy.y(),
             ground_or(terrain, xy, state.feet[ph.swing].z() - p.foot_radius) + p.foot_radius);
  }
  // Trunk height from the support plane through the feet (Sec. IV-A1b), attitude aligned with
  // that plane (PreviewParams::trunk_end, which the cost predicts with).
  const State e = model.end();
  const double t_move = ph.swing >= 0 ? T - p.load_transfer : T;
  const PreviewParams::TrunkEnd trunk =
      p.trunk_end(feet_end, e.com_pos.head<2>(), state.rpy, t_move);
  const Vec3 rpy_end = trunk.rpy;
  const double z_end = trunk.com_z;

  // The CoM xy of a (sub)phase: the quintic with the exact cart-table state at both ends.
  auto com_segment = [&](double ta, double tb, double za, double zb) {
    const State a = model.at(ta), b = model.at(tb);
    const double d = tb - ta;
    std::array<plan::Quintic, 3> axes;
    for (int k = 0; k < 2; ++k)
      axes[k] = plan::Quintic(a.com_pos[k], a.com_vel[k], a.com_acc[k], b.com_pos[k], b.com_vel[k],
                              b.com_acc[k], d);
    axes[2] = plan::Quintic(za, 0.0, 0.0, zb, 0.0, 0.0, d);
    return plan::Quintic3::from_axes(axes[0], axes[1], axes[2]);
  };
  auto rpy_segment = [&](double d, const Vec3& a, const Vec3& b) {
    return plan::Quintic3::from_axes(rest_cubic(a.x(), b.x(), d), rest_cubic(a.y(), b.y(), d),
                                     plan::Quintic::constant(yaw, d));
  };

  plan::Phase main;
  main.t_start = state.t;
  main.duration = t_move;
  main.com = com_segment(0.0, t_move, state.com_pos.z(), z_end);
  main.rpy = rpy_segment(t_move, state.rpy, rpy_end);
  main.foot_start = state.feet;
  main.foot_end = feet_end;
  if (ph.swing >= 0) {
    main.stance[ph.swing] = false;
    const Vec3& from = state.feet[ph.swing];
    const Vec3& to = feet_end[ph.swing];
    main.swing[ph.swing] =
        plan::SwingTrajectory(from, to, t_move, swing_step_height(p, terrain, from, to));
  }
  plan.append(std::move(main));
  if (ph.swing >= 0) {
    // Load transfer: four feet down, CoM on its cart-table path, height and attitude held.
    plan::Phase lt;
    lt.duration = T - t_move;
    lt.com = com_segment(t_move, T, z_end, z_end);
    lt.rpy = plan::Quintic3::constant(rpy_end, lt.duration);
    lt.foot_start = lt.foot_end = feet_end;
    plan.append(std::move(lt));
  }

  state.t += T;
  state.com_pos << e.com_pos.x(), e.com_pos.y(), z_end;
  state.com_vel << e.com_vel.x(), e.com_vel.y(), 0.0;
  state.com_acc << e.com_acc.x(), e.com_acc.y(), 0.0;
  state.cop = e.cop.head<2>();
  state.rpy = rpy_end;
  state.feet = feet_end;
}

void append_rest_phase(const PreviewParams& p, const Vec2& target_xy, double duration,
                       PreviewStart& state, plan::MotionPlan& plan) {
  Vec2 xy = clamp_into_support(state.feet, target_xy, p.stability_margin);
  const Vec3 plane = fit_plane(state.feet);
  // The support-plane height, capped by the leg length. Where the cap would put the trunk below
  // both its height at the phase start and the plane at the target, the CoM stops short of the
  // target, where the cap still allows that height (bisection along start → target; ours). The
  // last walking phase's pose was checked for shin clearance, and a trunk lowered at rest swings
  // a hind knee forward: measured on the stairs, a hind foot left on the step below, the CoM moved
  // 3 cm on to the goal, the cap lowered the trunk 2 cm and that shin touched the top riser.
  const double keep = std::min(state.com_pos.z(), p.plane_com_height(plane, xy));
  if (p.max_com_height(xy, state.rpy, state.feet) < keep) {
    const Vec2 from = state.com_pos.head<2>();
    double lo = 0.0, hi = 1.0;
    for (int it = 0; it < 20; ++it) {
      const double mid = 0.5 * (lo + hi);
      (p.max_com_height(from + mid * (xy - from), state.rpy, state.feet) >= keep ? lo : hi) = mid;
    }
    xy = from + lo * (xy - from);
  }
  const double z =
      std::min(p.plane_com_height(plane, xy), p.max_com_height(xy, state.rpy, state.feet));
  const Vec3 end(xy.x(), xy.y(), z);
  plan::Phase ph;
  ph.t_start = state.t;
  ph.duration = duration;
  ph.com = plan::Quintic3(state.com_pos, state.com_vel, state.com_acc, end, Vec3::Zero(),
                          Vec3::Zero(), duration);
  ph.rpy = plan::Quintic3::constant(state.rpy, duration);
  ph.foot_start = ph.foot_end = state.feet;
  plan.append(std::move(ph));
  state.t += duration;
  state.com_pos = end;
  state.com_vel.setZero();
  state.com_acc.setZero();
  state.cop = xy;
}

}  // namespace quadstep::planners::preview
