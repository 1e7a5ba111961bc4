#pragma once
// Runner: the closed loop (DESIGN.md, "Time and rates in the loop"). Physics and the joint PD at
// the model's 1 kHz; the controller's update() at `control_rate_hz`; the reference sampled from a
// ReferenceSource at each controller update; an optional push on the trunk. Simulated time is
// deterministic; wall-clock time is only measured.
#include <cstdint>
#include <functional>
#include <vector>

#include "quadstep/control/controller.h"
#include "quadstep/estimation/state_estimator.h"
#include "quadstep/plan/reference_source.h"
#include "quadstep/sim/proprioception.h"
#include "quadstep/sim/world.h"

namespace quadstep::sim {

using plan::PlanReference;
using plan::ReferenceSource;

struct Push {
  double start = 0.0;         // s
  Vec3 force = Vec3::Zero();  // N, world frame, on the trunk
  double duration = 0.0;      // s
};

struct RunOptions {
  double duration = 5.0;           // s of simulated time (upper bound)
  double control_rate_hz = 250.0;  // controller update() rate
  bool stop_when_finished = true;  // stop when the reference source is finished (+ settle time)
  double settle_time = 1.0;        // s simulated after the source finished
  std::vector<Push> pushes;
  // Gaussian noise on every joint torque the actuators apply, N·m (standard deviation), drawn
  // each physics step from a stream seeded by torque_noise_seed; the controller does not see it.
  double torque_noise = 0.0;
  std::uint64_t torque_noise_seed = 1;
  // Fall criteria: any non-foot robot geom touching the terrain, base lower than this above
  // the terrain under it, or roll/pitch beyond this angle.
  double fall_min_base_height = 0.25;
  double fall_max_tilt = 0.8;  // rad
};

// What the loop hands to observers every physics step.
struct StepSample {
  const control::RobotState& state;  // the truth (metrics, falls, exact-terrain costs)
  const plan::Reference& ref;
  const VecJ& tau;
  const World& world;
  bool control_tick;  // the controller ran update() this step
  // What the controller and the planners read: the estimate (nullptr: they read the truth).
  const control::RobotState* estimate = nullptr;
  const estimation::StateEstimator* estimator = nullptr;
};

struct RunSummary {
  double sim_time = 0.0;
  double wall_time = 0.0;
  bool fell = false;
  bool diverged = false;
  std::string stop_reason;
  std::vector<double> tick_us;  // wall time of each controller update(), µs
};

class Runner {
 public:
  Runner(World& world, control::Controller& controller, ReferenceSource& source);
  // Runs from the world's current state. `observer` (optional) sees every step.
  RunSummary run(const RunOptions& options,
                 const std::function<void(const StepSample&)>& observer = {});
  // The state estimator in the loop (issue 25): every physics step the sensors sample the step
  // and the estimator takes the sample; the controller and the reference source then read its
  // estimate instead of the truth. Reset at the start of run() from the true state (the start
  // pose is known). Both must outlive the runner; nullptr: the truth. `drives` false: the
  // estimator only listens (the loop reads the truth; the estimate is still computed and handed
  // to the observers): the open-loop check of the estimator against the truth.
  void set_estimator(ProprioceptiveSensors* sensors, estimation::StateEstimator* estimator,
                     bool drives = true) {
    sensors_ = sensors;
    estimator_ = estimator;
    estimator_drives_ = drives;
  }

 private:
  World& world_;
  control::Controller& controller_;
  ReferenceSource& source_;
  ProprioceptiveSensors* sensors_ = nullptr;
  estimation::StateEstimator* estimator_ = nullptr;
  bool estimator_drives_ = true;
  ProprioceptiveSample sample_;
};

}  // namespace quadstep::sim
