#pragma once
// The terrain as the planners and the controller see it (DESIGN.md, "Terrain as an interface").
// The exact terrain (TerrainSpec) and the sensed map (mapping::TerrainMap) both implement it.
#include <array>
#include <limits>

#include "quadstep/core/types.h"

namespace quadstep::terrain {

class TerrainModel {
 public:
  virtual ~TerrainModel() = default;

  // Height of the walking surface at (x, y) in the world frame. Where !known(x, y) the value is
  // NaN for a map; the exact terrain returns the floor height (or -inf outside every geom).
  virtual double height(double x, double y) const = 0;
  // Upward unit normal of the surface at (x, y).
  virtual Vec3 normal(double x, double y) const = 0;
  // Foothold cost in [0, 1] (Sec. III-A); 1 = forbidden. Unknown cells cost 1.
  virtual double cost(double x, double y) const = 0;
  // Whether (x, y) has been observed (always true inside the exact terrain's extent).
  virtual bool known(double x, double y) const = 0;
  // Whether an unknown cell may be ground not seen yet (a sensed map, which grows as the robot
  // walks) rather than no ground at all (the exact terrain outside its extent). A planner may
  // route through the first and must not through the second.
  virtual bool unknown_may_be_ground() const { return false; }

  // The grid behind a gridded model's cost: cell centres at offset + k · spacing in x and in y.
  // There cost() is the cell's own value; between centres it blends the neighbouring cells (a
  // point on a corner of a stone's cheap core reads a quarter of each of four cells). A planner
  // that samples the cost on a grid of the same spacing samples it at the centres. spacing 0: no
  // grid (a continuous model).
  struct Grid {
    double spacing = 0.0, offset = 0.0;
  };
  virtual Grid grid() const { return {}; }

  // Coulomb friction coefficient of the surface at (x, y); NaN where the model does not know it
  // (a depth sensor does not see friction): the controller then takes its configured μ.
  virtual double friction(double x, double y) const {
    (void)x;
    (void)y;
    return std::numeric_limits<double>::quiet_NaN();
  }

  // Distance (m) from (x, y) to the nearest point whose cost is at most `limit`, searched along
  // the 8 axis and diagonal directions at the radii step, 2·step, ... (a running sum) up to
  // `range`; `range` if none is found. The coupled planner's gradient out of an expensive plateau
  // (a foothold in a gap). This default tests every ring in order; a model may skip rings it
  // knows to be expensive, and must return the same value.
  // An upper bound of height() over the box [x0, x1] × [y0, y1] (points without a surface left
  // out): the coupled cost skips a shin's terrain samples where the ground under it lies well
  // below it. This default, +inf, never lets it skip.
  virtual double max_height(double x0, double y0, double x1, double y1) const {
    (void)x0;
    (void)y0;
    (void)x1;
    (void)y1;
    return std::numeric_limits<double>::infinity();
  }

  virtual double distance_to_cheap(double x, double y, double limit, double step,
                                   double range) const {
    return ring_search(x, y, limit, step, range, 0.0, [this](double px, double py) {
      return cost(px, py);
    });
  }

 protected:
  // The ring search of distance_to_cheap with the rings below `skip` (m) left out, through
  // `cost_at` (a model's own, non-virtual cost).
  template <typename Cost>
  static double ring_search(double x, double y, double limit, double step, double range,
                            double skip, Cost&& cost_at) {
    static constexpr double kDiag = 0.70710678118654752;
    static constexpr std::array<std::array<double, 2>, 8> kDirs = {{{1, 0},
                                                                    {-1, 0},
                                                                    {0, 1},
                                                                    {0, -1},
                                                                    {kDiag, kDiag},
                                                                    {kDiag, -kDiag},
                                                                    {-kDiag, kDiag},
                                                                    {-kDiag, -kDiag}}};
    for (double r = step; r <= range + 1e-12; r += step) {
      if (r < skip) continue;
      for (const auto& d : kDirs)
        if (cost_at(x + r * d[0], y + r * d[1]) <= limit) return r;
    }
    return range;
  }
};

}  // namespace quadstep::terrain
