#pragma once
// A scenario: one closed-loop run from names and numbers (terrain, controller, planner, goal,
// pushes), as the CLI and the closed-loop tests use it. Builds the world, the controller's own
// robot model, the reference, runs, and measures.
#include <optional>
#include <string>
#include <vector>

#include "quadstep/core/config.h"
#include "quadstep/eval/run_recorder.h"

namespace quadstep::eval {

struct ScenarioOptions {
  std::string terrain = "flat";      // built-in name or YAML path
  std::string controller = "stand";  // stand | wbc
  std::string planner = "none";      // none (stand still) | scripted
  double duration = 5.0;             // s, upper bound of simulated time
  std::optional<double> goal_x;      // m, world x the planner walks to (default: terrain goal)
  std::optional<double> control_rate_hz;  // default: sim.control_rate_hz
  std::vector<sim::Push> pushes;
  bool log = true;
};

struct ScenarioResult {
  RunMetrics metrics;
  std::string csv;
};

ScenarioResult run_scenario(const ScenarioOptions& options, const Config& config);

}  // namespace quadstep::eval
