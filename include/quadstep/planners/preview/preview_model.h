#pragma once
// The preview model of the coupled planner (Sec. IV-A): the 6-phase preview schedule (8), the
// decision vector that parametrizes it, the footholds (stance frame of the default posture +
// footshift, Fig. 7), the rollout of the cart-table phases (2)-(3), and the trajectory generation
// that turns a rolled-out phase into plan::Phases: CoM (cart-table), trunk height from the
// support plane, roll/pitch cubic splines limited by the angular acceleration that the stability
// margin allows (4)-(7), and quintic swing trajectories with clearance over the terrain.
//
// Everything used by the cost (rollout) is fixed-size and allocates nothing.
#include <algorithm>
#include <array>
#include <cmath>

#include "quadstep/core/config.h"
#include "quadstep/core/types.h"
#include "quadstep/plan/motion_plan.h"
#include "quadstep/planners/preview/cart_table.h"
#include "quadstep/terrain/terrain_model.h"

namespace quadstep::robot {
class RobotModel;
}

namespace quadstep::planners::preview {

// ---- preview schedule (8) ----

inline constexpr int kNumSlots = 6;
// Stance, LH, LF, stance, RH, RF (Sec. IV-A2; the authors' PreviewOptimization constructor).
// -1 = four-leg stance, otherwise the swinging foot.
inline constexpr std::array<int, kNumSlots> kScheduleSwing = {-1, idx(Foot::LH), idx(Foot::LF),
                                                              -1, idx(Foot::RH), idx(Foot::RF)};
// Decision vector: [T, δp_x, δp_y] per slot, plus [δf_x, δf_y] per swing slot (horizontal frame),
// 3·6 + 2·4 = 26 variables, as the authors (ref. §2.3 "Decision vector").
inline constexpr int kNumVariables = 26;

// Index layout of the decision vector, by schedule slot (not by execution order: the receding
// horizon rotates the schedule, and the previous solution stays a warm start as is).
struct Layout {
  static constexpr std::array<int, kNumSlots> kOffset = {0, 3, 8, 13, 16, 21};
  static int duration(int slot) { return kOffset[slot]; }
  static int cop_shift(int slot) { return kOffset[slot] + 1; }
  // Only for swing slots.
  static int footshift(int slot) { return kOffset[slot] + 3; }
  static bool is_swing(int slot) { return kScheduleSwing[slot] >= 0; }
};

// ---- parameters ----

struct PreviewParams {
  // Pendulum (cart-table) height h: CoM above the CoP, also the trunk height above the support
  // plane, m.
  double body_height = 0.58;
  double gravity = kGravity;
  double foot_radius = 0.02175;
  // Stance frame: default-posture foot xy relative to the CoM, horizontal frame (Fig. 7).
  FootArray<Vec2> stance{Vec2(0.33, 0.31), Vec2(0.33, -0.34), Vec2(-0.41, 0.31),
                         Vec2(-0.41, -0.34)};
  // Decision-vector bounds (per slot kind).
  Vec2 stance_duration{0.0, 0.8};  // s; zero-duration stance phases allowed
  Vec2 swing_duration{0.5, 0.9};   // s, including the load transfer below
  Vec2 cop_shift{0.25, 0.25};      // |δp_x|, |δp_y| bound, m
  Vec2 footshift{0.17, 0.14};      // |δf| half-extents of the foothold region (34 × 28 cm), m
  // What the two foothold variables of a swing slot are (see foothold_xy):
  //  kCom     — the authors' footshift: foothold = CoM at the phase end + stance frame + δf, the
  //             variable's box is the foothold region;
  //  kLiftoff — ours: the step from the foot's lift-off position, foothold = lift-off + δs; the
  //             foothold region is then a constraint of the cost (region_excess), not a box.
  // The same footholds either way; kLiftoff keeps a foothold fixed in the world while CMA-ES
  // varies the timing and the CoP of the phases before it (the CoM at touch-down), so a small
  // cheap target (a stone, the far side of a gap) stays hit while the body motion is searched.
  enum class FootholdVariable { kCom, kLiftoff };
  FootholdVariable foothold_variable = FootholdVariable::kCom;
  Vec2 step_x{-0.15, 0.65};  // kLiftoff: bounds of δs_x (horizontal frame), m
  double step_y = 0.25;      // kLiftoff: |δs_y| bound, m
  // End of every swing phase kept with all four feet down, s (the WBC's contact ramp).
  double load_transfer = 0.1;
  // Stability margin r (7) and the angular accelerations it allows (x = roll, y = pitch), rad/s².
  double stability_margin = 0.1;
  Vec2 max_angular_acceleration{1.0, 1.0};
  // Swing: apex above the higher end (authors' step_height) and clearance over the terrain
  // between lift-off and touch-down, m; number of terrain samples along the path.
  double step_height = 0.1;
  double clearance = 0.08;
  int clearance_samples = 16;

