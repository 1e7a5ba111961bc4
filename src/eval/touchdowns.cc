#include "quadstep/eval/touchdowns.h"

#include <algorithm>
#include <cmath>

namespace quadstep::eval {

TouchdownDetector::TouchdownDetector(const terrain::TerrainModel& terrain, double min_air,
                                     std::size_t capacity)
    : terrain_(terrain), min_air_(min_air) {
  touchdowns_.reserve(capacity);
  liftoffs_.reserve(capacity);
}

bool TouchdownDetector::update(double t, const sim::World& world) {
  bool any = false;
  for (Foot f : kFeet) {
    const int i = idx(f);
    const bool down = world.foot_contacts()[i].active;
    lifted_[i] = !down && was_down_[i];
    if (lifted_[i]) lift_off_[i] = t;
    if (down && !was_down_[i] && t - lift_off_[i] >= min_air_) {
      const Vec3 p = world.foot_position(f);
      touchdowns_.push_back({t, f, p, terrain_.cost(p.x(), p.y())});
      liftoffs_.push_back(lift_off_[i]);
      any = true;
    }
    was_down_[i] = down;
  }
  return any;
}

double TouchdownDetector::first_liftoff() const {
  if (liftoffs_.empty()) return NAN;
  return *std::min_element(liftoffs_.begin(), liftoffs_.end());
}

double TouchdownDetector::last_touchdown() const {
  return touchdowns_.empty() ? NAN : touchdowns_.back().t;
}

double TouchdownDetector::max_cost() const {
  double m = 0.0;
  for (const Touchdown& td : touchdowns_) m = std::max(m, td.cost);
  return m;
}

}  // namespace quadstep::eval
