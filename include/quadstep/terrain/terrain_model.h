#pragma once
// The terrain as the planners and the controller see it (DESIGN.md, "Terrain as an interface").
// The exact terrain (TerrainSpec) and the sensed map (mapping::TerrainMap) both implement it.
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
};

}  // namespace quadstep::terrain
