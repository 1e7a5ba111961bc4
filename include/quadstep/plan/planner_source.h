#pragma once
// A terrain-aware planner in the closed loop, as the loop, the course bar and the reports see
// it: a ReferenceSource that also says whether it planned to its goal, why it gave up, how long
// each plan took and which touch-downs it planned. The coupled planner (Sec. IV, a receding
// horizon) and the decoupled one (Sec. II-A, one plan and replans) both implement it; a third
// planner implements it and registers in planners/registry.h, with nothing to change in eval/
// or apps/.
#include <string>
#include <vector>

#include "quadstep/core/types.h"
#include "quadstep/plan/reference_source.h"

namespace quadstep::plan {

// A touch-down a planner committed to: time, foot, foot-sphere centre (world), and the terrain
// cost of the foothold on the map it planned on. Executed touch-downs (eval::TouchdownDetector)
// use the same record, costed on the exact terrain, so both compare directly.
struct PlannedTouchdown {
  double t = 0;
  Foot foot = Foot::LF;
  Vec3 pos = Vec3::Zero();
  double cost = 0;
};

class PlannerSource : public ReferenceSource {
 public:
  // The planner's name as the CLI spells it ("coupled", "decoupled").
  virtual const char* name() const = 0;
  // The plan being executed ends at the goal (a receding horizon: it has committed its last
  // phase there).
  virtual bool reached_goal() const = 0;
  // Why the planner gave up or stopped short (one line), empty otherwise.
  virtual const std::string& stop_reason() const = 0;
  // Wall time of every planning call so far (a receding cycle, a whole plan or a replan), s.
  virtual const std::vector<double>& planning_seconds() const = 0;
  // The touch-downs of the plan as executed so far and planned ahead, in time order (a replan
  // replaces those after its start).
  virtual const std::vector<PlannedTouchdown>& planned_touchdowns() const = 0;
  // The terrain it plans on changed (the sensed map after a scan). Default: nothing to do.
  virtual void map_changed() {}
};

}  // namespace quadstep::plan
