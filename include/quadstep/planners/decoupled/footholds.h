#pragma once
// The decoupled planner's footholds along the body path (paper Sec. II-A; the authors'
// GreedyFootstepPlanning): for every body pose of the path, the legs in the crawl order
// LF → RH → RF → LH, each to the best cell of its foothold region around its stance foot at that
// pose, scored by terrain cost and features (support triangle of the next swing, leg collision,
// stance posture) among the cells that pass the hard checks (terrain below the threshold with a
// margin, touch-down shin check, kinematic reach, the next support triangle's inradius). A leg
// already near its stance spot does not step. When no cell of the region is valid, the regions
// of the next and the previous body pose are searched (a step one action longer or shorter),
// then the lattice's search window (0.45 × 0.235 m, whose cheapest cells the body path's edge
// cost counted); then the foot stays where it is if it can; otherwise the sequence stops there with
// the reason — a foot is never put on a cell at or above the terrain threshold (the authors fell
// back to the nominal stance position).
#include <limits>
#include <string>
#include <vector>

#include "quadstep/planners/decoupled/body_lattice.h"
#include "quadstep/planners/decoupled/params.h"
#include "quadstep/terrain/terrain_model.h"

namespace quadstep::planners::decoupled {

struct Step {
  Foot foot = Foot::LF;
  Vec3 from = Vec3::Zero(), to = Vec3::Zero();  // foot-sphere centres (world)
  double cost = 0.0;                            // TerrainModel::cost at the foothold
  double score = 0.0;                           // the selection score
  int pose = 0;                                 // index of the body pose on the path
  Pose body;  // the body path's pose at this step's touch-down (for the CoM reference)
};

struct FootholdResult {
  std::vector<Step> steps;
  bool complete = true;         // every pose of the path was stepped to
  std::string reason;           // why not
  int stop_pose = -1;           // the pose where it stopped
  Vec2 stop_at = Vec2::Zero();  // the stance spot no valid foothold was found around
  int held = 0;                 // steps skipped for want of a valid cell (the foot carried on)
  int fallbacks = 0;            // steps placed outside their own pose's region (the fallbacks)
  FootArray<Vec3> feet{Vec3::Zero(), Vec3::Zero(), Vec3::Zero(), Vec3::Zero()};  // at the end
  int next = 0;  // index in the crawl order of the next leg to swing
};

class FootholdPlanner {
 public:
  // `raster` samples the same terrain (the lattice's; shared so each cell is read once).
  FootholdPlanner(const FootholdParams& params, const LatticeParams& lattice,
                  const terrain::TerrainModel& terrain, TerrainRaster& raster, double foot_radius);

  // Steps along `path` (path[0] = the start pose) from the feet `feet` (sphere centres), the
  // first swing being order[first].
  FootholdResult plan(const std::vector<Pose>& path, const FootArray<Vec3>& feet, int first);

  // Why a candidate cell is rejected (the hard checks), for reports and tests.
  enum class Reject { kNone, kTerrain, kShin, kReach, kTriangle, kStanceShin };
  struct Candidate {
    Vec2 xy = Vec2::Zero();
    double cost = 1.0, score = 0.0;
    Reject reject = Reject::kNone;
  };
  // Evaluates foothold `xy` for leg `l` towards its stance spot `target`, the body at `touch` at
  // touch-down and at `lift` at the leg's next lift-off, with the other feet `feet` and the
  // next leg to swing `n`.
  Candidate evaluate(Foot l, const Vec2& xy, const Vec2& target, const Pose& touch,
                     const Pose& lift, const FootArray<Vec3>& feet, Foot n,
                     const Pose* swing_from = nullptr);
  // Inradius of the triangle of three points.
  static double inradius(const Vec2& a, const Vec2& b, const Vec2& c);
  Vec2 stance_spot(const Pose& pose, Foot l) const;
  // The trunk model for the stance shin check (the preview model's hips, knees and support-plane
  // rule) and the CoM in the base frame; without it the check is off.
  void set_trunk(const preview::PreviewParams* trunk, const Vec2& com_offset) {
    trunk_ = trunk;
    com_offset_ = com_offset;
  }
  // Leg l's shin with its foot at `foot` (sphere centre) and the body at `body`, the other feet
  // at `feet`: clear of the terrain by shin_clearance at shin_samples points.
  // `ground` (NaN: the foot's own) is the ground the foot stands or comes down on.
  bool stance_shin_clear(Foot l, const Vec3& foot, const Pose& body, const FootArray<Vec3>& feet,
                         double ground = std::numeric_limits<double>::quiet_NaN());

 private:
  bool within_reach(Foot l, const Vec2& xy, const Pose& pose) const;

  FootholdParams p_;
  LatticeParams lat_;
  const terrain::TerrainModel& terrain_;
  TerrainRaster& raster_;
  double foot_radius_;
  // Candidate offsets from the stance spot (base frame): the foothold region and the lattice's
  // search window (the last fallback).
  FootArray<std::vector<Vec2>> region_, window_;
  double half_diagonal_ = 0.1;
  const preview::PreviewParams* trunk_ = nullptr;
  Vec2 com_offset_ = Vec2::Zero();
};

}  // namespace quadstep::planners::decoupled
