#pragma once
// Touch-downs as the simulator sees them: a foot's first contact (MuJoCo's contacts) after at
// least `min_air` seconds without one. A contact that flickers off for a few steps in stance, or
// a sphere that rolls back onto the ground, is not a new foothold. Used by the closed-loop tests
// and the demo, so both count footholds and their terrain cost the same way. The lift-off of
// each counted touch-down (the step that ended that foot's last contact) is kept beside it: the
// walking part of a run, as the paper's Table II averages its speed over it, runs from the
// first such lift-off to the last touch-down.
#include <vector>

#include "quadstep/core/types.h"
#include "quadstep/planners/coupled/receding_planner.h"
#include "quadstep/sim/world.h"
#include "quadstep/terrain/terrain_model.h"

namespace quadstep::eval {

// The planner's touch-down record (time, foot, sphere centre, terrain cost), so executed and
// planned footholds compare directly.
using Touchdown = planners::coupled::Touchdown;

class TouchdownDetector {
 public:
  // `terrain` costs each touch-down (the exact terrain in the tests and the demo).
  // Room for `capacity` touch-downs is made here, so update() does not allocate below it.
  explicit TouchdownDetector(const terrain::TerrainModel& terrain, double min_air = 0.1,
                             std::size_t capacity = 1024);
  // Call after every physics step; returns true if a foot touched down at this step (appended to
  // touchdowns()).
  bool update(double t, const sim::World& world);
  const std::vector<Touchdown>& touchdowns() const { return touchdowns_; }
  // The lift-off time of each touch-down's swing (the same order as touchdowns()).
  const std::vector<double>& liftoffs() const { return liftoffs_; }
  // Whether foot f left the ground at the last update() (a lift-off, counted or not yet).
  bool lifted(Foot f) const { return lifted_[idx(f)]; }
  // The walking part: the earliest lift-off of a counted touch-down and the last touch-down, s
  // (NaN without a touch-down).
  double first_liftoff() const;
  double last_touchdown() const;
  // The highest terrain cost among them (0 without any).
  double max_cost() const;

 private:
  const terrain::TerrainModel& terrain_;
  double min_air_;
  FootArray<bool> was_down_{true, true, true, true};
  FootArray<double> lift_off_{-1e9, -1e9, -1e9, -1e9};
  FootArray<bool> lifted_{false, false, false, false};
  std::vector<Touchdown> touchdowns_;
  std::vector<double> liftoffs_;
};

}  // namespace quadstep::eval
