#include "quadstep/planners/coupled/preview_problem.h"

#include <algorithm>
#include <array>
#include <cmath>
#include <limits>
#include <numeric>

#include "quadstep/core/math.h"
#include "quadstep/plan/trajectory.h"

namespace quadstep::planners::coupled {
namespace {

using preview::kNumSlots;

// Fractions of a swing at which the swing leg's HFE range is checked (ours: mid-swing, where the
// foot is highest, and 0.7, where a hind foot swinging down a step is ahead and still high).
constexpr std::array<double, 2> kSwingChecks = {0.5, 0.7};

// A foothold's distance to the nearest point whose terrain cost is at most the threshold
// (TerrainModel::distance_to_cheap, searched every kCheapStep up to kCheapRange, m): the gradient
// of the terrain boundary (ours). Without it every foothold inside a forbidden band or gap costs
// exactly the maximum, and CMA-ES sees a plateau with no direction back to the cheap cells (its
// weight: CostParams::distance_gain).
constexpr double kCheapStep = 0.01, kCheapRange = 0.3;

}  // namespace

PreviewProblem::PreviewProblem(const PreviewParams& preview, const CostParams& cost,
                               const terrain::TerrainModel& terrain)
    : p_(preview), c_(cost), terrain_(terrain), tan_max_lean_(std::tan(cost.max_lean)) {
  for (int l = 0; l < kNumLegs; ++l)
    for (int e = 0; e < 4; ++e) {
      const double margin = e < 2 ? c_.hfe_margin : c_.swing_hfe_margin;
      const double q = p_.hfe_range[l][e % 2] + (e % 2 == 0 ? margin : -margin);
      hfe_limit_dir_[l][e] = Vec2(-std::sin(q), -std::cos(q));
    }
}

double PreviewProblem::evaluate(const Eigen::Ref<const VecX>& x) { return cost<false>(x, nullptr); }

// ---------------------------------------------------------------- branch and bound

void PreviewProblem::BranchAndBound::prepare_bounds(Eigen::Index n) {
  // Allocates only when n exceeds every earlier generation.
  if (static_cast<Eigen::Index>(key.size()) < n) {
    partial.resize(n);
    bound.resize(n);
    key.resize(n);
    best_keys.resize(n);
    order.resize(n);
  }
  cols = n;
}

void PreviewProblem::BranchAndBound::prepare_rest(int mu_) {
  mu = std::clamp(mu_, 1, static_cast<int>(cols));
  kept = 0;
  threshold = std::numeric_limits<double>::infinity();
  best_cost = std::numeric_limits<double>::infinity();
}

// A completed candidate: its cost, and its key into the sorted μ smallest.
void PreviewProblem::BranchAndBound::completed(double cost, double k) {
  if (std::isnan(k)) k = std::numeric_limits<double>::infinity();  // NaN ranks worst
  if (k >= threshold && !(cost < best_cost)) return;  // neither among the μ nor the best
  if (cost < best_cost) best_cost = cost;
  if (kept < mu || k < best_keys[mu - 1]) {
    int i = kept < mu ? kept++ : mu - 1;  // when full, the largest key drops out
    for (; i > 0 && best_keys[i - 1] > k; --i) best_keys[i] = best_keys[i - 1];
    best_keys[i] = k;
    if (kept == mu) threshold = best_keys[mu - 1];
  }
}

bool PreviewProblem::bound_batch(const Eigen::Ref<const MatX>& X, Eigen::Ref<VecX> lower) {
  BranchAndBound& R = bnb_;
  R.prepare_bounds(X.cols());
  for (Eigen::Index k = 0; k < R.cols; ++k)
    lower(k) = R.bound[k] = cost_bound(X.col(k), R.partial[k]);
  evaluations_ += R.cols;
  return true;
}

void PreviewProblem::complete_batch(const Eigen::Ref<const VecX>& offset, int mu,
                                    Eigen::Ref<VecX> f) {
  BranchAndBound& R = bnb_;
  R.prepare_rest(mu);
  const double inf = std::numeric_limits<double>::infinity();
  for (Eigen::Index k = 0; k < R.cols; ++k) {
    f(k) = R.bound[k];
    const double key = R.bound[k] + offset(k);
    R.key[k] = std::isnan(key) ? inf : key;  // NaN ranks worst (and keeps the sort valid)
  }
  // In the order of the keys, the rest of every candidate the bounds do not rank behind.
  int* ord = R.order.data();
  std::iota(ord, ord + R.cols, 0);
  std::sort(ord, ord + R.cols,
            [&R](int a, int b) { return R.key[a] < R.key[b] || (R.key[a] == R.key[b] && a < b); });
  for (Eigen::Index j = 0; j < R.cols; ++j) {
    const int k = ord[j];
    if (R.behind(k)) continue;
    const double fk = cost_rest(R.partial[k]);
    f(k) = fk;
    ++completed_;
    R.completed(fk, fk + offset(k));
  }
}

// ---------------------------------------------------------------- the cost (9)

CostBreakdown PreviewProblem::breakdown(const Eigen::Ref<const VecX>& x) {
  CostBreakdown b;
  cost<true>(x, &b);
  return b;
}

// The total (9) of the terms in `pc`: monotone in each, so a part of the violations gives a lower
// bound of the total with them all.
double PreviewProblem::total_cost(const PartialCost& pc) const {
  return c_.velocity * pc.velocity + c_.cot * pc.cot + c_.terrain * pc.terrain +
         c_.cop.cost(std::sqrt(pc.cop_v2)) + c_.model.cost(std::sqrt(pc.model_v2)) +
         c_.terrain_boundary.cost(std::sqrt(pc.terrain_v2)) + c_.reach.cost(std::sqrt(pc.reach_v2));
}

// The cost (9) as far as the rollout (2)-(3) of x decides it: the CoP (13) and model (14)
// constraints, the MCoT (11), the velocity (10), the foothold costs (12) with their excess over
// the threshold, the foothold region and the reach box. The other terms only add to the squared
// violations (cost_rest), and total_cost is monotone in each part, so this is a lower bound.
double PreviewProblem::cost_bound(const Eigen::Ref<const VecX>& x, PartialCost& pc) {
  preview::rollout(p_, start_, heading_, x, work_);
  const double cy = heading_.c, sy = heading_.s;
  const double r = p_.stability_margin;
  const double h = p_.body_height;
  pc.total_time = pc.cot = pc.terrain = 0.0;
  pc.cop_v2 = pc.model_v2 = pc.terrain_v2 = pc.reach_v2 = 0.0;
  pc.max_td = 0.0;
  pc.min_margin = std::numeric_limits<double>::infinity();
  std::array<double, 4> margins;

  for (int i = 0; i < kNumSlots; ++i) {
    const preview::PhaseRollout& ph = work_[i];
    PhaseSummary& sum = pc.phases[i];
    sum.duration = ph.duration;
    sum.swing = ph.swing;
    sum.foothold_cost = 0.0;
    if (ph.duration <= 1e-9) continue;
    sum.com_start = ph.start.com_pos.head<2>();
    sum.com_end = ph.end.com_pos.head<2>();
    if (ph.swing >= 0) sum.foothold = ph.feet_end[ph.swing];
    pc.total_time += ph.duration;
    FootArray<bool> stance{true, true, true, true};
    if (ph.swing >= 0) stance[ph.swing] = false;

    // (13): the CoP at the start and the end of the phase inside the support polygon shrunk by
    // r (the linear CoP then stays inside: the polygon is convex). The first phase's start CoP
    // is the current one and is not checked (as the authors).
    const preview::SupportEdges support(ph.feet_start, stance);
    for (int e = (i == 0 ? 1 : 0); e < 2; ++e) {
      const Vec2 q = (e == 0 ? ph.start.cop : ph.end.cop).head<2>();
      const int n = support.margins(q, margins);
      for (int k = 0; k < n; ++k) {
        pc.min_margin = std::min(pc.min_margin, margins[k]);
        if (margins[k] < r) pc.cop_v2 += (r - margins[k]) * (r - margins[k]);
      }
    }

    // (14): the pendulum vector x − p at the end of the phase: length and lean per axis.
    const Vec2 d = ph.end.com_pos.head<2>() - ph.end.cop.head<2>();
    const double len = std::sqrt(h * h + d.squaredNorm());
    if (len > c_.max_pendulum_length)
      pc.model_v2 += (len - c_.max_pendulum_length) * (len - c_.max_pendulum_length);
    const double dx_h = cy * d.x() + sy * d.y(), dy_h = -sy * d.x() + cy * d.y();
    // (atan only past the bound: tan is monotonic, tan_max_lean_ = tan(max_lean).)
    for (double ratio : {std::abs(dx_h) / h, std::abs(dy_h) / h})
      if (ratio > tan_max_lean_) {
        const double lean = std::atan(ratio);
        if (lean > c_.max_lean) pc.model_v2 += (lean - c_.max_lean) * (lean - c_.max_lean);
      }

    // (11): point-mass MCoT of the phase, K / (m g d) = ½‖ẋ‖² / (g d).
    const double dist =
        std::max((ph.end.com_pos.head<2>() - ph.start.com_pos.head<2>()).norm(), 0.01);
    pc.cot += 0.5 * ph.end.com_vel.head<2>().squaredNorm() / (p_.gravity * dist);

    // (12) and the terrain boundary: the cost of the new foothold; above the threshold (80 % of
    // the maximum) it is a soft-constraint violation (its distance to a cheap cell: below).
    const Vec2 c = ph.end.com_pos.head<2>();
    if (ph.swing >= 0) {
      const Vec2& f = ph.feet_end[ph.swing];
      // The foothold region (34 × 28 cm, Fig. 7) around the stance frame of the touch-down CoM:
      // a bound of the variables for the authors' footshift, a reach violation for the step.
      if (p_.foothold_variable == preview::PreviewParams::FootholdVariable::kLiftoff)
        pc.reach_v2 += preview::region_excess(p_, static_cast<Foot>(ph.swing), c, f, heading_)
                           .squaredNorm();
      // The cost of the foot's footprint: the highest over its centre and ±footprint in x and y
      // (ours: the foot sphere's radius plus the swing's tracking error lands it there).
      const double e = c_.footprint;
      double tc = terrain_.cost(f.x(), f.y());
      if (e > 0.0)
        for (const Vec2& o : {Vec2(e, 0), Vec2(-e, 0), Vec2(0, e), Vec2(0, -e)})
          tc = std::max(tc, terrain_.cost(f.x() + o.x(), f.y() + o.y()));
      sum.foothold_cost = tc;
      pc.terrain += tc;
      pc.max_td = std::max(pc.max_td, tc);
      if (tc > c_.terrain_threshold)
        pc.terrain_v2 += (tc - c_.terrain_threshold) * (tc - c_.terrain_threshold);
    }
    // Leg reach (ours): every foot at the phase end within a box around its stance-frame point
    // (the foothold region bounds only the touch-down; the body keeps moving afterwards).
    for (int l = 0; l < kNumLegs; ++l) {
      const Vec2 w = ph.feet_end[l] - c;
      const Vec2 off = Vec2(cy * w.x() + sy * w.y(), -sy * w.x() + cy * w.y()) - p_.stance[l];
      for (int a = 0; a < 2; ++a) {
        const double v = std::abs(off[a]) - c_.reach_box[a];
        if (v > 0) pc.reach_v2 += v * v;
      }
    }
  }

  // (10): the average velocity over the horizon against the command.
  const Vec2 travel = work_[kNumSlots - 1].end.com_pos.head<2>() - start_.com_pos.head<2>();
  const Vec2 avg = pc.total_time > 0 ? Vec2(travel / pc.total_time) : Vec2::Zero();
  pc.velocity = (command_ - avg).squaredNorm();
  return total_cost(pc);
}

// The rest of (9) after cost_bound, from its PartialCost: the terrain boundary's distance term and
// shin keep-out, the HFE ranges and the shins along the predicted trunk poses (4)-(7). Returns
// the cost.
double PreviewProblem::cost_rest(PartialCost& pc) const {
  const double cy = heading_.c, sy = heading_.s;
  // Ground under each foot (the start of its shin): the start feet are sphere centres; a new
  // foothold's ground is looked up at its touch-down below.
  std::array<double, kNumLegs> ground_z;
  for (int l = 0; l < kNumLegs; ++l) ground_z[l] = start_.feet[l].z() - p_.foot_radius;
  // The feet (sphere centres) and the trunk attitude at each phase end, as append_phase will
  // execute them: the hips, and so the knees of the shin keep-out, follow the trunk's pitch and
  // height (on the stairs a pitched-up trunk lowers the hind hips and pushes their knees forward).
  FootArray<Vec3> feet3 = start_.feet;
  Vec3 rpy = start_.rpy;
  double com_z = start_.com_pos.z();
  const Vec2 heading(cy, sy);
  double& terrain_v2 = pc.terrain_v2;
  double& reach_v2 = pc.reach_v2;
  // An upper bound of the terrain's height along the segment a–b (TerrainModel::max_height over
  // its box, a nanometre wider for the rounding of the points on it).
  auto top_between = [this](const Vec2& a, const Vec2& b) {
    return terrain_.max_height(std::min(a.x(), b.x()) - 1e-9, std::min(a.y(), b.y()) - 1e-9,
                               std::max(a.x(), b.x()) + 1e-9, std::max(a.y(), b.y()) + 1e-9);
  };

  for (int i = 0; i < kNumSlots; ++i) {
    const PhaseSummary& ph = pc.phases[i];
    if (ph.duration <= 1e-9) continue;
    const Vec3 liftoff = ph.swing >= 0 ? feet3[ph.swing] : Vec3::Zero();
    if (ph.swing >= 0) {
      const Vec2& f = ph.foothold;
      if (ph.foothold_cost > c_.terrain_threshold) {
        // A foothold above the threshold also violates by its distance to the nearest cheap
        // cell (ours): a direction out of a plateau, weighted so that a centimetre outweighs the
        // cost terms' differences between the candidates.
        const double dist =
            c_.distance_gain * terrain_.distance_to_cheap(f.x(), f.y(), c_.terrain_threshold,
                                                          kCheapStep, kCheapRange);
        terrain_v2 += dist * dist;
      }
      // Touch-down shin keep-out (ours, see CostParams): the terrain on the shin's side of the
      // new foothold (ahead of a hind foot, behind a front one) rises at most shin_step.
      const double z0 = terrain_.height(f.x(), f.y());
      ground_z[ph.swing] = z0;
      feet3[ph.swing] =
          Vec3(f.x(), f.y(),
               (std::isfinite(z0) ? z0 : feet3[ph.swing].z() - p_.foot_radius) + p_.foot_radius);
      // (Skipped where the terrain along the three samples, TerrainModel::max_height, rises
      // no more than shin_step: then none of them does.)
      const double side = ph.swing >= idx(Foot::LH) ? 1.0 : -1.0;
      const double s1 = side * c_.shin_length / 3.0, s3 = side * c_.shin_length;
      const double top = std::isfinite(z0) ? top_between(f + s1 * heading, f + s3 * heading) : 0.0;
      const ShinCheck shin = c_.touchdown_shin();
      for (int k = 1; k <= 3 && std::isfinite(z0) && top - z0 - c_.shin_step > 0.0; ++k) {
        const double rise = touchdown_shin_rise(terrain_, shin, ph.swing, f, z0, cy, sy, k);
        if (rise > 0.0) terrain_v2 += rise * rise;
      }
    }

    // Shin keep-out (ours, see CostParams): every foot's shin, foot → knee, above the terrain,
    // with the knee from the predicted trunk pose.
    const Vec2 c = ph.com_end;
    const double t_move = ph.swing >= 0 ? ph.duration - p_.load_transfer : ph.duration;
    const preview::PreviewParams::TrunkEnd trunk = p_.trunk_end(feet3, c, rpy, t_move, heading);
    const Mat3& R = trunk.R;
    const Vec3 com3(c.x(), c.y(), trunk.com_z);
    // HFE inside its range (ours): the thigh (hip → knee) in the trunk frame between the range's
    // directions; cross2(a, b) = a_x b_z − a_z b_x = |a||b| sin(angle b → a). A front leg folds
    // to its 1.22 rad limit under a trunk too low above a higher foothold, a hind leg swinging
    // down a step reaches −1.22 rad (measured on the stairs and the pallet).
    auto hfe_check = [&](int l, const Mat3& Rb, const Vec3& hip, const Vec3& knee, bool swing) {
      const Vec3 t = Rb.transpose() * (knee - hip);
      const Vec2& lo = hfe_limit_dir_[l][swing ? 2 : 0];
      const Vec2& hi = hfe_limit_dir_[l][swing ? 3 : 1];
      const double below = lo.x() * t.z() - lo.y() * t.x();  // > 0: past the lower end
      const double above = t.x() * hi.y() - t.z() * hi.x();  // > 0: past the upper end
      if (below > 0.0) reach_v2 += below * below;
      if (above > 0.0) reach_v2 += above * above;
    };
    // Swing foot speed (ours, issue 27): the path's vertical speed peaks at 3.75·H/T (a rest-to-
    // rest quintic over each half, T the foot's motion time) for H from the lower end point to
    // the apex (the configured step height above the higher one); above max_swing_vertical_speed
    // the hydraulic knee passes its 12 rad/s (measured: a 0.3 s swing down the pallet drove the
    // KFE to 14.7 rad/s). A reach violation of the path the foot could not cover in time, m.
    if (ph.swing >= 0 && t_move > 1e-9 && c_.max_swing_vertical_speed > 0.0) {
      const Vec3 d = feet3[ph.swing] - liftoff;
      const double dxy = d.head<2>().norm();
      const double h =
          std::abs(d.z()) + p_.step_height * dxy / std::max(std::hypot(dxy, d.z()), 1e-9);
      const double excess = 3.75 * h - c_.max_swing_vertical_speed * t_move;
      if (excess > 0.0) reach_v2 += excess * excess;
    }
    // The swing leg along its path (the plan::SwingTrajectory append_phase builds, with the
    // configured step height) at fractions of the swing, with the trunk between its phase-start
    // and phase-end poses (CoM xy linear in time, height quintic, attitude cubic).
    if (ph.swing >= 0 && t_move > 1e-9) {
      const plan::SwingTrajectory path(liftoff, feet3[ph.swing], t_move, p_.step_height);
      for (double tau : kSwingChecks) {
        const Vec3 foot = path.pos(tau * t_move);
        const double sz =
            tau * tau * tau * (10.0 - 15.0 * tau + 6.0 * tau * tau);  // height quintic
        const double a = tau * t_move / ph.duration;  // the CoM's share of the phase
        const Vec2 com_xy = ph.com_start + a * (c - ph.com_start);
        const double att = tau * tau * (3.0 - 2.0 * tau);
        const Vec3 rpy_t = rpy + att * (trunk.rpy - rpy);
        const Mat3 Rt = rpy_to_matrix(rpy_t.x(), rpy_t.y(), cy, sy);
        const Vec3 com_t(com_xy.x(), com_xy.y(), com_z + sz * (trunk.com_z - com_z));
        const Vec3 hip = com_t + Rt * p_.hip_from_com[ph.swing];
        hfe_check(ph.swing, Rt, hip, p_.knee(ph.swing, hip, foot, heading), true);
      }
    }
    rpy = trunk.rpy;
    com_z = trunk.com_z;
    // The four hips and knees first: independent square-root chains the CPU overlaps.
    FootArray<Vec3> hips, knees;
    for (int l = 0; l < kNumLegs; ++l) {
      hips[l] = com3 + R * p_.hip_from_com[l];
      knees[l] = p_.knee(l, hips[l], feet3[l], heading);
    }
    for (int l = 0; l < kNumLegs; ++l) {
      if (!std::isfinite(ground_z[l])) continue;  // unknown: the foothold cost already forbids it
      const Vec3& hip = hips[l];
      const Vec3& knee = knees[l];
      hfe_check(l, R, hip, knee, false);
      const Vec3 shin = knee - feet3[l];
      // The samples and the bisections between them lie on the shin from u = 1/S to 1. Where the
      // terrain under that stretch (TerrainModel::max_height) is no higher than the foot's own
      // ground, every gap is the clearance; if it also lies below the stretch's lowest point by
      // more than the clearance, no sample can fall short: skip them, the cost is the same (ours:
      // the samples were over half of cost_rest's time on the stepping stones; there 87 % of the
      // shins are skipped).
      {
        const Vec3 lo_end = feet3[l] + (1.0 / c_.shin_samples) * shin, hi_end = feet3[l] + shin;
        const double top = top_between(lo_end.head<2>(), hi_end.head<2>());
        if (top <= ground_z[l] + p_.foot_radius &&
            top + c_.shin_clearance + 1e-9 < std::min(lo_end.z(), hi_end.z()))
          continue;
      }
      // Over the foot's own ground the shin rises from the foot: a vertical gap. Over a raised
      // surface (an edge, higher than the foot's ground by more than the foot's radius) the gap
      // is measured across the shin: below a shin inclined by θ it is clearance / cos θ
      // vertically (measured: a stair edge 2.8 cm below a 45° shin touched its 2 cm capsule).
      // (edge_gap on its first use: most samples lie over the foot's own ground, and its two
      // square roots and two divisions were a sixth of cost_rest's time.)
      double edge_gap = -1.0;
      // Where the terrain rises between two samples (an edge towards the knee), the edge is
      // located by two bisections and the shin checked where it crosses it (measured: a stair
      // riser 1 cm past a sample was missed by the samples alone). Where it falls, the lower
      // shin end is the sample before, already checked.
      auto check = [&](double ground, double z) {
        double gap = c_.shin_clearance;
        if (ground > ground_z[l] + p_.foot_radius) {
          if (edge_gap < 0.0) {
            const double cos_t =
                std::max(shin.head<2>().norm() / std::max(shin.norm(), 1e-9), 0.3);
            edge_gap = c_.shin_clearance / cos_t;
          }
          gap = edge_gap;
        }
        const double shortfall = ground + gap - z;
        if (shortfall > 0.0) terrain_v2 += shortfall * shortfall;
      };
      double prev_ground = 0.0, prev_u = 0.0;
      for (int k = 1; k <= c_.shin_samples; ++k) {
        const double u = static_cast<double>(k) / c_.shin_samples;
        const Vec3 q = feet3[l] + u * shin;
        const double ground = terrain_.height(q.x(), q.y());
        check(ground, q.z());
        if (k > 1 && ground > prev_ground + p_.foot_radius) {
          double lo = prev_u, hi = u;
          for (int it = 0; it < 2; ++it) {
            const double mid = 0.5 * (lo + hi);
            const Vec3 m = feet3[l] + mid * shin;
            (terrain_.height(m.x(), m.y()) > prev_ground + p_.foot_radius ? hi : lo) = mid;
          }
          check(ground, feet3[l].z() + lo * shin.z());
        }
        prev_ground = ground;
        prev_u = u;
      }
    }
  }

  return total_cost(pc);
}

template <bool kDetail>
double PreviewProblem::cost(const Eigen::Ref<const VecX>& x, CostBreakdown* detail) {
  ++evaluations_;
  ++completed_;
  cost_bound(x, scratch_);
  const double total = cost_rest(scratch_);
  if constexpr (kDetail) {
    detail->velocity = scratch_.velocity;
    detail->cot = scratch_.cot;
    detail->terrain = scratch_.terrain;
    detail->cop_violation = std::sqrt(scratch_.cop_v2);
    detail->model_violation = std::sqrt(scratch_.model_v2);
    detail->terrain_violation = std::sqrt(scratch_.terrain_v2);
    detail->reach_violation = std::sqrt(scratch_.reach_v2);
    detail->total = total;
    detail->max_touchdown_cost = scratch_.max_td;
    detail->min_cop_margin = scratch_.min_margin;
  }
  return total;
}

}  // namespace quadstep::planners::coupled
