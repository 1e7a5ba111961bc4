#include "quadstep/planners/decoupled/footholds.h"

#include <algorithm>
#include <cmath>
#include <cstdio>
#include <limits>

#include "planners/decoupled/samples.h"
#include "quadstep/plan/trajectory.h"
#include "quadstep/planners/common/foothold_checks.h"

namespace quadstep::planners::decoupled {
namespace {

Pose lerp(const Pose& a, const Pose& b, double s) {
  return {a.x + s * (b.x - a.x), a.y + s * (b.y - a.y),
          a.yaw + s * std::remainder(b.yaw - a.yaw, 2.0 * M_PI)};
}

}  // namespace

FootholdPlanner::FootholdPlanner(const FootholdParams& params, const LatticeParams& lattice,
                                 const terrain::TerrainModel& terrain, TerrainRaster& raster,
                                 double foot_radius)
    : p_(params), lat_(lattice), terrain_(terrain), raster_(raster), foot_radius_(foot_radius) {
  const auto xs = centred_samples(p_.region_x[0], p_.region_x[1], p_.resolution);
  const auto ys = centred_samples(p_.region_y[0], p_.region_y[1], p_.resolution);
  const auto wx = centred_samples(lat_.window_x[0], lat_.window_x[1], p_.resolution);
  const auto wy = centred_samples(lat_.window_y[0], lat_.window_y[1], p_.resolution);
  for (Foot l : kFeet) {
    const double side = is_left(l) ? 1.0 : -1.0;
    for (double x : xs)
      for (double y : ys) region_[idx(l)].emplace_back(x, side * y);
    for (double x : wx)
      for (double y : wy) window_[idx(l)].emplace_back(x, side * y);
  }
  half_diagonal_ =
      0.5 * std::hypot(p_.region_x[1] - p_.region_x[0], p_.region_y[1] - p_.region_y[0]);
}

Vec2 FootholdPlanner::stance_spot(const Pose& pose, Foot l) const {
  const double x = (is_front(l) ? 1.0 : -1.0) * lat_.nominal_stance.x();
  const double y = (is_left(l) ? 1.0 : -1.0) * lat_.nominal_stance.y();
  const double c = std::cos(pose.yaw), s = std::sin(pose.yaw);
  return {pose.x + c * x - s * y, pose.y + s * x + c * y};
}

double FootholdPlanner::inradius(const Vec2& a, const Vec2& b, const Vec2& c) {
  const double la = (b - c).norm(), lb = (c - a).norm(), lc = (a - b).norm();
  const Vec2 u = b - a, v = c - a;
  const double area = 0.5 * std::abs(u.x() * v.y() - u.y() * v.x());
  const double s = la + lb + lc;
  return s > 1e-12 ? 2.0 * area / s : 0.0;
}

bool FootholdPlanner::within_reach(Foot l, const Vec2& xy, const Pose& pose) const {
  const Vec2 d = xy - stance_spot(pose, l);
  const double c = std::cos(pose.yaw), s = std::sin(pose.yaw);
  const double dx = c * d.x() + s * d.y(), dy = -s * d.x() + c * d.y();
  return std::abs(dx) <= p_.reach.x() + 1e-9 && std::abs(dy) <= p_.reach.y() + 1e-9;
}

bool FootholdPlanner::stance_shin_clear(Foot l, const Vec3& foot, const Pose& body,
                                        const FootArray<Vec3>& feet, double ground) {
  FootArray<Vec3> stance = feet;
  stance[idx(l)] = foot;
  const double c = std::cos(body.yaw), s = std::sin(body.yaw);
  const Vec2 com(body.x + c * com_offset_.x() - s * com_offset_.y(),
                 body.y + s * com_offset_.x() + c * com_offset_.y());
  const Vec2 heading(c, s);
  // The trunk on the support plane through the feet (rest-to-rest over a second: the plane's
  // attitude within the angular-acceleration limit).
  const preview::PreviewParams::TrunkEnd trunk =
      trunk_->trunk_end(stance, com, Vec3(0.0, 0.0, body.yaw), 1.0, heading);
  const Vec3 hip = Vec3(com.x(), com.y(), trunk.com_z) + trunk.R * trunk_->hip_from_com[idx(l)];
  const Vec3 knee = trunk_->knee(idx(l), hip, foot, heading);
  const Vec3 shin = knee - foot;
  const double ground0 = std::isnan(ground) ? foot.z() - foot_radius_ : ground;
  // Over a raised surface the gap is measured across the shin (clearance / cos θ vertically), as
  // in the coupled planner's shin keep-out.
  const double cos_t = std::max(shin.head<2>().norm() / std::max(shin.norm(), 1e-9), 0.3);
  for (int k = 1; k <= p_.shin_samples; ++k) {
    const Vec3 q = foot + (static_cast<double>(k) / p_.shin_samples) * shin;
    const TerrainRaster::Sample t = raster_.at(q.x(), q.y());
    if (!t.known) continue;
    const double gap =
        t.height > ground0 + foot_radius_ ? p_.shin_clearance / cos_t : p_.shin_clearance;
    if (q.z() < t.height + gap) return false;
  }
  return true;
}

FootholdPlanner::Candidate FootholdPlanner::evaluate(Foot l, const Vec2& xy, const Vec2& target,
                                                     const Pose& touch, const Pose& lift,
                                                     const FootArray<Vec3>& feet, Foot n,
                                                     const Pose* swing_from) {
  Candidate c;
  c.xy = xy;
  // Terrain: the exact cost of the foothold itself strictly below the threshold, and its four
  // neighbours one margin away too (the foothold error of the execution).
  if (!terrain_.known(xy.x(), xy.y())) {
    c.reject = Reject::kTerrain;
    return c;
  }
  c.cost = terrain_.cost(xy.x(), xy.y());
  if (!(c.cost < p_.terrain_threshold)) {
    c.reject = Reject::kTerrain;
    return c;
  }
  if (p_.margin > 0.0)
    for (const Vec2& o :
         {Vec2(p_.margin, 0), Vec2(-p_.margin, 0), Vec2(0, p_.margin), Vec2(0, -p_.margin)}) {
      const TerrainRaster::Sample t = raster_.at(xy.x() + o.x(), xy.y() + o.y());
      if (!t.known || !(t.cost < p_.terrain_threshold)) {
        c.reject = Reject::kTerrain;
        return c;
      }
    }
  // HyQ's shin at touch-down (hind knees forward, front knees backward).
  if (!touchdown_shin_clear(terrain_, p_.shin, idx(l), xy, std::cos(touch.yaw),
                            std::sin(touch.yaw))) {
    c.reject = Reject::kShin;
    return c;
  }
  // Kinematic reach from the body's pose at touch-down to its pose at the next lift-off.
  if (!within_reach(l, xy, touch) || !within_reach(l, xy, lift)) {
    c.reject = Reject::kReach;
    return c;
  }
  // The shin over the stance: at touch-down and at the next lift-off.
  if (trunk_) {
    const Vec3 foot(xy.x(), xy.y(), terrain_.height(xy.x(), xy.y()) + foot_radius_);
    // At the next lift-off the other legs will have stepped on: their feet at that pose's
    // stance spots (on the terrain there), which tilt the support plane and so the trunk (a
    // front foot stepping down pitches the trunk down onto the other front shin: pallet).
    FootArray<Vec3> later = feet;
    for (Foot m : kFeet) {
      if (m == l) continue;
      const Vec2 spot = stance_spot(lift, m);
      const TerrainRaster::Sample t = raster_.at(spot.x(), spot.y());
      if (t.known) later[idx(m)] = Vec3(spot.x(), spot.y(), t.height + foot_radius_);
    }
    // Between the two the trunk is anywhere on the way and the plane tilts when the other legs
    // step, so the later feet are checked with the body at touch-down, half way and at lift-off.
    if (!stance_shin_clear(l, foot, touch, feet) || !stance_shin_clear(l, foot, touch, later) ||
        !stance_shin_clear(l, foot, lerp(touch, lift, 0.5), later) ||
        !stance_shin_clear(l, foot, lift, later)) {
      c.reject = Reject::kStanceShin;
      return c;
    }
    // And late in the swing, the foot coming down onto it (over an edge it steps down from or
    // up to), on plan::SwingTrajectory's path with the trunk between its lift-off and
    // touch-down poses; and on it with the trunk still at the lift-off pose (the CoM QP may keep
    // the CoM back in the support triangle until the touch-down: measured on the pallet, the
    // CoM 6 cm behind the touch-down pose's, a front shin on the edge behind the foot).
    if (swing_from) {
      if (!stance_shin_clear(l, foot, *swing_from, feet)) {
        c.reject = Reject::kStanceShin;
        return c;
      }
      const Vec3 from = feet[idx(l)];
      const plan::SwingTrajectory path(from, foot, 1.0,
                                       preview::swing_step_height(*trunk_, terrain_, from, foot));
      for (double tau : p_.swing_shin_fractions) {
        if (!stance_shin_clear(l, path.pos(tau), lerp(*swing_from, touch, tau), feet,
                               foot.z() - foot_radius_)) {
          c.reject = Reject::kStanceShin;
          return c;
        }
      }
    }
  }
  // The support triangle of the next swing: the three feet left when leg n lifts.
  std::array<Vec2, 3> tri;
  int k = 0;
  for (Foot f : kFeet)
    if (f != n) tri[k++] = f == l ? xy : Vec2(feet[idx(f)].head<2>());
  const double r = inradius(tri[0], tri[1], tri[2]);
  if (r < p_.unstable_inradius) {
    c.reject = Reject::kTriangle;
    return c;
  }
  const double triangle =
      std::clamp((p_.stable_inradius - r) / (p_.stable_inradius - p_.unstable_inradius), 0.0, 1.0);
  // Leg collision: the highest terrain in the leg workspace around the foothold above it.
  const double z0 = terrain_.height(xy.x(), xy.y());
  double hmax = -std::numeric_limits<double>::infinity();
  const double res = lat_.leg_workspace_resolution;
  for (double x = -p_.leg_workspace.x(); x <= p_.leg_workspace.x() + 1e-9; x += res)
    for (double y = -p_.leg_workspace.y(); y <= p_.leg_workspace.y() + 1e-9; y += res) {
      const TerrainRaster::Sample t = raster_.at(xy.x() + x, xy.y() + y);
      if (t.known) hmax = std::max(hmax, t.height);
    }
  const double collision = std::isfinite(hmax)
                               ? std::clamp((hmax - z0 - p_.leg_collision_clearance) /
                                                (p_.leg_collision_max - p_.leg_collision_clearance),
                                            0.0, 1.0)
                               : 0.0;
  // Terrain term: the mean cost of the cell and its eight neighbours terrain_spread away (an
  // unknown one at 1), so that of a cheap region's cells the one deepest inside it wins and a
  // touch-down off by the foothold error, or a sensed map off by a cell, stays on cheap ground.
  double terrain = c.cost;
  if (p_.terrain_spread > 0.0) {
    const double s = p_.terrain_spread;
    double sum = 0.0;
    for (int i = -1; i <= 1; ++i)
      for (int j = -1; j <= 1; ++j) {
        const TerrainRaster::Sample t = raster_.at(xy.x() + i * s, xy.y() + j * s);
        sum += t.known ? t.cost : 1.0;
      }
    terrain = sum / 9.0;
  }
  const double posture = (xy - target).norm() / half_diagonal_;
  c.score = p_.weight_terrain * terrain + p_.weight_triangle * triangle +
            p_.weight_leg_collision * collision + p_.weight_posture * posture;
  return c;
}

FootholdResult FootholdPlanner::plan(const std::vector<Pose>& path, const FootArray<Vec3>& feet,
                                     int first) {
  FootholdResult r;
  r.feet = feet;
  int k = ((first % 4) + 4) % 4;
  const int n_path = static_cast<int>(path.size());
  for (int i = 1; i < n_path; ++i) {
    const Pose& at = path[i];
    const Pose* next = i + 1 < n_path ? &path[i + 1] : nullptr;
    for (int v = 0; v < 4; ++v, k = (k + 1) % 4) {
      const Foot l = p_.order[k];
      const Foot n = p_.order[(k + 1) % 4];
      const Vec2 target = stance_spot(at, l);
      const Vec2 cur = r.feet[idx(l)].head<2>();
      // The body at this touch-down (the cycle's v-th step towards pose i) and at the leg's next
      // lift-off (the same step of the next cycle; the final pose after the last).
      const Pose touch = lerp(path[i - 1], at, (v + 1) / 4.0);
      const Pose lift = next ? lerp(at, *next, v / 4.0) : at;
      const Pose swing_from = lerp(path[i - 1], at, v / 4.0);
      const bool can_stay = within_reach(l, cur, touch) && within_reach(l, cur, lift) &&
                            terrain_.cost(cur.x(), cur.y()) < p_.terrain_threshold &&
                            (!trunk_ || (stance_shin_clear(l, r.feet[idx(l)], touch, r.feet) &&
                                         stance_shin_clear(l, r.feet[idx(l)], lift, r.feet)));
      // A leg near its stance spot does not step (authors' remove_footholds).
      if ((cur - target).norm() < p_.min_step && can_stay) continue;
      Candidate best;
      best.score = std::numeric_limits<double>::infinity();
      bool found = false;
      int rejected[6] = {0, 0, 0, 0, 0, 0};
      int searched = 0;
      // The region around the stance spot of this pose; if it holds no valid cell, the regions
      // of the next and the previous pose (a step one action longer or shorter), then the body
      // lattice's whole search window of this pose (whose k cheapest cells its edge cost
      // counted); the posture is always scored against this pose's spot.
      struct Area {
        const Pose* pose;
        const std::vector<Vec2>* cells;
      };
      const Area areas[4] = {{&at, &region_[idx(l)]},
                             {next, &region_[idx(l)]},
                             {i >= 2 ? &path[i - 1] : nullptr, &region_[idx(l)]},
                             {&at, &window_[idx(l)]}};
      for (int a = 0; a < 4 && !found; ++a) {
        if (!areas[a].pose) continue;
        const Vec2 centre = stance_spot(*areas[a].pose, l);
        const double c = std::cos(areas[a].pose->yaw), s = std::sin(areas[a].pose->yaw);
        for (const Vec2& o : *areas[a].cells) {
          // On the terrain grid: the foothold is a cell centre, its cost the grid's own value
          // (not a corner's blend of four cells: TerrainRaster::snap).
          Vec2 w(centre.x() + c * o.x() - s * o.y(), centre.y() + s * o.x() + c * o.y());
          w = Vec2(raster_.snap(w.x()), raster_.snap(w.y()));
          const Candidate cand = evaluate(l, w, target, touch, lift, r.feet, n, &swing_from);
          ++rejected[static_cast<int>(cand.reject)];
          ++searched;
          if (cand.reject == Reject::kNone && cand.score < best.score) {
            best = cand;
            found = true;
          }
        }
        if (found && a > 0) ++r.fallbacks;
      }
      if (found) {
        Step st;
        st.foot = l;
        st.from = r.feet[idx(l)];
        st.to = Vec3(best.xy.x(), best.xy.y(),
                     terrain_.height(best.xy.x(), best.xy.y()) + foot_radius_);
        st.cost = best.cost;
        st.score = best.score;
        st.pose = i;
        st.body = touch;
        r.steps.push_back(st);
        r.feet[idx(l)] = st.to;
        continue;
      }
      // No valid cell: the foot carries on where it stands if it still reaches; else stop here
      // (never onto a cell at or above the terrain threshold).
      if (can_stay) {
        ++r.held;
        continue;
      }
      char buf[400];
      std::snprintf(buf, sizeof buf,
                    "no valid foothold for %s around (%.2f, %.2f) at body pose %d of %d: of %d "
                    "cells (its region, the next and previous poses' and the search window) %d "
                    "at or next to cost >= %.2f, %d fail the shin check, %d out of reach, %d "
                    "leave the next support triangle too small, %d put the shin on the terrain "
                    "in stance",
                    std::string(foot_name(l)).c_str(), target.x(), target.y(), i, n_path - 1,
                    searched, rejected[static_cast<int>(Reject::kTerrain)], p_.terrain_threshold,
                    rejected[static_cast<int>(Reject::kShin)],
                    rejected[static_cast<int>(Reject::kReach)],
                    rejected[static_cast<int>(Reject::kTriangle)],
                    rejected[static_cast<int>(Reject::kStanceShin)]);
      r.complete = false;
      r.reason = buf;
      r.stop_pose = i;
      r.stop_at = target;
      r.next = k;
      return r;
    }
  }
  r.next = k;
  return r;
}

}  // namespace quadstep::planners::decoupled