  // Shin geometry (ours, for the shin keep-out of the cost): HFE → KFE and KFE → foot-sphere
  // centre, m (RobotModel at the default posture). HyQ's hind knees point forward, its front
  // knees backward.
  double thigh_length = 0.35, shin_length = 0.35;
  // HFE joint range per leg (min, max), rad (RobotModel): the thigh's direction in the trunk's
  // sagittal plane is (−sin q, −cos q) (x forward, z up).
  FootArray<Vec2> hfe_range{Vec2(-1.0, 1.0), Vec2(-1.0, 1.0), Vec2(-1.0, 1.0), Vec2(-1.0, 1.0)};
  // The knee of leg `leg` with its hip (HFE axis) at `hip` and its foot-sphere centre at `foot`
  // (world): the planar two-link solution in the plane through hip → foot perpendicular to the
  // horizontal axis across `heading` = (cos yaw, sin yaw), the HFE axis of a level trunk (exact
  // for a level trunk roll and HAA in that plane; the knee does not depend on the pitch, which
  // only moves the hip). A foot out of reach gives the straight leg. Inline: the cost evaluates
  // about 30 knees (tested against leg IK/FK in tests/planners/preview_model_test.cc).
  Vec3 knee(int leg, const Vec3& hip, const Vec3& foot, const Vec2& heading) const {
    // Along d = foot − hip by a, across it by b (the two-circle intersection), on the side of
    // n = left × d / |left × d| (backward for a foot below the hip): ahead of the line for a
    // hind leg, behind it for a front one. With left = (−h_y, h_x, 0),
    // left × d = (h_x d_z, h_y d_z, −h·d_xy) and |left × d|² = d_z² + (h·d_xy)².
    const Vec3 d3 = foot - hip;
    const double d = std::max(std::sqrt(d3.squaredNorm()), 1e-6);
    const double L1 = thigh_length, L2 = shin_length;
    const double dd = std::min(d, L1 + L2);
    const double a = (L1 * L1 - L2 * L2 + dd * dd) * (0.5 / dd);
    const double b = std::sqrt(std::max(L1 * L1 - a * a, 0.0));
    const double hd = heading.x() * d3.x() + heading.y() * d3.y();
    const double nn = std::sqrt(d3.z() * d3.z() + hd * hd);
    const Vec3 n = nn > 1e-9 * d
                       ? Vec3(Vec3(heading.x() * d3.z(), heading.y() * d3.z(), -hd) * (1.0 / nn))
                       : Vec3(-heading.x(), -heading.y(), 0.0);
    const double side = leg >= idx(Foot::LH) ? 1.0 : -1.0;
    return hip + (a / d) * d3 - side * b * n;
  }

  // Leg length limit for the trunk height (ours): each hip (HFE axis, relative to the CoM in the
  // base frame at the default posture) stays within max_leg_extension × the leg's full length
  // (KFE at its straightest joint limit) of its foot; the trunk is lowered to keep it so.
  FootArray<Vec3> hip_from_com{Vec3::Zero(), Vec3::Zero(), Vec3::Zero(), Vec3::Zero()};
  double max_leg_length = 1.0;  // m, max_leg_extension × full length
  // Highest CoM z at `com_xy` with attitude `rpy` for which every hip is within max_leg_length
  // of its foot in `feet` (sphere centres); +inf if no foot limits it.
  double max_com_height(const Vec2& com_xy, const Vec3& rpy, const FootArray<Vec3>& feet) const;
  double max_com_height(const Vec2& com_xy, const Mat3& R, const FootArray<Vec3>& feet) const;

