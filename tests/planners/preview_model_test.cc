// The preview model of the coupled planner (Sec. IV-A): schedule and decision-vector layout (8),
// footholds in the stance frame, the rollout against the closed-form cart-table (2)-(3), the
// attitude limit (4)-(7) from HyQ's inertia, the support polygon and the swing clearance.
#include "quadstep/planners/preview/preview_model.h"

#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>
#include <cstdio>

#include "quadstep/core/math.h"
#include "quadstep/core/paths.h"
#include "quadstep/robot/robot_model.h"
#include "quadstep/terrain/terrain_spec.h"
#include "support/standing_pose.h"

namespace quadstep::planners::preview {
namespace {

robot::RobotModel& hyq() {
  static robot::RobotModel model(data_path("models/hyq/hyq.xml").string());
  return model;
}

PreviewParams params() { return PreviewParams::from_config(Config::load_default(), hyq()); }

// The authors' foothold variables (footshift from the stance frame of the touch-down CoM).
PreviewParams authors_params() {
  PreviewParams p = params();
  p.foothold_variable = PreviewParams::FootholdVariable::kCom;
  return p;
}

PreviewStart standing(const PreviewParams& p, const terrain::TerrainModel& t) {
  PreviewStart s;
  s.com_pos = Vec3(0.0, 0.0, p.body_height);
  s.cop = Vec2::Zero();
  for (Foot f : kFeet) {
    const Vec2 xy = p.stance[idx(f)];
    s.feet[idx(f)] = Vec3(xy.x(), xy.y(), t.height(xy.x(), xy.y()) + p.foot_radius);
  }
  return s;
}

TEST(PreviewSchedule, SixPhasesTwentySixVariables) {
  // Stance, LH, LF, stance, RH, RF (Sec. IV-A2); 3 per phase + 2 per swing = 26.
  EXPECT_EQ(kScheduleSwing[0], -1);
  EXPECT_EQ(kScheduleSwing[1], idx(Foot::LH));
  EXPECT_EQ(kScheduleSwing[2], idx(Foot::LF));
  EXPECT_EQ(kScheduleSwing[3], -1);
  EXPECT_EQ(kScheduleSwing[4], idx(Foot::RH));
  EXPECT_EQ(kScheduleSwing[5], idx(Foot::RF));
  int n = 0;
  for (int k = 0; k < kNumSlots; ++k) {
    EXPECT_EQ(Layout::duration(k), n);
    n += Layout::is_swing(k) ? 5 : 3;
  }
  EXPECT_EQ(n, kNumVariables);
  const PreviewParams p = authors_params();
  VecX lo, hi;
  p.bounds(lo, hi);
  // Foothold region 34 × 28 cm (paper Sec. VI-A); zero-duration stance phases allowed.
  EXPECT_NEAR(hi[Layout::footshift(1)] - lo[Layout::footshift(1)], 0.34, 1e-12);
  EXPECT_NEAR(hi[Layout::footshift(1) + 1] - lo[Layout::footshift(1) + 1], 0.28, 1e-12);
  EXPECT_EQ(lo[Layout::duration(0)], 0.0);
  EXPECT_EQ(lo[Layout::duration(3)], 0.0);
}

TEST(PreviewModel, MaxAngularAccelerationFromHyQInertia) {
  // (4)-(7): the CoP shift that an angular acceleration ω̇_i needs, I_ii ω̇_i / (m g), may reach
  // the stability margin r. A case by hand: I_xx 2, I_yy 8 kg m² (off-diagonal terms play no
  // part), m 50 kg, r 0.1 m, g 9.81: r m g = 49.05 N m, so 24.525 and 6.13125 rad/s².
  Mat3 inertia;
  inertia << 2.0, 0.3, 0.1, 0.3, 8.0, 0.2, 0.1, 0.2, 9.0;
  const Vec2 w = max_angular_acceleration(inertia, 50.0, 0.1, 9.81);
  EXPECT_NEAR(w.x(), 24.525, 1e-12);
  EXPECT_NEAR(w.y(), 6.13125, 1e-12);
  // From the configuration: HyQ's centroidal inertia (checked against the angular momentum in
  // robot_model_test) and mass with the configured margin; the limit scales with the margin.
  const PreviewParams p = params();
  const Mat3& I = hyq().centroidal_inertia();
  const Vec2 expect = max_angular_acceleration(I, hyq().total_mass(), p.stability_margin, 9.81);
  EXPECT_NEAR((p.max_angular_acceleration - expect).norm(), 0.0, 1e-12);
  Config half = Config::load_default();
  half.set("coupled.preview.stability_margin=" + std::to_string(p.stability_margin / 2.0));
  const PreviewParams ph = PreviewParams::from_config(half, hyq());
  EXPECT_NEAR((ph.max_angular_acceleration - 0.5 * p.max_angular_acceleration).norm(), 0.0,
              1e-9 * p.max_angular_acceleration.norm());
  // The trunk is longer than wide: pitching is harder than rolling.
  EXPECT_GT(p.max_angular_acceleration.x(), p.max_angular_acceleration.y());
  RecordProperty("omega_dot_max_roll", std::to_string(p.max_angular_acceleration.x()));
  RecordProperty("omega_dot_max_pitch", std::to_string(p.max_angular_acceleration.y()));
  std::printf("ω̇_max (roll, pitch) = (%.3f, %.3f) rad/s², I_xx %.3f I_yy %.3f, m %.2f\n",
              p.max_angular_acceleration.x(), p.max_angular_acceleration.y(), I(0, 0), I(1, 1),
              hyq().total_mass());
}

TEST(PreviewModel, StanceFrameIsTheDefaultPosture) {
  // The stance frame (Fig. 7) is where the feet are, relative to the CoM, with the robot at its
  // default posture: against forward kinematics of the whole model with the trunk level at the
  // origin.
  const PreviewParams p = params();
  robot::RobotModel& m = hyq();
  quadstep::testing::stand(m);
  for (Foot f : kFeet) {
    const Vec2 fk = (m.foot_position(f) - m.com_position()).head<2>();
    EXPECT_NEAR((p.stance[idx(f)] - fk).norm(), 0.0, 1e-9) << idx(f);
  }
  // Left feet on the left (+y), front feet ahead (+x).
  EXPECT_GT(p.stance[idx(Foot::LF)].y(), 0.0);
  EXPECT_LT(p.stance[idx(Foot::RH)].y(), 0.0);
  EXPECT_GT(p.stance[idx(Foot::RF)].x(), 0.0);
  EXPECT_LT(p.stance[idx(Foot::LH)].x(), 0.0);
}

// Oracle: RK4 on the cart-table ODE c̈ = (g / h)(c − u(t)), u moving linearly from u0 by Δu
// over the phase (2)-(3); the result at t = T.
void cart_table_rk4(Vec2 pos, Vec2 vel, double h, const Vec2& u0, const Vec2& du, double T,
                    Vec2& pos_end, Vec2& vel_end) {
  const double w2 = kGravity / h;
  auto acc = [&](double t, const Vec2& c) -> Vec2 { return w2 * (c - (u0 + (t / T) * du)); };
  const int steps = static_cast<int>(std::ceil(T / 1e-4));
  const double dt = T / steps;
  for (int i = 0; i < steps; ++i) {
    const double t = i * dt;
    const Vec2 k1x = vel, k1v = acc(t, pos);
    const Vec2 k2x = vel + 0.5 * dt * k1v, k2v = acc(t + 0.5 * dt, pos + 0.5 * dt * k1x);
    const Vec2 k3x = vel + 0.5 * dt * k2v, k3v = acc(t + 0.5 * dt, pos + 0.5 * dt * k2x);
    const Vec2 k4x = vel + dt * k3v, k4v = acc(t + dt, pos + dt * k3x);
    pos += dt / 6.0 * (k1x + 2.0 * k2x + 2.0 * k3x + k4x);
    vel += dt / 6.0 * (k1v + 2.0 * k2v + 2.0 * k3v + k4v);
  }
  pos_end = pos;
  vel_end = vel;
}

TEST(PreviewModel, RolloutMatchesCartTableAndPlacesFootholds) {
  const PreviewParams p = authors_params();
  const terrain::TerrainSpec flat = terrain::TerrainSpec::load("flat");
  const PreviewStart s = standing(p, flat);
  VecX x = p.nominal();
  x[Layout::cop_shift(0)] = 0.05;
  x[Layout::footshift(1)] = 0.1;
  x[Layout::footshift(1) + 1] = -0.05;
  Rollout ro;
  rollout(p, s, x, ro);
  // Phase 0 (stance) is a cart-table phase: the CoM at rest over the CoP at the body height,
  // the CoP moving 5 cm forward; against numerical integration of the model's ODE.
  ASSERT_GT(x[Layout::duration(0)], 0.1);
  Vec2 pos_end, vel_end;
  cart_table_rk4(Vec2::Zero(), Vec2::Zero(), p.body_height, Vec2::Zero(), Vec2(0.05, 0.0),
                 x[Layout::duration(0)], pos_end, vel_end);
  EXPECT_LT((ro[0].end.com_pos.head<2>() - pos_end).norm(), 1e-6);
  EXPECT_LT((ro[0].end.com_vel.head<2>() - vel_end).norm(), 1e-6);
  // Not a comparison of two states at rest: the CoP moving ahead accelerates the CoM backwards (c̈ =
  // ω²(c − u) < 0).
  EXPECT_LT(pos_end.x(), -1e-3);

  // Continuity from phase to phase.
  for (int i = 1; i < kNumSlots; ++i)
    EXPECT_NEAR((ro[i].start.com_pos - ro[i - 1].end.com_pos).norm(), 0.0, 1e-12);
  // LH lands at the CoM at the end of phase 1 + stance frame + footshift.
  const Vec2 expect = ro[1].end.com_pos.head<2>() + p.stance[idx(Foot::LH)] + Vec2(0.1, -0.05);
  EXPECT_NEAR((ro[1].feet_end[idx(Foot::LH)] - expect).norm(), 0.0, 1e-12);
  // A rotated schedule starts at its slot.
  PreviewStart s2 = s;
  s2.slot = 4;
  rollout(p, s2, x, ro);
  EXPECT_EQ(ro[0].swing, idx(Foot::RH));
  EXPECT_EQ(ro[2].swing, -1);
}

TEST(PreviewModel, LiftoffStepVariablesPlaceTheSameFootholds) {
  // Ours: the step from the lift-off position. Its box is the step range, the foothold region
  // becomes region_excess; both variable kinds map to the same world foothold.
  PreviewParams p = params();
  p.foothold_variable = PreviewParams::FootholdVariable::kLiftoff;
  VecX lo, hi;
  p.bounds(lo, hi);
  EXPECT_NEAR(lo[Layout::footshift(2)], p.step_x[0], 1e-12);
  EXPECT_NEAR(hi[Layout::footshift(2)], p.step_x[1], 1e-12);
  EXPECT_NEAR(hi[Layout::footshift(2) + 1], p.step_y, 1e-12);
  const terrain::TerrainSpec flat = terrain::TerrainSpec::load("flat");
  PreviewStart s = standing(p, flat);
  s.rpy.z() = 0.3;  // a yawed horizontal frame
  VecX x = p.nominal();
  x[Layout::footshift(1)] = 0.2;
  x[Layout::footshift(1) + 1] = -0.05;
  Rollout ro;
  rollout(p, s, x, ro);
  const Vec2 liftoff = s.feet[idx(Foot::LH)].head<2>();
  const Vec2 f = ro[1].feet_end[idx(Foot::LH)];
  const double c = std::cos(0.3), sn = std::sin(0.3);
  EXPECT_NEAR((f - liftoff - Vec2(c * 0.2 + sn * 0.05, sn * 0.2 - c * 0.05)).norm(), 0.0, 1e-12);
  // The CoM does not depend on the foothold variables.
  VecX x2 = x;
  x2[Layout::footshift(1)] = -0.1;
  Rollout ro2;
  rollout(p, s, x2, ro2);
  EXPECT_NEAR((ro2[5].end.com_pos - ro[5].end.com_pos).norm(), 0.0, 1e-15);
  // Round trip through the inverse, for both kinds.
  const Vec2 com = ro[1].end.com_pos.head<2>();
  for (auto kind :
       {PreviewParams::FootholdVariable::kCom, PreviewParams::FootholdVariable::kLiftoff}) {
    p.foothold_variable = kind;
    const Vec2 v = foothold_variables(p, Foot::LH, com, liftoff, f, 0.3);
    EXPECT_NEAR((foothold_xy(p, Foot::LH, com, liftoff, v, 0.3) - f).norm(), 0.0, 1e-12);
  }
  // The region: a foothold 0.05 m past the front of the LH region exceeds it by 0.05 in x.
  const Vec2 edge = com + Vec2(c * (p.stance[idx(Foot::LH)].x() + p.footshift.x() + 0.05) -
                                   sn * p.stance[idx(Foot::LH)].y(),
                               sn * (p.stance[idx(Foot::LH)].x() + p.footshift.x() + 0.05) +
                                   c * p.stance[idx(Foot::LH)].y());
  const Vec2 ex = region_excess(p, Foot::LH, com, edge, 0.3);
  EXPECT_NEAR(ex.x(), 0.05, 1e-12);
  EXPECT_NEAR(ex.y(), 0.0, 1e-12);
}

TEST(PreviewModel, KneeMatchesLegKinematicsOnAPitchedTrunk) {
  // The shin keep-out's planar knee against leg IK + FK (reachable feet) with the trunk pitched
  // (nose up on the stairs, down) and feet ahead of, under and behind their hips at three heights.
  const PreviewParams p = params();
  robot::RobotModel& m = hyq();
  int checked = 0;
  double max_xz = 0.0, max_y = 0.0, max_hfe = 0.0;
  for (double pitch : {-0.3, -0.15, 0.0, 0.2})
    for (Foot f : kFeet)
      for (double dx : {-0.25, -0.1, 0.0, 0.1, 0.25})
        for (double dz : {-0.04, 0.0, 0.04}) {
          const Mat3 R = rpy_to_matrix(Vec3(0.0, pitch, 0.0));
          const Vec3 nominal = m.default_foot_in_base(f);
          // A foot at (dx, dz) from its nominal point in the world, the trunk pitched about its
          // origin.
          const Vec3 foot_w = R * nominal + Vec3(dx, 0.0, dz);
          Vec3 q = m.default_posture().segment<3>(3 * idx(f));
          if (!m.leg_ik(f, R.transpose() * foot_w, q)) continue;
          const Vec3 knee_w = R * m.knee_in_base(f, q);
          const Vec3 hip_w = R * m.hip_in_base(f, q);
          const Vec3 k = p.knee(idx(f), hip_w, foot_w, Vec2(1.0, 0.0));
          // Along the heading and up within 1 cm; across it the HAA tilt of the leg's plane,
          // which the planar knee ignores, within 3.5 cm (the terrain's edges run across).
          const std::string where = std::to_string(idx(f)) + " pitch " + std::to_string(pitch) +
                                    " dx " + std::to_string(dx) + " dz " + std::to_string(dz);
          EXPECT_NEAR(k.x(), knee_w.x(), 0.01) << where;
          EXPECT_NEAR(k.z(), knee_w.z(), 0.01) << where;
          EXPECT_NEAR(k.y(), knee_w.y(), 0.035) << where;
          max_xz = std::max({max_xz, std::abs(k.x() - knee_w.x()), std::abs(k.z() - knee_w.z())});
          max_y = std::max(max_y, std::abs(k.y() - knee_w.y()));
          EXPECT_GT(k.z() - foot_w.z(), 0.05);
          // The HFE angle the cost's joint-range check reads off the thigh (trunk frame).
          const Vec3 t = R.transpose() * (k - hip_w);
          EXPECT_NEAR(std::atan2(-t.x(), -t.z()), q[1], 0.03) << where;
          max_hfe = std::max(max_hfe, std::abs(std::atan2(-t.x(), -t.z()) - q[1]));
          ++checked;
        }
  EXPECT_GT(checked, 200);
  std::printf(
      "knee vs leg IK/FK over %d poses: max error %.1f mm along/up, %.1f mm across, HFE %.3f rad\n",
      checked, 1e3 * max_xz, 1e3 * max_y, max_hfe);
}

TEST(PreviewModel, ZeroDurationPhasesChangeNothing) {
  const PreviewParams p = params();
  const terrain::TerrainSpec flat = terrain::TerrainSpec::load("flat");
  PreviewStart s = standing(p, flat);
  s.com_vel = Vec3(0.1, 0, 0);
  VecX x = p.nominal();
  x[Layout::duration(0)] = 0.0;
  x[Layout::cop_shift(0)] = 0.2;
  Rollout ro;
  rollout(p, s, x, ro);
  EXPECT_NEAR((ro[0].end.com_pos - ro[0].start.com_pos).norm(), 0.0, 1e-15);
  EXPECT_NEAR((ro[0].end.cop - ro[0].start.cop).norm(), 0.0, 1e-15);
}

TEST(PreviewModel, SupportMarginsOfTriangleAndQuad) {
  FootArray<Vec2> feet{Vec2(0.4, 0.3), Vec2(0.4, -0.3), Vec2(-0.4, 0.3), Vec2(-0.4, -0.3)};
  std::array<double, 4> m;
  const FootArray<bool> all{true, true, true, true};
  ASSERT_EQ(support_margins(feet, all, Vec2::Zero(), m), 4);
  for (int i = 0; i < 4; ++i) EXPECT_GT(m[i], 0.29);
  // Without LH: the triangle LF, RF, RH; the centre lies on the diagonal LF-RH.
  const FootArray<bool> no_lh{true, true, false, true};
  ASSERT_EQ(support_margins(feet, no_lh, Vec2::Zero(), m), 3);
  EXPECT_NEAR(*std::min_element(m.begin(), m.begin() + 3), 0.0, 1e-12);
  ASSERT_EQ(support_margins(feet, no_lh, Vec2(0.1, -0.1), m), 3);
  EXPECT_GT(*std::min_element(m.begin(), m.begin() + 3), 0.0);
  ASSERT_EQ(support_margins(feet, no_lh, Vec2(-0.3, 0.2), m), 3);
  EXPECT_LT(*std::min_element(m.begin(), m.begin() + 3), 0.0);
}

TEST(PreviewModel, SupportPlaneAttitude) {
  // Front feet 14 cm higher: the nose pitches up (pitch < 0), no roll.
  FootArray<Vec3> feet{Vec3(0.37, 0.33, 0.14), Vec3(0.37, -0.33, 0.14), Vec3(-0.37, 0.33, 0.0),
                       Vec3(-0.37, -0.33, 0.0)};
  const Vec3 plane = fit_plane(feet);
  EXPECT_NEAR(plane.x(), 0.14 / 0.74, 1e-9);
  const Vec2 rp = plane_roll_pitch(plane, 0.0);
  EXPECT_NEAR(rp.x(), 0.0, 1e-9);
  EXPECT_NEAR(rp.y(), -std::atan(0.14 / 0.74), 1e-9);
}

TEST(PreviewModel, AppendPhaseBuildsSwingWithClearanceAndLimitedAttitude) {
  const PreviewParams p = authors_params();
  const terrain::TerrainSpec stairs = terrain::TerrainSpec::load("stairs");
  PreviewStart s = standing(p, stairs);
  // Move the start so the LF swing crosses the first riser (x = 0.80).
  for (auto& f : s.feet) f.x() += 0.38;
  s.com_pos.x() += 0.38;
  s.cop.x() += 0.38;
  s.slot = 2;  // LF
  VecX x = p.nominal();
  x[Layout::footshift(2)] = 0.15;
  Rollout ro;
  rollout(p, s, x, ro);
  plan::MotionPlan plan;
  PreviewStart st = s;
  append_phase(p, stairs, ro[0], st, plan);
  ASSERT_EQ(plan.num_phases(), 2);  // swing + load transfer
  const plan::Phase& sw = plan.phase(0);
  EXPECT_FALSE(sw.stance[idx(Foot::LF)]);
  EXPECT_NEAR(plan.phase(1).duration, p.load_transfer, 1e-12);
  const Vec3 target = st.feet[idx(Foot::LF)];
  EXPECT_NEAR(target.z(), 0.14 + p.foot_radius, 1e-9);
  // Clearance: the swing passes over the riser edge with the configured clearance.
  const plan::SwingTrajectory& traj = sw.swing[idx(Foot::LF)];
  EXPECT_GE(traj.apex_height(), 0.14 + p.foot_radius + p.clearance - 1e-9);
  double min_gap = 1e9;
  for (int i = 0; i <= 200; ++i) {
    const Vec3 q = traj.pos(sw.duration * i / 200.0);
    min_gap = std::min(min_gap, q.z() - p.foot_radius - stairs.height(q.x(), q.y()));
  }
  EXPECT_GT(min_gap, -1e-9);
  // Attitude: a rest-to-rest cubic whose peak acceleration 6Δ/T² stays under ω̇_max.
  const double dpitch = st.rpy.y() - s.rpy.y();
  EXPECT_LT(dpitch, 0.0);  // front foot up: nose up
  EXPECT_LE(6.0 * std::abs(dpitch) / (sw.duration * sw.duration),
            p.max_angular_acceleration.y() + 1e-9);
  // Trunk height from the support plane: raised by the plane's rise under the CoM.
  EXPECT_GT(st.com_pos.z(), s.com_pos.z());
}

// Issue 27: a foot stepping down past an edge (the pallet's far edge, x = 1.95, top 0.14)
// crosses the edge on the descent of its path, below the apex. The apex is raised so that the
// foot centre clears the edge by the clearance along the whole path, not only at the apex; and
// a step on flat ground keeps the configured step height (the ground it leaves from and lands on
// is no obstacle).
TEST(PreviewModel, SwingClearsAnEdgeAlongItsPathNotOnlyAtTheApex) {
  const PreviewParams p = params();
  const terrain::TerrainSpec pallet = terrain::TerrainSpec::load("pallet");
  for (const double from_x : {1.60, 1.70, 1.80}) {
    for (const double to_x : {2.02, 2.10, 2.20}) {
      const Vec3 from(from_x, 0.3, 0.14 + p.foot_radius), to(to_x, 0.3, p.foot_radius);
      const double h = swing_step_height(p, pallet, from, to);
      const plan::SwingTrajectory traj(from, to, 0.4, h);
      double gap_over_edge = 1e9;  // foot centre above the top over the edge's last 5 cm
      for (int i = 0; i <= 400; ++i) {
        const Vec3 q = traj.pos(0.4 * i / 400.0);
        if (q.x() >= 1.90 && q.x() <= 1.95) gap_over_edge = std::min(gap_over_edge, q.z() - 0.14 - p.foot_radius);
      }
      // Clear by the clearance, less what falls between the planner's samples (24 a swing).
      EXPECT_GE(gap_over_edge, p.clearance - 5e-3)
          << "from x " << from_x << " to x " << to_x << ", step height " << h;
    }
  }
  const terrain::TerrainSpec flat = terrain::TerrainSpec::load("flat");
  EXPECT_NEAR(swing_step_height(p, flat, Vec3(0.0, 0.0, p.foot_radius),
                                Vec3(0.3, 0.0, p.foot_radius)),
              p.step_height, 1e-12);
}

TEST(PreviewModel, RestPhaseEndsInsideTheSupport) {
  const PreviewParams p = params();
  const terrain::TerrainSpec flat = terrain::TerrainSpec::load("flat");
  PreviewStart s = standing(p, flat);
  s.com_vel = Vec3(0.1, 0.0, 0.0);
  plan::MotionPlan plan;
  append_rest_phase(p, Vec2(2.0, 0.0), 1.0, s, plan);  // far outside: clamped
  std::array<double, 4> m;
  FootArray<Vec2> xy;
  for (int i = 0; i < 4; ++i) xy[i] = s.feet[i].head<2>();
  const int n = support_margins(xy, {true, true, true, true}, s.com_pos.head<2>(), m);
  for (int i = 0; i < n; ++i) EXPECT_GE(m[i], p.stability_margin - 1e-6);
  EXPECT_EQ(s.com_vel.norm(), 0.0);
}

// The rest phase (goal stop, hold): the CoM moves to the target at the support-plane height; where
// the leg-length cap would lower the trunk below its height (a hind foot a step below, its leg
// stretched), it stops short instead, so the checked pose of the last walking phase is not
// lowered (lowering swings a hind knee forward into the riser).
TEST(PreviewModel, RestPhaseStopsShortRatherThanLoweringTheTrunk) {
  const PreviewParams p = params();
  FootArray<Vec3> feet;
  for (Foot f : kFeet) {
    const Vec2 xy = p.stance[idx(f)];
    feet[idx(f)] = Vec3(xy.x(), xy.y(), p.foot_radius);
  }
  const Vec3 rpy(0.0, -0.1, 0.0);
  auto at_rest = [&](double com_z) {
    PreviewStart s;
    s.com_pos = Vec3(0.0, 0.0, com_z);
    s.cop = Vec2::Zero();
    s.rpy = rpy;
    s.feet = feet;
    return s;
  };
  // Flat: the CoM reaches a target 4 cm ahead at the plane height.
  {
    PreviewStart s = at_rest(p.body_height);
    plan::MotionPlan plan;
    append_rest_phase(p, Vec2(0.04, 0.0), 1.0, s, plan);
    EXPECT_NEAR(s.com_pos.x(), 0.04, 1e-9);
    EXPECT_NEAR(s.com_pos.z(), p.body_height, 1e-9);
  }
  // The right hind foot 14 cm below and 12 cm behind, the trunk where walking leaves it (the
  // support-plane height, capped by the leg length): on to the target the cap binds, so the CoM
  // stops where it still allows that height, short of the target.
  feet[idx(Foot::RH)] += Vec3(-0.12, 0.0, -0.14);
  const Vec3 plane = fit_plane(feet);
  auto plane_z = [&](const Vec2& q) {
    return plane.x() * q.x() + plane.y() * q.y() + plane.z() - p.foot_radius + p.body_height;
  };
  const double z0 = std::min(plane_z(Vec2::Zero()), p.max_com_height(Vec2::Zero(), rpy, feet));
  PreviewStart s = at_rest(z0);
  // The case: at the target the cap is below both the start height and the plane.
  ASSERT_LT(p.max_com_height(Vec2(0.04, 0.0), rpy, feet),
            std::min(z0, plane_z(Vec2(0.04, 0.0))) - 0.002);
  plan::MotionPlan plan;
  append_rest_phase(p, Vec2(0.04, 0.0), 1.0, s, plan);
  EXPECT_LT(s.com_pos.x(), 0.04 - 1e-3);
  EXPECT_GE(s.com_pos.x(), 0.0);
  EXPECT_GE(s.com_pos.z(), std::min(z0, plane_z(Vec2(0.04, 0.0))) - 1e-6);
  EXPECT_LE(s.com_pos.z(), p.max_com_height(s.com_pos.head<2>(), rpy, feet) + 1e-9);
}

}  // namespace
}  // namespace quadstep::planners::preview
