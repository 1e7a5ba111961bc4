#pragma once
// Colour maps for grid layers and the colour bar that explains them. Heights use a
// viridis-like map, cost the paper's white (0, safe) to black (1, forbidden) grey scale
// (Fig. 12), slope a perceptual dark-to-bright map; NaN / unknown cells get one colour that
// none of the maps uses.
#include <string>
#include <vector>

#include "quadstep/viz/image.h"

namespace quadstep::viz {

enum class ColorMap {
  kViridis,   // heights: dark blue-violet -> green -> yellow
  kGreyCost,  // cost: white (0) -> black (1), as the paper's Fig. 12
  kSlope,     // slope: black -> purple -> orange -> pale yellow (inferno-like)
};

// The colour of unknown (NaN) cells: a saturated magenta, far from every map above.
inline constexpr Color kUnknownColor{255, 0, 255};

// Colour at t in [0, 1] (clamped); NaN gives kUnknownColor.
Color color_at(ColorMap map, double t);

// A map with the value range it spans: values below lo / above hi are clamped.
struct ColorScale {
  ColorMap map = ColorMap::kViridis;
  double lo = 0.0, hi = 1.0;
  Color operator()(double v) const;
  // A range that covers the finite values (NaN skipped); [0, 1] if none, widened if flat.
  static ColorScale fit(ColorMap map, const std::vector<float>& values);
};

// About `max_ticks` round values (1, 2, 5 x 10^k steps) covering [lo, hi], each inside it.
std::vector<double> nice_ticks(double lo, double hi, int max_ticks = 6);
// A tick label with as many decimals as the tick step needs ("0.25", "150", "-1e+03" style
// only for very large or small values).
std::string format_tick(double v, double step);

// A vertical colour bar: the gradient in the box [x0, x0 + width] x [y0, y0 + height] (lo at
// the bottom), a border, tick marks with numbers to its right and `label` above it. Returns the
// total width used including the numbers.
int draw_color_bar(Image& img, const ColorScale& scale, int x0, int y0, int width, int height,
                   const std::string& label, double text_scale = 1.0);

}  // namespace quadstep::viz
