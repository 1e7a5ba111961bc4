#pragma once
// MotionPlan: the output of every planner, the input of the whole-body controller. An ordered,
// contiguous sequence of Phases; each phase has a stance set, a CoM segment, a base attitude
// segment, its footholds and a swing trajectory per swing foot. sample(t) turns it into a
// Reference without allocating (it runs every control tick).
#include <vector>

#include "quadstep/core/types.h"
#include "quadstep/plan/reference.h"
#include "quadstep/plan/trajectory.h"

namespace quadstep::plan {

struct Phase {
  // Absolute start time; MotionPlan::append sets it for every phase after the first.
  double t_start = 0.0;
  double duration = 0.0;
  FootArray<bool> stance{true, true, true, true};

  // CoM (world), local time 0..duration, from the start to the end state of the phase.
  Quintic3 com;
  // Base attitude as Z-Y-X Euler angles (roll, pitch, yaw), local time. A cubic-spline segment
  // fits exactly (Quintic::from_coefficients).
  Quintic3 rpy;

  // Foot positions (world) at the start and end of the phase. Equal for stance feet.
  FootArray<Vec3> foot_start{Vec3::Zero(), Vec3::Zero(), Vec3::Zero(), Vec3::Zero()};
  FootArray<Vec3> foot_end{Vec3::Zero(), Vec3::Zero(), Vec3::Zero(), Vec3::Zero()};
  // Swing trajectory (local time) for each swing foot; unused for stance feet.
  FootArray<SwingTrajectory> swing{};

  double t_end() const { return t_start + duration; }
  int num_stance() const;
};

class MotionPlan {
 public:
  bool empty() const { return phases_.empty(); }
  // Start and end times (0 for an empty plan); duration = end - start.
  double t_start() const { return phases_.empty() ? 0.0 : phases_.front().t_start; }
  double t_end() const { return phases_.empty() ? 0.0 : phases_.back().t_end(); }
  double duration() const { return t_end() - t_start(); }

  const std::vector<Phase>& phases() const { return phases_; }
  const Phase& phase(int i) const { return phases_[i]; }
  int num_phases() const { return static_cast<int>(phases_.size()); }

  // Appends a phase; the first keeps its t_start (the plan's start time), later ones start
  // where the previous one ends. Throws std::invalid_argument on a negative duration.
  void append(Phase phase);
  void clear();

  // Index of the phase active at t (t clamped to the plan); -1 when empty. At a boundary the
  // later phase is active.
  int phase_at(double t) const;

  // The reference at t: t is clamped to [t_start, t_end], so after the end the final state is
  // held. No heap allocation. An empty plan leaves `out` unchanged apart from t and
  // phase_index = -1.
  void sample(double t, Reference& out) const;

  // Receding horizon helpers.
  // Adds dt to every phase time (and to the touch-down history).
  void shift_time(double dt);
  // Drops the phases that end at or before t, keeping at least the last one; the touch-down
  // times of the dropped phases are kept so time_since_touchdown stays right.
  void trim_before(double t);

  // Touch-down time of each foot before the plan begins (-inf = unknown/long ago), used for
  // time_since_touchdown of feet that are in stance from the first phase on.
  void set_prior_touchdown(const FootArray<double>& t) {
    prior_touchdown_ = t;
    rebuild_contact_times();
  }

 private:
  // Per phase and foot: the absolute time of the next lift-off after a stance run (+inf if
  // none) and of the touch-down that started it (-inf if before the plan).
  void rebuild_contact_times();

  std::vector<Phase> phases_;
  std::vector<FootArray<double>> next_liftoff_;
  std::vector<FootArray<double>> last_touchdown_;
  FootArray<double> prior_touchdown_{-Reference::kInf, -Reference::kInf, -Reference::kInf,
                                     -Reference::kInf};
};

// Angular velocity and acceleration (world frame) of the Z-Y-X Euler angles rpy with rates
// rpy_dot and rpy_ddot (R = Rz(yaw)·Ry(pitch)·Rx(roll)).
void euler_rates_to_omega(const Vec3& rpy, const Vec3& rpy_dot, const Vec3& rpy_ddot, Vec3& omega,
                          Vec3& omega_dot);

}  // namespace quadstep::plan
