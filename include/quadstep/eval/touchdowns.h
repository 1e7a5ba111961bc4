#pragma once
// Touch-downs as the simulator sees them: a foot's first contact (MuJoCo's contacts) after at
// least `min_air` seconds without one. A contact that flickers off for a few steps in stance, or
// a sphere that rolls back onto the ground, is not a new foothold. Used by the closed-loop tests
// and the demo, so both count footholds and their terrain cost the same way.
#include <vector>

#include "quadstep/core/types.h"
#include "quadstep/sim/world.h"

namespace quadstep::eval {

struct Touchdown {
  double t = 0.0;
  Foot foot = Foot::LF;
  Vec3 pos = Vec3::Zero();  // foot sphere centre at first contact, world frame
};

class TouchdownDetector {
 public:
  explicit TouchdownDetector(double min_air = 0.1) : min_air_(min_air) {}
  // Call after every physics step; returns true if a foot touched down at this step (appended to
  // touchdowns()).
  bool update(double t, const sim::World& world);
  const std::vector<Touchdown>& touchdowns() const { return touchdowns_; }

 private:
  double min_air_;
  FootArray<bool> was_down_{true, true, true, true};
  FootArray<double> lift_off_{-1e9, -1e9, -1e9, -1e9};
  std::vector<Touchdown> touchdowns_;
};

}  // namespace quadstep::eval