  // Trunk attitude and CoM height at the end of a phase (Sec. IV-A1b) whose feet end at
  // `feet_end` (sphere centres) and CoM at `com_xy`, from the attitude `rpy_start`, moving for
  // `t_move` s: roll and pitch towards the support plane through the feet, each change limited
  // so its rest-to-rest cubic stays under ω̇_max (6Δ/T² ≤ ω̇); the CoM body_height above that
  // plane, lowered where a leg would be stretched beyond max_leg_length. append_phase executes
  // it, the cost predicts with it. No allocation.
  struct TrunkEnd {
    Vec3 rpy;
    Mat3 R;  // rpy_to_matrix(rpy)
    double com_z;
  };
  TrunkEnd trunk_end(const FootArray<Vec3>& feet_end, const Vec2& com_xy, const Vec3& rpy_start,
                     double t_move) const;
  // CoM height over the support plane z = a x + b y + c at `com_xy`: body_height above the
  // plane through the feet's ground points (the feet are sphere centres, foot_radius up).
  double plane_com_height(const Vec3& plane, const Vec2& com_xy) const {
    return plane.x() * com_xy.x() + plane.y() * com_xy.y() + plane.z() - foot_radius + body_height;
  }
  // The same with heading = (cos, sin) of rpy_start's yaw, which the cost computes once a cycle.
  TrunkEnd trunk_end(const FootArray<Vec3>& feet_end, const Vec2& com_xy, const Vec3& rpy_start,
                     double t_move, const Vec2& heading) const;

