#include "quadstep/sim/runner.h"

#include <chrono>
#include <cmath>
#include <random>

#include "quadstep/core/math.h"

namespace quadstep::sim {

Runner::Runner(World& world, control::Controller& controller, ReferenceSource& source)
    : world_(world), controller_(controller), source_(source) {}

RunSummary Runner::run(const RunOptions& opt,
                       const std::function<void(const StepSample&)>& observer) {
  RunSummary out;
  const double dt = world_.timestep();
  const long steps = static_cast<long>(std::llround(opt.duration / dt));
  // Controller update every `divider` physics steps (e.g. 4 at 250 Hz with 1 kHz physics).
  const long divider =
      std::max(1L, static_cast<long>(std::llround(1.0 / (opt.control_rate_hz * dt))));
  out.tick_us.reserve(static_cast<size_t>(steps / divider + 1));

  plan::Reference ref;
  VecJ tau = VecJ::Zero();
  double finished_at = -1.0;
  const auto wall0 = std::chrono::steady_clock::now();
  control::RobotState state = world_.state();
  const bool estimating = estimator_ && sensors_;
  if (estimating) {
    FootArray<bool> contact;
    for (Foot f : kFeet) contact[idx(f)] = world_.foot_contacts()[idx(f)].active;
    estimator_->reset(state, contact);
  }
  std::mt19937_64 noise_rng(opt.torque_noise_seed);
  std::normal_distribution<double> noise(0.0, 1.0);
  VecJ applied = VecJ::Zero();
  for (long k = 0; k < steps; ++k) {
    state = world_.state();
    // What the controller and the reference source read.
    const control::RobotState& seen =
        estimating && estimator_drives_ ? estimator_->state() : state;
    // Pushes are applied in world frame on the trunk while active.
    Vec3 push = Vec3::Zero();
    for (const Push& p : opt.pushes)
      if (state.t >= p.start && state.t < p.start + p.duration) push += p.force;
    world_.set_trunk_force(push);

    const bool tick = (k % divider) == 0;
    if (tick) {
      source_.reference(seen, ref);
      const auto t0 = std::chrono::steady_clock::now();
      controller_.update(seen, ref);
      const auto t1 = std::chrono::steady_clock::now();
      out.tick_us.push_back(std::chrono::duration<double, std::micro>(t1 - t0).count());
    }
    controller_.torques(seen, tau);
    if (observer)
      observer(StepSample{state, ref, tau, world_, tick,
                          estimating ? &estimator_->state() : nullptr,
                          estimating ? estimator_ : nullptr});
    // The actuators' torque error, unknown to the controller (issue 26 item 5).
    if (opt.torque_noise > 0.0) {
      for (int j = 0; j < kNumJoints; ++j) applied[j] = tau[j] + opt.torque_noise * noise(noise_rng);
    } else {
      applied = tau;
    }
    world_.step(applied);
    // The sensors' sample of this step, and the estimate at the state it reached.
    if (estimating) {
      sensors_->sample(world_, applied, dt, sample_);
      estimator_->step(sample_, dt);
    }

    if (world_.diverged()) {
      out.diverged = true;
      out.fell = true;
      out.stop_reason = "physics diverged (NaN in the state)";
      break;
    }
    // Fall detection on the new state.
    const control::RobotState s = world_.state();
    const Mat3 R = Quat(s.q[3], s.q[4], s.q[5], s.q[6]).toRotationMatrix();
    const Vec3 rpy = matrix_to_rpy(R);
    const double ground = world_.terrain().height(s.q[0], s.q[1]);
    const double base_h = s.q[2] - (std::isfinite(ground) ? ground : 0.0);
    if (const std::string touched = world_.body_contact_description(); !touched.empty()) {
      out.fell = true;
      out.stop_reason = "trunk or shin touched the terrain: " + touched;
    } else if (base_h < opt.fall_min_base_height) {
      out.fell = true;
      out.stop_reason = "base too low";
    } else if (std::abs(rpy.x()) > opt.fall_max_tilt || std::abs(rpy.y()) > opt.fall_max_tilt) {
      out.fell = true;
      out.stop_reason = "base tilted over";
    }
    if (out.fell) break;
    if (opt.stop_when_finished) {
      if (finished_at < 0 && source_.finished(s.t)) finished_at = s.t;
      if (finished_at >= 0 && s.t >= finished_at + opt.settle_time) {
        out.stop_reason = "reference finished";
        break;
      }
    }
  }
  if (out.stop_reason.empty()) out.stop_reason = "duration reached";
  out.sim_time = world_.time();
  out.wall_time = std::chrono::duration<double>(std::chrono::steady_clock::now() - wall0).count();
  return out;
}

}  // namespace quadstep::sim
