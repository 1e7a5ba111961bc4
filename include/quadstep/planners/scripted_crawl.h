#pragma once
// ScriptedCrawl: a statically and dynamically stable crawl along +x on flat or gently sloped
// ground, to prove the whole-body controller before the real planners exist. Each step is a
// 4-foot phase, then the swing of one foot to its nominal foothold around the future body
// position. The CoP (ZMP) is planned — held inside the support triangle of the three stance
// feet, shrunk by the stability margin, during each swing and moved linearly in the 4-foot
// phases — and the CoM is the cart-table trajectory (eqs. 2-3) that realizes it, as per-phase
// quintics matching the exact cart-table state at the phase boundaries. The CoM projection
// then stays inside every support triangle as well. Also builds the stand-still and
// CoM-sinusoid plans used by the controller's tracking tests.
#include <array>

#include "quadstep/core/config.h"
#include "quadstep/core/types.h"
#include "quadstep/plan/motion_plan.h"
#include "quadstep/terrain/terrain_model.h"

namespace quadstep::planners {

struct CrawlParams {
  double step_length = 0.22;    // max foot displacement per step (xy), m
  double swing_duration = 0.4;  // s
  // 4-foot phase before a swing that needs the CoM to cross into the next support triangle
  // (across the diagonal), s.
  double com_shift_duration = 0.3;
  // 4-foot phase before a swing whose triangle the CoM is already in (load transfer only), s.
  double load_transfer_duration = 0.1;
  double final_shift_duration = 0.6;  // last 4-foot phase: CoM to the centre of the feet, s
  double step_height = 0.1;           // swing apex above the higher end point, m
  double stability_margin = 0.06;     // CoM distance inside every support-triangle edge, m
  double body_height = 0.58;          // CoM height above the terrain under it, m
  double foot_radius = 0.02175;       // foot sphere radius: foothold z = terrain + radius, m
  // Swing order, repeated. Default: the paper's preview schedule LH, LF, RH, RF.
  std::array<Foot, 4> gait_order{Foot::LH, Foot::LF, Foot::RH, Foot::RF};
  // Nominal stance: foot xy in the base (heading) frame, order LF, RF, LH, RH.
  FootArray<Vec2> nominal_stance{Vec2(0.37, 0.33), Vec2(0.37, -0.33), Vec2(-0.37, 0.33),
                                 Vec2(-0.37, -0.33)};

  // Reads config/crawl.yaml (section "crawl"); throws InputError on a missing or bad value.
  static CrawlParams from_config(const Config& cfg);
};

// Where the plan starts: time, CoM (world), base attitude (roll, pitch, yaw; the yaw is held
// throughout) and the current foot positions (world).
struct CrawlStart {
  double t0 = 0.0;
  Vec3 com = Vec3(0.0, 0.0, 0.58);
  Vec3 base_rpy = Vec3::Zero();
  FootArray<Vec3> feet{Vec3(0.37, 0.33, 0.02175), Vec3(0.37, -0.33, 0.02175),
                       Vec3(-0.37, 0.33, 0.02175), Vec3(-0.37, -0.33, 0.02175)};
};

class ScriptedCrawl {
 public:
  // Throws std::invalid_argument on non-positive durations/lengths or a bad gait order.
  explicit ScriptedCrawl(const CrawlParams& params);

  const CrawlParams& params() const { return params_; }

  // Crawl from `start` to the body x `goal_x` along a straight line (y held at the start CoM
  // y), ending with the four feet at the nominal stance around the goal and the CoM centred.
  // Footholds sit on `terrain` (z = height + foot radius); the CoM follows the terrain under it
  // at body_height; roll and pitch follow the plane fitted through the feet. Throws
  // std::invalid_argument if goal_x is behind the start and std::runtime_error if a foothold
  // has no known height or a support triangle cannot hold the margin.
  plan::MotionPlan plan(const CrawlStart& start, double goal_x,
                        const terrain::TerrainModel& terrain) const;

  // Four feet in stance, CoM and attitude held at the start, for `duration`.
  plan::MotionPlan standing_plan(const CrawlStart& start, double duration) const;

  // Four feet in stance; CoM = start + amplitude·sin(2π·frequency·(t − t0))·axis (axis is
  // normalized), with the matching velocity and acceleration (exact at the phase knots, 40 per
  // period, quintic in between). Attitude held.
  plan::MotionPlan sinusoid_plan(const CrawlStart& start, double amplitude, double frequency,
                                 double duration, const Vec3& axis = Vec3::UnitY()) const;

 private:
  CrawlParams params_;
};

// ---- geometry helpers (exposed for tests) ----

// Signed distance of p from the boundary of the triangle (a, b, c): positive inside.
double triangle_margin(const Vec2& p, const Vec2& a, const Vec2& b, const Vec2& c);
// Closest point to p of the triangle (a, b, c) shrunk by `margin` on every edge. Throws
// std::runtime_error if the inradius is not larger than the margin.
Vec2 project_into_triangle(const Vec2& p, const Vec2& a, const Vec2& b, const Vec2& c,
                           double margin);
// Roll and pitch (rad) that align a base with heading `yaw` to the plane fitted (least
// squares) through the points.
Vec2 support_plane_roll_pitch(const FootArray<Vec3>& points, double yaw);

}  // namespace quadstep::planners