  // Reads config/coupled.yaml ("coupled.preview.*") and the robot's kinematic data (stance
  // frame, centroidal inertia, mass). Updates `model` at its default posture.
  static PreviewParams from_config(const Config& cfg, robot::RobotModel& model);
  // Lower/upper bound vectors of the 26 variables.
  void bounds(VecX& lower, VecX& upper) const;
  // Nominal decision vector: 0.3 s stance, 0.6 s swing phases, zero shifts (the authors start
  // at 0.1 s and zero shifts; a crawl needs time to move the CoP across).
  VecX nominal() const;
};

// Eq. (7) per axis: the angular acceleration about x (roll) and y (pitch) whose moment I·ω̇
// shifts the CoP by r through (4): |Δp| = |τ| / (m g) = r  ⇒  ω̇_i = r m g / I_ii.
Vec2 max_angular_acceleration(const Mat3& inertia, double mass, double margin, double gravity);

// ---- state and rollout ----

// Where a preview starts: the (predicted) state at the start of the next phase.
struct PreviewStart {
  double t = 0.0;
  int slot = 0;  // schedule slot of the next phase
  Vec3 com_pos = Vec3(0.0, 0.0, 0.58);
  Vec3 com_vel = Vec3::Zero();
  Vec3 com_acc = Vec3::Zero();
  Vec2 cop = Vec2::Zero();
  Vec3 rpy = Vec3::Zero();  // the yaw defines the horizontal frame
  FootArray<Vec3> feet{Vec3::Zero(), Vec3::Zero(), Vec3::Zero(), Vec3::Zero()};
};

// One rolled-out phase (horizontal cart-table, xy).
struct PhaseRollout {
  int slot = 0;
  int swing = -1;  // foot index, -1 for stance
  double duration = 0.0;
  Vec2 cop_shift = Vec2::Zero();  // world frame
  State start, end;               // horizontal states (z unused)
  FootArray<Vec2> feet_start{}, feet_end{};
};
using Rollout = std::array<PhaseRollout, kNumSlots>;

// The CoP shift of a phase of `duration` from state `s` that ends the phase with the divergent
// component of motion ξ = x + ẋ/ω on the CoP. The decision variable δp of a phase is the CoP
// shift relative to this one (ours): the same linear CoP (2) and cart-table (3), reparametrized so
// a change of an early phase's shift does not grow as e^{ω·horizon} through the later phases
// (the cost landscape of the unstable cart-table in the authors' parametrization is then far
// better conditioned for a small CMA-ES budget). The map is a bijection for a given state.
Vec2 stabilizing_shift(const PreviewParams& p, const State& s, double duration);
// The same with the model's ω and e^{ωT} given.
Vec2 stabilizing_shift(const State& s, double omega, double duration, double exp_omega_t);

// Rolls out the 6 phases of x from `start` (horizontal part only; z of the footholds is not
// needed for the cost). No allocation.
void rollout(const PreviewParams& p, const PreviewStart& start, const Eigen::Ref<const VecX>& x,
             Rollout& out);
// The same with Heading(start.rpy.z()) given (the coupled cost keeps one per start).
void rollout(const PreviewParams& p, const PreviewStart& start, const Heading& heading,
             const Eigen::Ref<const VecX>& x, Rollout& out);

// Foothold xy of foot `f` from its two decision variables `v` (horizontal frame), for a CoM at
// `com_xy` at the end of the swing phase and the foot's lift-off position `liftoff_xy`
// (PreviewParams::foothold_variable says which one anchors it).
Vec2 foothold_xy(const PreviewParams& p, Foot f, const Vec2& com_xy, const Vec2& liftoff_xy,
                 const Vec2& v, double yaw);
Vec2 foothold_xy(const PreviewParams& p, Foot f, const Vec2& com_xy, const Vec2& liftoff_xy,
                 const Vec2& v, const Heading& heading);
// The inverse: the decision variables that put foot `f` at `target_xy`.
Vec2 foothold_variables(const PreviewParams& p, Foot f, const Vec2& com_xy, const Vec2& liftoff_xy,
                        const Vec2& target_xy, double yaw);
// How far (per axis of the horizontal frame, ≥ 0) a foothold lies outside its foothold region
// around the stance-frame point of the CoM at touch-down (Fig. 7). Zero by construction for kCom
// within its bounds.
Vec2 region_excess(const PreviewParams& p, Foot f, const Vec2& com_xy, const Vec2& foothold_xy,
                   double yaw);
Vec2 region_excess(const PreviewParams& p, Foot f, const Vec2& com_xy, const Vec2& foothold_xy,
                   const Heading& heading);

// ---- geometry (support polygon, support plane) ----

// Signed margins of `q` inside the convex polygon of the feet with `stance[i]` (order LF, RF, RH,
// LH around the body): writes one margin per edge (positive inside), returns the edge count
// (3 or 4; 2 feet give 0). Orientation independent.
int support_margins(const FootArray<Vec2>& feet, const FootArray<bool>& stance, const Vec2& q,
                    std::array<double, 4>& margins);
// The same polygon's edges computed once, for the margins of several points (the cost checks
// the CoP at both ends of a phase against the same stance feet).
struct SupportEdges {
  int n = 0;  // edge count (3 or 4; 0 for fewer than three feet)
  double orient = 1.0;
  std::array<Vec2, 4> v{}, e{};
  std::array<double, 4> len{};
  SupportEdges(const FootArray<Vec2>& feet, const FootArray<bool>& stance);
  // support_margins(feet, stance, q, margins) without recomputing the edges.
  int margins(const Vec2& q, std::array<double, 4>& out) const;
};
// Least-squares support plane z = a x + b y + c through the points; returns (a, b, c).
Vec3 fit_plane(const FootArray<Vec3>& points);
// Roll and pitch that align a base with heading `yaw` to the plane (a, b, c).
Vec2 plane_roll_pitch(const Vec3& plane, double yaw);
// The same with heading = (cos yaw, sin yaw).
Vec2 plane_roll_pitch(const Vec3& plane, const Vec2& heading);

// ---- trajectory generation ----

// Executes one rolled-out phase: appends its plan::Phases (a swing phase is the swing, then the
// load transfer with four feet down) to `plan` and advances `state` to the phase end (CoM with
// height from the support plane, attitude, footholds with z from the terrain + foot radius).
// Zero-duration phases append nothing but still advance the slot.
void append_phase(const PreviewParams& p, const terrain::TerrainModel& terrain,
                  const PhaseRollout& ph, PreviewStart& state, plan::MotionPlan& plan);

// A four-foot phase that brings the CoM to rest at `target_xy` (clamped into the support
// polygon shrunk by the margin) over `duration`: used to hold after an infeasible plan and to
// stop at the goal. Advances `state` (the slot is unchanged).
void append_rest_phase(const PreviewParams& p, const Vec2& target_xy, double duration,
                       PreviewStart& state, plan::MotionPlan& plan);

// Swing apex height parameter that clears the terrain between `from` and `to` by
// `p.clearance` (and at least the configured step height) for plan::SwingTrajectory.
double swing_step_height(const PreviewParams& p, const terrain::TerrainModel& terrain,
                         const Vec3& from, const Vec3& to);

// Closest point to q inside the support polygon of the four feet shrunk by `margin` (q itself
// if inside; the centroid if the shrunk polygon is empty).
Vec2 clamp_into_support(const FootArray<Vec3>& feet, const Vec2& q, double margin);

}  // namespace quadstep::planners::preview
