#include "quadstep/eval/touchdowns.h"

#include <algorithm>

namespace quadstep::eval {

bool TouchdownDetector::update(double t, const sim::World& world) {
  bool any = false;
  for (Foot f : kFeet) {
    const int i = idx(f);
    const bool down = world.foot_contacts()[i].active;
    if (!down && was_down_[i]) lift_off_[i] = t;
    if (down && !was_down_[i] && t - lift_off_[i] >= min_air_) {
      const Vec3 p = world.foot_position(f);
      touchdowns_.push_back({t, f, p, terrain_.cost(p.x(), p.y())});
      any = true;
    }
    was_down_[i] = down;
  }
  return any;
}

double TouchdownDetector::max_cost() const {
  double m = 0.0;
  for (const Touchdown& td : touchdowns_) m = std::max(m, td.cost);
  return m;
}

}  // namespace quadstep::eval
