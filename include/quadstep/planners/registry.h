#pragma once
// The terrain-aware planners by name: what `--planner NAME` builds in `run`, `bench`, the
// scenarios and the tests. The built-ins are "coupled" (Sec. IV) and "decoupled" (Sec. II-A);
// another planner registers a factory here (register_planner) and is then available everywhere
// a planner is chosen by name, without a change to eval/ or apps/.
#include <functional>
#include <memory>
#include <string>
#include <vector>

#include "quadstep/core/config.h"
#include "quadstep/core/robot_state.h"
#include "quadstep/plan/planner_source.h"
#include "quadstep/planners/scripted_crawl.h"
#include "quadstep/robot/robot_model.h"
#include "quadstep/terrain/terrain_model.h"

namespace quadstep::planners {

// What a planner is built from: the parameters, the robot's model (kinematic and inertial data;
// read at construction only), the terrain it plans on (exact or the sensed map; it must outlive
// the planner), the standing start, the goal (CoM xy), and the feet as measured from a robot
// state (forward kinematics of the loop's state; may be empty: no such measurement).
struct PlannerContext {
  const Config& config;
  robot::RobotModel& model;
  const terrain::TerrainModel& terrain;
  CrawlStart start;
  Vec2 goal = Vec2::Zero();
  std::function<FootArray<Vec3>(const RobotState&)> measured_feet;
};

using PlannerFactory = std::function<std::unique_ptr<plan::PlannerSource>(const PlannerContext&)>;

// Adds (or replaces) the planner `name` with a one-line description.
void register_planner(const std::string& name, const std::string& description,
                      PlannerFactory factory);
// The registered names, in registration order (the built-ins first).
std::vector<std::string> planner_names();
bool has_planner(const std::string& name);
// Builds `name`'s reference source (it plans in its constructor or on its first reference()).
// Throws InputError naming `field` (e.g. "--planner") for an unknown name.
std::unique_ptr<plan::PlannerSource> make_planner(const std::string& name,
                                                  const PlannerContext& context,
                                                  const std::string& field = "--planner");

}  // namespace quadstep::planners
