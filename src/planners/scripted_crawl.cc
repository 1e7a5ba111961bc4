#include "quadstep/planners/scripted_crawl.h"

#include <algorithm>
#include <cmath>
#include <stdexcept>
#include <string>
#include <vector>

namespace quadstep::planners {
namespace {

using plan::MotionPlan;
using plan::Phase;
using plan::Quintic3;

// Internal slack: CoM targets sit this much deeper than the margin, so the interpolating
// quintics (which may bow slightly) still keep the configured margin.
constexpr double kMarginSlack = 0.005;
// A foot closer than this to its target is not stepped.
constexpr double kStepTolerance = 0.005;
constexpr double kGravity = 9.81;

double cross2(const Vec2& a, const Vec2& b) { return a.x() * b.y() - a.y() * b.x(); }

Vec2 closest_on_segment(const Vec2& p, const Vec2& a, const Vec2& b) {
  const Vec2 d = b - a;
  const double s = std::clamp((p - a).dot(d) / d.squaredNorm(), 0.0, 1.0);
  return a + s * d;
}

// Convex polygons (counter-clockwise vertex lists) for the CoM regions.
using Polygon = std::vector<Vec2>;

Polygon shrunk_triangle(Vec2 a, Vec2 b, Vec2 c, double margin) {
  // The triangle shrunk by `margin` on every edge is homothetic to it about the incenter,
  // scaled by (r − margin)/r.
  if (cross2(b - a, c - a) < 0) std::swap(b, c);
  const double la = (b - c).norm(), lb = (c - a).norm(), lc = (a - b).norm();
  const double perimeter = la + lb + lc;
  const double area = 0.5 * cross2(b - a, c - a);
  const double r = perimeter > 0 ? 2.0 * area / perimeter : 0.0;
  if (!(r > margin)) throw std::runtime_error("support triangle too small for the margin");
  const Vec2 incenter = (la * a + lb * b + lc * c) / perimeter;
  const double s = (r - margin) / r;
  return {incenter + s * (a - incenter), incenter + s * (b - incenter),
          incenter + s * (c - incenter)};
}

// Sutherland–Hodgman: `poly` clipped by every edge half-plane of the convex `clip`.
Polygon intersect_convex(const Polygon& poly, const Polygon& clip) {
  Polygon out = poly;
  for (size_t e = 0; e < clip.size() && !out.empty(); ++e) {
    const Vec2 p0 = clip[e], d = clip[(e + 1) % clip.size()] - p0;
    auto inside = [&](const Vec2& q) { return cross2(d, q - p0) >= 0; };
    Polygon in = std::move(out);
    out.clear();
    for (size_t i = 0; i < in.size(); ++i) {
      const Vec2 &cur = in[i], &nxt = in[(i + 1) % in.size()];
      if (inside(cur)) out.push_back(cur);
      if (inside(cur) != inside(nxt)) {
        const double s = cross2(d, cur - p0) / cross2(d, cur - nxt);
        out.push_back(cur + s * (nxt - cur));
      }
    }
  }
  return out;
}

Vec2 closest_in_polygon(const Polygon& poly, const Vec2& p) {
  bool inside = true;
  for (size_t e = 0; e < poly.size(); ++e)
    if (cross2(poly[(e + 1) % poly.size()] - poly[e], p - poly[e]) < 0) inside = false;
  if (inside) return p;
  Vec2 best = poly[0];
  for (size_t e = 0; e < poly.size(); ++e) {
    const Vec2 q = closest_on_segment(p, poly[e], poly[(e + 1) % poly.size()]);
    if ((q - p).squaredNorm() < (best - p).squaredNorm()) best = q;
  }
  return best;
}

Foot foot_from_name(const std::string& name) {
  for (Foot f : kFeet)
    if (foot_name(f) == name) return f;
  throw std::invalid_argument("unknown foot '" + name + "'");
}

// One CoM/attitude waypoint at a phase boundary.
struct Waypoint {
  double t;
  Vec3 com;
  Vec3 rpy;
};

}  // namespace

// ---------------------------------------------------------------- geometry

double triangle_margin(const Vec2& p, const Vec2& a, const Vec2& b, const Vec2& c) {
  // Orientation-independent: distance to each edge line, signed towards the opposite vertex.
  const std::array<Vec2, 3> v{a, b, c};
  double m = std::numeric_limits<double>::infinity();
  for (int i = 0; i < 3; ++i) {
    const Vec2& p0 = v[i];
    const Vec2& p1 = v[(i + 1) % 3];
    const Vec2& opp = v[(i + 2) % 3];
    const Vec2 e = p1 - p0;
    const double len = e.norm();
    if (len < 1e-12) return -std::numeric_limits<double>::infinity();
    const double side = cross2(e, opp - p0) >= 0 ? 1.0 : -1.0;
    m = std::min(m, side * cross2(e, p - p0) / len);
  }
  return m;
}

Vec2 project_into_triangle(const Vec2& p, const Vec2& a, const Vec2& b, const Vec2& c,
                           double margin) {
  return closest_in_polygon(shrunk_triangle(a, b, c, margin), p);
}

Vec2 support_plane_roll_pitch(const FootArray<Vec3>& points, double yaw) {
  // Least-squares plane z = g·(x, y) + c through the points.
  Eigen::Matrix<double, 4, 3> A;
  Vec4 z;
  for (int i = 0; i < 4; ++i) {
    A.row(i) << points[i].x(), points[i].y(), 1.0;
    z[i] = points[i].z();
  }
  const Vec3 sol = A.colPivHouseholderQr().solve(z);
  const Vec2 g = sol.head<2>();
  // Slopes along and across the heading; a rising slope ahead pitches the nose up (pitch < 0
  // for R = Rz·Ry·Rx), a rising slope to the left rolls it left-up (roll > 0).
  const Vec2 fwd(std::cos(yaw), std::sin(yaw)), left(-std::sin(yaw), std::cos(yaw));
  const double pitch = -std::atan(g.dot(fwd));
  const double roll = std::atan(g.dot(left) * std::cos(pitch));
  return {roll, pitch};
}

// ---------------------------------------------------------------- params

CrawlParams CrawlParams::from_config(const Config& cfg) {
  CrawlParams p;
  p.step_length = cfg.get_positive("crawl.step_length");
  p.swing_duration = cfg.get_positive("crawl.swing_duration");
  p.com_shift_duration = cfg.get_positive("crawl.com_shift_duration");
  p.load_transfer_duration = cfg.get_positive("crawl.load_transfer_duration");
  p.final_shift_duration = cfg.get_positive("crawl.final_shift_duration");
  p.step_height = cfg.get_positive("crawl.step_height");
  p.stability_margin = cfg.get_positive("crawl.stability_margin");
  p.body_height = cfg.get_positive("crawl.body_height");
  p.foot_radius = cfg.get_positive("crawl.foot_radius");
  // Gait order: four distinct foot names.
  const YAML::Node order = cfg.node("crawl.gait_order");
  if (!order.IsSequence() || order.size() != 4)
    throw_input_error(cfg.file_of("crawl.gait_order"), order.Mark().line + 1, "crawl.gait_order",
                      "must list the four feet");
  FootArray<bool> seen{};
  for (int i = 0; i < 4; ++i) {
    try {
      p.gait_order[i] = foot_from_name(order[i].as<std::string>());
    } catch (const std::exception&) {
      throw_input_error(cfg.file_of("crawl.gait_order"), order.Mark().line + 1, "crawl.gait_order",
                        "entries must be lf, rf, lh or rh");
    }
    if (seen[idx(p.gait_order[i])])
      throw_input_error(cfg.file_of("crawl.gait_order"), order.Mark().line + 1, "crawl.gait_order",
                        "each foot must appear once");
    seen[idx(p.gait_order[i])] = true;
  }
  for (Foot f : kFeet) {
    const std::string key = "crawl.nominal_stance." + std::string(foot_name(f));
    const auto xy = cfg.get_list(key, 2);
    p.nominal_stance[idx(f)] = Vec2(xy[0], xy[1]);
  }
  return p;
}

// ---------------------------------------------------------------- planner

ScriptedCrawl::ScriptedCrawl(const CrawlParams& params) : params_(params) {
  const auto& p = params_;
  if (!(p.step_length > 0 && p.swing_duration > 0 && p.com_shift_duration > 0 &&
        p.load_transfer_duration > 0 && p.final_shift_duration > 0 && p.step_height >= 0 &&
        p.stability_margin >= 0 && p.body_height > 0 && p.foot_radius >= 0))
    throw std::invalid_argument("ScriptedCrawl: lengths and durations must be positive");
  FootArray<bool> seen{};
  for (Foot f : p.gait_order) seen[idx(f)] = true;
  if (std::count(seen.begin(), seen.end(), true) != 4)
    throw std::invalid_argument("ScriptedCrawl: the gait order must list each foot once");
}

plan::MotionPlan ScriptedCrawl::plan(const CrawlStart& start, double goal_x,
                                     const terrain::TerrainModel& terrain) const {
  const auto& P = params_;
  const double x0 = start.com.x(), y0 = start.com.y(), yaw = start.base_rpy.z();
  if (goal_x < x0 - 1e-9) throw std::invalid_argument("ScriptedCrawl: goal is behind the start");
  const double L = P.step_length;
  const Eigen::Rotation2Dd heading(yaw);

  auto ground = [&](const Vec2& xy) {
    const double h = terrain.height(xy.x(), xy.y());
    if (!std::isfinite(h))
      throw std::runtime_error("ScriptedCrawl: no terrain height at (" + std::to_string(xy.x()) +
                               ", " + std::to_string(xy.y()) + ")");
    return h;
  };
  auto centroid = [](const FootArray<Vec3>& f) -> Vec2 {
    return 0.25 * (f[0] + f[1] + f[2] + f[3]).head<2>();
  };
  auto final_foothold = [&](Foot f) -> Vec2 {
    return Vec2(goal_x, y0) + heading * P.nominal_stance[idx(f)];
  };

  // Step sequence. The body reference b_i advances L/4 per step (one foot per quarter cycle);
  // a foot lands 3L/8 ahead of its nominal position around b_i, so in steady state it lifts
  // off 3L/8 behind it (centred on its stance) and the centroid of the feet tracks b_i. The
  // first steps come out shorter (3L/8, 5L/8, 7L/8) and every step is capped at L.
  struct Step {
    Foot foot;
    Vec3 from, to;
    FootArray<Vec3> feet_before;
  };
  std::vector<Step> steps;
  FootArray<Vec3> feet = start.feet;
  auto all_at_goal = [&] {
    for (Foot f : kFeet)
      if ((feet[idx(f)].head<2>() - final_foothold(f)).norm() > kStepTolerance) return false;
    return true;
  };
  for (int i = 0; !all_at_goal(); ++i) {
    if (i > 100000) throw std::runtime_error("ScriptedCrawl: step sequence does not converge");
    const Foot f = P.gait_order[i % 4];
    const double b = std::clamp(x0 + i * L / 4, x0, goal_x);
    const Vec2 ideal =
        Vec2(std::min(b + 3 * L / 8, goal_x), y0) + heading * P.nominal_stance[idx(f)];
    Vec2 delta = ideal - feet[idx(f)].head<2>();
    if (delta.norm() < kStepTolerance) continue;
    // Never longer than the configured step.
    if (delta.norm() > L) delta *= L / delta.norm();
    const Vec2 xy = feet[idx(f)].head<2>() + delta;
    const Vec3 target(xy.x(), xy.y(), ground(xy) + P.foot_radius);
    steps.push_back({f, feet[idx(f)], target, feet});
    feet[idx(f)] = target;
  }

  // Timeline and ZMP. Every step is a 4-foot phase, then the swing. The 4-foot phase is a full
  // CoM shift where the next support triangle lies across the diagonal from the last one, and a
  // short load transfer where the two triangles overlap (hind then front foot on one side): the
  // paper's schedule puts its two 4-leg stance phases exactly at the crossings (Sec. IV-A2).
  //
  // The CoM is not interpolated between static waypoints: a rest-to-rest shift across the
  // diagonal band at crawl speed needs several m/s², whose cart-table ZMP lies far outside the
  // support polygon, and the robot tips over its diagonal. Instead the ZMP (CoP) is planned —
  // held at a point inside each 3-foot support triangle (shrunk by the stability margin) during
  // the swing, moved linearly during the 4-foot phases — and the CoM is the bounded solution of
  // the cart-table model (2)-(3) for that ZMP: c̈ = ω² (c − u), ω² = g / h. It is found through
  // the divergent component ξ = c + ċ/ω, integrated backwards from rest at the end, so the
  // sway is as smooth as the dynamics allow and the ZMP is exactly where it was planned.
  const double m = P.stability_margin + kMarginSlack;
  const int ns = static_cast<int>(steps.size());
  std::vector<Polygon> tri(ns);
  for (int i = 0; i < ns; ++i) {
    std::array<Vec2, 3> v;
    int n = 0;
    for (Foot g : kFeet)
      if (g != steps[i].foot) v[n++] = steps[i].feet_before[idx(g)].head<2>();
    tri[i] = shrunk_triangle(v[0], v[1], v[2], m);
  }
  struct PhaseSpec {
    double duration;
    int step;              // the swinging step, -1 for a 4-foot phase
    Vec2 zmp0, zmp1;       // linear ZMP over the phase
    FootArray<Vec3> feet;  // feet at the end (for the attitude)
  };
  std::vector<PhaseSpec> phases;
  // Swing ZMP: in the overlap with the next triangle when there is one (the CoM sways on to the
  // next swing without crossing), else the point of the triangle nearest the feet's centroid
  // (the least sway that keeps the margin).
  std::vector<Vec2> zmp(ns);
  for (int i = 0; i < ns; ++i) {
    FootArray<Vec3> after = steps[i].feet_before;
    after[idx(steps[i].foot)] = steps[i].to;
    zmp[i] = closest_in_polygon(tri[i], centroid(steps[i].feet_before));
    if (i + 1 < ns) {
      const Polygon overlap = intersect_convex(tri[i], tri[i + 1]);
      if (overlap.size() >= 3) zmp[i] = closest_in_polygon(overlap, centroid(after));
    }
  }
  const Vec2 start_xy = start.com.head<2>();
  for (int i = 0; i < ns; ++i) {
    const bool flows = i > 0 && intersect_convex(tri[i - 1], tri[i]).size() >= 3;
    const double d =
        i == 0 ? P.final_shift_duration : (flows ? P.load_transfer_duration : P.com_shift_duration);
    phases.push_back({d, -1, i == 0 ? start_xy : zmp[i - 1], zmp[i], steps[i].feet_before});
    FootArray<Vec3> after = steps[i].feet_before;
    after[idx(steps[i].foot)] = steps[i].to;
    phases.push_back({P.swing_duration, i, zmp[i], zmp[i], after});
  }
  // Finally all four feet down: the ZMP moves to their centroid and stays while the CoM comes
  // to rest over it (a settle phase of a few cart-table time constants).
  const Vec2 end_xy = centroid(feet);
  const Vec2 last_zmp = ns > 0 ? zmp[ns - 1] : start_xy;
  const double omega = std::sqrt(kGravity / P.body_height);
  phases.push_back({P.final_shift_duration, -1, last_zmp, end_xy, feet});
  phases.push_back({5.0 / omega, -1, end_xy, end_xy, feet});

  // Backward pass: ξ at every phase start, from ξ = u at the end. Within a phase with
  // u(t) = u0 + s t: ξ(0) = u0 + s/ω + (ξ(T) − u1 − s/ω) e^{−ωT}.
  const int np = static_cast<int>(phases.size());
  std::vector<Vec2> xi(np + 1);
  xi[np] = phases[np - 1].zmp1;
  auto backward = [&](int k) {
    const PhaseSpec& ph = phases[k];
    const Vec2 slope = (ph.zmp1 - ph.zmp0) / ph.duration;
    xi[k] = ph.zmp0 + slope / omega +
            (xi[k + 1] - ph.zmp1 - slope / omega) * std::exp(-omega * ph.duration);
  };
  for (int k = np - 1; k >= 1; --k) backward(k);
  // The first phase's initial ZMP is free: it is chosen so that ξ(t0) = c0 (the robot starts
  // at rest, ċ0 = 0), i.e. the ZMP first steps back to launch the CoM. ξ(0) is affine in u_a.
  {
    PhaseSpec& ph = phases[0];
    const double wT = omega * ph.duration, e = std::exp(-wT);
    const double coef = 1.0 - (1.0 - e) / wT;
    const Vec2 rest = ph.zmp1 / wT + (xi[1] - ph.zmp1 - ph.zmp1 / wT) * e;
    ph.zmp0 = (start_xy - rest) / coef;
    backward(0);
  }
  // Forward pass: with a = ξ(0) − u0 − s/ω, the CoM over a phase is
  // c(t) = u0 + s t + (a/2) e^{ωt} + K e^{−ωt}, K = c(0) − u0 − a/2, and c̈ = ω² (c − u).
  struct CoMState {
    Vec2 p, v, a;
  };
  std::vector<CoMState> knots(np + 1);
  Vec2 c = start_xy;
  for (int k = 0; k < np; ++k) {
    const PhaseSpec& ph = phases[k];
    const Vec2 s = (ph.zmp1 - ph.zmp0) / ph.duration;
    const Vec2 a = xi[k] - ph.zmp0 - s / omega;
    const Vec2 K = c - ph.zmp0 - a / 2;
    auto eval = [&](double t) {
      const double ep = std::exp(omega * t), em = std::exp(-omega * t);
      return CoMState{ph.zmp0 + s * t + a / 2 * ep + K * em,
                      s + a * (omega / 2) * ep - K * omega * em,
                      omega * omega * (a / 2 * ep + K * em)};
    };
    if (k == 0) knots[0] = eval(0.0);
    knots[k + 1] = eval(ph.duration);
    c = knots[k + 1].p;
  }
  // After the settle phase the remaining motion is e^{-5} of the last sway (sub-millimetre):
  // end exactly at rest over the ZMP.
  knots[np] = CoMState{end_xy, Vec2::Zero(), Vec2::Zero()};

  // CoM z on the terrain under the CoM, attitude from the plane through the feet.
  std::vector<double> times(np + 1), z(np + 1);
  std::vector<Vec3> rpy(np + 1);
  times[0] = start.t0;
  z[0] = start.com.z();
  rpy[0] = start.base_rpy;
  for (int k = 0; k < np; ++k) {
    times[k + 1] = times[k] + phases[k].duration;
    z[k + 1] = ground(knots[k + 1].p) + P.body_height;
    const Vec2 rp = support_plane_roll_pitch(phases[k].feet, yaw);
    rpy[k + 1] = Vec3(rp[0], rp[1], yaw);
  }
  // A phase's CoM is the quintic with the exact cart-table state at both ends (its error inside
  // the phase is far below a millimetre for ωT ≤ 2); z gets central-difference knot velocities.
  std::vector<Quintic3> com_segments(np);
  for (int k = 0; k < np; ++k) {
    const double T = phases[k].duration;
    auto zvel = [&](int i) {
      if (i == 0 || i == np) return 0.0;
      return (z[i + 1] - z[i - 1]) / (times[i + 1] - times[i - 1]);
    };
    std::array<plan::Quintic, 3> axes;
    for (int a = 0; a < 2; ++a)
      axes[a] = plan::Quintic(knots[k].p[a], knots[k].v[a], knots[k].a[a], knots[k + 1].p[a],
                              knots[k + 1].v[a], knots[k + 1].a[a], T);
    axes[2] = plan::Quintic(z[k], zvel(k), 0.0, z[k + 1], zvel(k + 1), 0.0, T);
    com_segments[k] = Quintic3::from_axes(axes[0], axes[1], axes[2]);
  }

  // Phases.
  MotionPlan out;
  feet = start.feet;
  for (int k = 0; k < np; ++k) {
    Phase ph;
    ph.t_start = times[k];
    ph.duration = phases[k].duration;
    ph.com = com_segments[k];
    ph.rpy = Quintic3::rest_to_rest(rpy[k], rpy[k + 1], ph.duration);
    ph.foot_start = feet;
    if (phases[k].step >= 0) {
      const Step& st = steps[phases[k].step];
      ph.stance[idx(st.foot)] = false;
      ph.swing[idx(st.foot)] = plan::SwingTrajectory(st.from, st.to, ph.duration, P.step_height);
      feet[idx(st.foot)] = st.to;
    }
    ph.foot_end = feet;
    out.append(std::move(ph));
  }
  return out;
}

plan::MotionPlan ScriptedCrawl::standing_plan(const CrawlStart& start, double duration) const {
  Phase ph;
  ph.t_start = start.t0;
  ph.duration = std::max(duration, 0.0);
  ph.com = Quintic3::constant(start.com, ph.duration);
  ph.rpy = Quintic3::constant(start.base_rpy, ph.duration);
  ph.foot_start = ph.foot_end = start.feet;
  MotionPlan out;
  out.append(std::move(ph));
  return out;
}

plan::MotionPlan ScriptedCrawl::sinusoid_plan(const CrawlStart& start, double amplitude,
                                              double frequency, double duration,
                                              const Vec3& axis) const {
  if (!(frequency > 0) || !(duration > 0) || axis.norm() < 1e-12)
    throw std::invalid_argument("sinusoid_plan: needs frequency, duration > 0 and an axis");
  const Vec3 u = axis.normalized();
  const double w = 2.0 * M_PI * frequency;
  // Exact state of the sinusoid at local time s.
  auto state = [&](double s, Vec3& p, Vec3& v, Vec3& a) {
    p = start.com + amplitude * std::sin(w * s) * u;
    v = amplitude * w * std::cos(w * s) * u;
    a = -amplitude * w * w * std::sin(w * s) * u;
  };
  // Quintic Hermite pieces matching position, velocity and acceleration at the knots: the
  // interpolation error at 40 knots per period is below 1e-7 of the amplitude.
  const double piece = 1.0 / (40.0 * frequency);
  MotionPlan out;
  for (double s0 = 0.0; s0 < duration - 1e-12; s0 += piece) {
    const double s1 = std::min(s0 + piece, duration);
    Vec3 p0, v0, a0, p1, v1, a1;
    state(s0, p0, v0, a0);
    state(s1, p1, v1, a1);
    Phase ph;
    ph.t_start = start.t0 + s0;
    ph.duration = s1 - s0;
    ph.com = Quintic3(p0, v0, a0, p1, v1, a1, ph.duration);
    ph.rpy = Quintic3::constant(start.base_rpy, ph.duration);
    ph.foot_start = ph.foot_end = start.feet;
    out.append(std::move(ph));
  }
  return out;
}

}  // namespace quadstep::planners
