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
  // CoM waypoint: xy chosen by the caller, z on the terrain under it, roll/pitch of the plane
  // through the feet, yaw held.
  auto waypoint = [&](double t, const Vec2& xy, const FootArray<Vec3>& feet) {
    const Vec2 rp = support_plane_roll_pitch(feet, yaw);
    return Waypoint{t, Vec3(xy.x(), xy.y(), ground(xy) + P.body_height), Vec3(rp[0], rp[1], yaw)};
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

  // CoM waypoints: per step, the entry and exit points of its swing phase inside the shrunk
  // support triangle of its three stance feet. The exit heads for the centroid of the feet
  // after the step; when the next step's triangle overlaps this one (hind then front foot on
  // the same side) it is taken in the overlap, so the CoM flows on and the 4-foot phase between
  // is only a short load transfer. Otherwise (the swing moves to the diagonal partner) the CoM
  // must cross the diagonal band of width 2·margin, which the full CoM shift phase does: the
  // paper's schedule has its 4-leg stance phases exactly there (Sec. IV-A2).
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
  std::vector<Waypoint> wps;
  std::vector<bool> is_swing;     // whether segment k (wps[k] → wps[k+1]) is a swing
  std::vector<int> segment_step;  // the step of a swing segment
  double t = start.t0;
  wps.push_back(Waypoint{t, start.com, start.base_rpy});
  Vec2 prev_exit = start.com.head<2>();
  for (int i = 0; i < ns; ++i) {
    const Step& s = steps[i];
    FootArray<Vec3> feet_after = s.feet_before;
    feet_after[idx(s.foot)] = s.to;
    const Vec2 entry = closest_in_polygon(tri[i], prev_exit);
    const bool flows = i > 0 && (entry - prev_exit).norm() < 1e-9;
    // Exit: inside the overlap with the next triangle when there is one, at the overlap's
    // vertex mean (deep inside, away from both diagonals: the CoM sways through it); else the
    // point nearest the feet's centroid, which lies on the diagonal band to cross next.
    Vec2 exit = closest_in_polygon(tri[i], centroid(feet_after));
    if (i + 1 < ns) {
      const Polygon overlap = intersect_convex(tri[i], tri[i + 1]);
      if (overlap.size() >= 3) {
        Vec2 mean = Vec2::Zero();
        for (const Vec2& q : overlap) mean += q / static_cast<double>(overlap.size());
        exit = mean;
      }
    }
    t += flows ? P.load_transfer_duration : P.com_shift_duration;
    wps.push_back(waypoint(t, entry, s.feet_before));
    is_swing.push_back(false);
    segment_step.push_back(-1);
    t += P.swing_duration;
    wps.push_back(waypoint(t, exit, feet_after));
    is_swing.push_back(true);
    segment_step.push_back(i);
    prev_exit = exit;
  }
  // Finally all four feet down, CoM centred over them.
  t += P.final_shift_duration;
  wps.push_back(waypoint(t, centroid(feet), feet));
  is_swing.push_back(false);
  segment_step.push_back(-1);

  // CoM through the waypoints: a C2 cubic spline per axis, clamped to rest at both ends (the
  // minimum-curvature interpolant, so the CoM sways smoothly through the diagonal crossings
  // instead of stopping at each phase). If a swing segment bows out of its triangle margin,
  // fall back to per-phase quintics that stop where needed (always inside: a straight line
  // between two points of a convex set stays in it).
  const int nw = static_cast<int>(wps.size());
  std::vector<double> times(nw);
  std::array<std::vector<double>, 3> values;
  for (int k = 0; k < nw; ++k) {
    times[k] = wps[k].t;
    for (int a = 0; a < 3; ++a) values[a].push_back(wps[k].com[a]);
  }
  std::array<plan::CubicSpline, 3> spline;
  for (int a = 0; a < 3; ++a) spline[a] = plan::CubicSpline::clamped(times, values[a], 0.0, 0.0);
  std::vector<Quintic3> com_segments(nw - 1);
  for (int k = 0; k + 1 < nw; ++k)
    com_segments[k] =
        Quintic3::from_axes(spline[0].segment_polynomial(k), spline[1].segment_polynomial(k),
                            spline[2].segment_polynomial(k));
  auto stance_triangle = [&](int k) {
    const Step& s = steps[segment_step[k]];
    std::array<Vec2, 3> v;
    int n = 0;
    for (Foot g : kFeet)
      if (g != s.foot) v[n++] = s.feet_before[idx(g)].head<2>();
    return v;
  };
  auto inside_margin = [&](const Quintic3& q, const std::array<Vec2, 3>& v) {
    for (int j = 0; j <= 100; ++j) {
      const Vec2 p = q.pos(q.duration() * j / 100.0).head<2>();
      if (triangle_margin(p, v[0], v[1], v[2]) < P.stability_margin) return false;
    }
    return true;
  };
  bool spline_ok = true;
  for (int k = 0; k + 1 < nw && spline_ok; ++k)
    if (is_swing[k]) spline_ok = inside_margin(com_segments[k], stance_triangle(k));

  if (!spline_ok) {
    // Fallback: quintic Hermite pieces, velocities by central differences, zero where a swing
    // piece would leave its triangle margin.
    std::vector<Vec3> vel(nw, Vec3::Zero());
    for (int k = 1; k + 1 < nw; ++k)
      vel[k] = (wps[k + 1].com - wps[k - 1].com) / (wps[k + 1].t - wps[k - 1].t);
    auto segment = [&](int k) {
      return Quintic3(wps[k].com, vel[k], Vec3::Zero(), wps[k + 1].com, vel[k + 1], Vec3::Zero(),
                      wps[k + 1].t - wps[k].t);
    };
    for (int k = 0; k + 1 < nw; ++k) {
      if (is_swing[k] && !inside_margin(segment(k), stance_triangle(k))) {
        vel[k].setZero();
        vel[k + 1].setZero();
      }
    }
    for (int k = 0; k + 1 < nw; ++k) com_segments[k] = segment(k);
  }

  // Phases.
  MotionPlan out;
  feet = start.feet;
  int si = 0;
  for (int k = 0; k + 1 < nw; ++k) {
    Phase ph;
    ph.t_start = wps[k].t;
    ph.duration = wps[k + 1].t - wps[k].t;
    ph.com = com_segments[k];
    ph.rpy = Quintic3::rest_to_rest(wps[k].rpy, wps[k + 1].rpy, ph.duration);
    ph.foot_start = feet;
    if (is_swing[k]) {
      const Step& s = steps[si++];
      ph.stance[idx(s.foot)] = false;
      ph.swing[idx(s.foot)] = plan::SwingTrajectory(s.from, s.to, ph.duration, P.step_height);
      feet[idx(s.foot)] = s.to;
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
