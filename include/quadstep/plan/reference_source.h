#pragma once
// Where the controller's reference comes from, tick by tick: a fixed MotionPlan, or a planner
// that replans from the measured state (receding horizon). The simulation loop asks it for the
// Reference at every controller update.
#include "quadstep/core/robot_state.h"
#include "quadstep/plan/motion_plan.h"
#include "quadstep/plan/reference.h"

namespace quadstep::plan {

class ReferenceSource {
 public:
  virtual ~ReferenceSource() = default;
  virtual void reference(const RobotState& state, Reference& ref) = 0;
  // True once the source has nothing more to do (the goal is reached and the plan is over).
  virtual bool finished(double t) const = 0;
};

// A fixed MotionPlan as a reference source.
class PlanReference final : public ReferenceSource {
 public:
  explicit PlanReference(const MotionPlan& plan) : plan_(plan) {}
  void reference(const RobotState& state, Reference& ref) override { plan_.sample(state.t, ref); }
  bool finished(double t) const override { return t >= plan_.t_end(); }

 private:
  const MotionPlan& plan_;
};

}  // namespace quadstep::plan
