#include "quadstep/viz/colormap.h"

#include <algorithm>
#include <array>
#include <cmath>
#include <cstdio>
#include <iterator>

namespace quadstep::viz {
namespace {

// Piecewise-linear maps through evenly spaced anchors. The anchors approximate the look of
// viridis and inferno (monotonic lightness), written here by hand, not copied from a table.
constexpr std::array<Color, 9> kViridisAnchors = {{{68, 1, 84},
                                                   {71, 45, 123},
                                                   {59, 82, 139},
                                                   {44, 114, 142},
                                                   {33, 145, 140},
                                                   {39, 173, 129},
                                                   {92, 200, 99},
                                                   {170, 220, 50},
                                                   {253, 231, 37}}};
constexpr std::array<Color, 9> kSlopeAnchors = {{{0, 0, 4},
                                                 {31, 12, 72},
                                                 {85, 15, 109},
                                                 {136, 34, 106},
                                                 {186, 54, 85},
                                                 {227, 89, 51},
                                                 {249, 140, 10},
                                                 {249, 201, 50},
                                                 {252, 255, 164}}};

template <std::size_t N>
Color through_anchors(const std::array<Color, N>& anchors, double t) {
  const double s = t * (N - 1);
  const std::size_t i = std::min<std::size_t>(N - 2, static_cast<std::size_t>(std::floor(s)));
  return mix(anchors[i], anchors[i + 1], s - static_cast<double>(i));
}

}  // namespace

Color color_at(ColorMap map, double t) {
  if (std::isnan(t)) return kUnknownColor;
  t = std::clamp(t, 0.0, 1.0);
  switch (map) {
    case ColorMap::kViridis:
      return through_anchors(kViridisAnchors, t);
    case ColorMap::kGreyCost:
      return mix(colors::kWhite, colors::kBlack, t);
    case ColorMap::kSlope:
      return through_anchors(kSlopeAnchors, t);
  }
  return kUnknownColor;
}

Color ColorScale::operator()(double v) const {
  if (std::isnan(v)) return kUnknownColor;
  const double span = hi - lo;
  return color_at(map, span != 0.0 ? (v - lo) / span : 0.0);
}

ColorScale ColorScale::fit(ColorMap map, const std::vector<float>& values) {
  double lo = INFINITY, hi = -INFINITY;
  for (float v : values) {
    if (!std::isfinite(v)) continue;
    lo = std::min(lo, static_cast<double>(v));
    hi = std::max(hi, static_cast<double>(v));
  }
  if (!std::isfinite(lo)) return {map, 0.0, 1.0};
  // A flat layer still needs a range for the bar's ticks.
  if (hi - lo < 1e-9) {
    lo -= 0.5;
    hi += 0.5;
  }
  return {map, lo, hi};
}

std::vector<double> nice_ticks(double lo, double hi, int max_ticks) {
  std::vector<double> ticks;
  if (!std::isfinite(lo) || !std::isfinite(hi) || max_ticks < 2) return ticks;
  if (lo > hi) std::swap(lo, hi);
  if (hi - lo < 1e-12) return {lo};
  // Smallest 1/2/5 x 10^k step giving at most max_ticks ticks.
  const double raw = (hi - lo) / (max_ticks - 1);
  const double mag = std::pow(10.0, std::floor(std::log10(raw)));
  double step = 10.0 * mag;
  for (double m : {1.0, 2.0, 5.0, 10.0}) {
    if (m * mag >= raw * (1 - 1e-9)) {
      step = m * mag;
      break;
    }
  }
  const double first = std::ceil(lo / step - 1e-9) * step;
  for (double v = first; v <= hi + step * 1e-9; v += step) {
    // Snap values like 0.30000000004 and -0 to their round form.
    double r = std::round(v / step) * step;
    if (std::abs(r) < step * 1e-9) r = 0.0;
    ticks.push_back(r);
  }
  return ticks;
}

std::string format_tick(double v, double step) {
  char buf[32];
  const double a = std::abs(v);
  if (a != 0.0 && (a >= 1e6 || a < 1e-4)) {
    std::snprintf(buf, sizeof(buf), "%.2g", v);
    return buf;
  }
  int decimals = 0;
  if (step > 0 && step < 1.0)
    decimals = std::min(6, static_cast<int>(std::ceil(-std::log10(step) - 1e-9)));
  std::snprintf(buf, sizeof(buf), "%.*f", decimals, v);
  return buf;
}

int draw_color_bar(Image& img, const ColorScale& scale, int x0, int y0, int width, int height,
                   const std::string& label, double text_scale) {
  if (height < 2 || width < 1) return 0;
  // Gradient, one row per pixel, lo at the bottom.
  for (int j = 0; j < height; ++j) {
    const double t = 1.0 - static_cast<double>(j) / (height - 1);
    const Color c = color_at(scale.map, t);
    img.fill_rect(x0, y0 + j, x0 + width - 1, y0 + j, c);
  }
  img.rect(x0, y0, x0 + width - 1, y0 + height - 1, colors::kBlack);
  // Ticks and numbers on the right.
  const std::vector<double> ticks = nice_ticks(scale.lo, scale.hi, std::clamp(height / 60, 2, 11));
  const double step = ticks.size() > 1 ? ticks[1] - ticks[0] : 1.0;
  const double span = scale.hi - scale.lo;
  int used = width;
  for (double v : ticks) {
    const double f = span != 0 ? (v - scale.lo) / span : 0.5;
    const double y = y0 + (1.0 - f) * (height - 1);
    img.line(x0 + width, y, x0 + width + 3, y, colors::kBlack);
    const std::string s = format_tick(v, step);
    const TextSize ts = Image::text_size(s, text_scale);
    img.text(x0 + width + 6, y - ts.height / 2.0, s, colors::kBlack, text_scale);
    used = std::max(used, width + 6 + ts.width);
  }
  if (!label.empty()) {
    const TextSize ts = Image::text_size(label, text_scale);
    img.text(x0, y0 - ts.height - 6, label, colors::kBlack, text_scale);
    used = std::max(used, ts.width);
  }
  return used;
}

}  // namespace quadstep::viz
