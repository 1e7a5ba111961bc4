#include "quadstep/viz/plot.h"

#include <algorithm>
#include <array>
#include <cmath>

#include "quadstep/viz/colormap.h"
#include "quadstep/viz/png.h"

namespace quadstep::viz {
namespace {

constexpr int kPad = 8;

// Draws `pts` with an on/off dash pattern that continues across segments, so dense series
// (one segment per pixel) still look dashed.
void dashed_polyline(Image& img, const std::vector<Vec2>& pts, Color c, double width, double on,
                     double off) {
  double phase = 0.0;  // arc length into the current on+off period
  for (std::size_t i = 1; i < pts.size(); ++i) {
    const Vec2& a = pts[i - 1];
    const Vec2& b = pts[i];
    if (!a.allFinite() || !b.allFinite()) {
      phase = 0.0;
      continue;
    }
    const double len = (b - a).norm();
    double s = 0.0;
    while (s < len) {
      const bool drawing = phase < on;
      const double left = drawing ? on - phase : on + off - phase;
      const double e = std::min(len, s + left);
      if (drawing) {
        const Vec2 p = a + (b - a) * (s / len), q = a + (b - a) * (e / len);
        img.thick_line(p.x(), p.y(), q.x(), q.y(), c, width);
      }
      phase += e - s;
      if (phase >= on + off) phase -= on + off;
      s = e;
    }
  }
}

std::pair<double, double> widen(double lo, double hi) {
  if (!std::isfinite(lo) || !std::isfinite(hi)) return {0.0, 1.0};
  if (hi - lo < 1e-12) {
    const double d = std::max(1e-3, std::abs(lo) * 0.1);
    return {lo - d, hi + d};
  }
  const double m = 0.08 * (hi - lo);
  return {lo - m, hi + m};
}

}  // namespace

Color palette_color(int i) {
  // Hand-picked to stay apart on white, in groups of three shades per hue family so legs read
  // as groups when series come in threes.
  static constexpr std::array<Color, 12> kPalette = {{{31, 119, 180},
                                                      {255, 127, 14},
                                                      {44, 160, 44},
                                                      {214, 39, 40},
                                                      {148, 103, 189},
                                                      {140, 86, 75},
                                                      {227, 119, 194},
                                                      {127, 127, 127},
                                                      {188, 189, 34},
                                                      {23, 190, 207},
                                                      {0, 0, 128},
                                                      {128, 0, 0}}};
  const int n = static_cast<int>(kPalette.size());
  return kPalette[((i % n) + n) % n];
}

void draw_marker(Image& img, double x, double y, Marker m, Color c, double size) {
  const double r = 0.5 * size;
  switch (m) {
    case Marker::kDisc:
      img.disc(x, y, r, c);
      break;
    case Marker::kSquare:
      img.fill_rect(x - r, y - r, x + r, y + r, c);
      break;
    case Marker::kTriangle:
      img.fill_polygon({{x, y - r}, {x + r, y + r}, {x - r, y + r}}, c);
      break;
    case Marker::kCross:
      img.thick_line(x - r, y - r, x + r, y + r, c, std::max(1.5, size / 4));
      img.thick_line(x - r, y + r, x + r, y - r, c, std::max(1.5, size / 4));
      break;
    case Marker::kRing:
      img.circle(x, y, r, c, std::max(1.5, size / 5));
      break;
  }
}

TextSize draw_legend(Image& img, double x, double y, const std::vector<LegendEntry>& entries,
                     double font_scale, bool align_right) {
  if (entries.empty()) return {};
  const int row = static_cast<int>(std::ceil(12 * font_scale));
  const int sample = static_cast<int>(std::ceil(10 * font_scale));
  int text_w = 0;
  for (const auto& e : entries)
    text_w = std::max(text_w, Image::text_size(e.name, font_scale).width);
  const int w = kPad + sample + kPad + text_w + kPad;
  const int h = kPad + row * static_cast<int>(entries.size()) -
                (row - static_cast<int>(7 * font_scale)) + kPad;
  if (align_right) x -= w;
  // A mostly opaque box so the legend stays readable over data.
  img.fill_rect(x, y, x + w - 1, y + h - 1, colors::kWhite, 0.85);
  img.rect(x, y, x + w - 1, y + h - 1, colors::kGrey);
  for (std::size_t i = 0; i < entries.size(); ++i) {
    const LegendEntry& e = entries[i];
    const double ty = y + kPad + static_cast<double>(i) * row;
    const double my = ty + 3.5 * font_scale;
    if (e.is_marker) {
      draw_marker(img, x + kPad + sample / 2.0, my, e.marker, e.color, 4 * font_scale);
    } else if (e.dashed) {
      dashed_polyline(img, {{x + kPad, my}, {x + kPad + sample, my}}, e.color, 2.0, 5, 3);
    } else {
      img.thick_line(x + kPad, my, x + kPad + sample, my, e.color, 2.0);
    }
    img.text(x + 2 * kPad + sample, ty, e.name, colors::kBlack, font_scale);
  }
  return {w, h};
}

Plot::Plot(std::string title, std::string x_label, std::string y_label)
    : title_(std::move(title)), x_label_(std::move(x_label)), y_label_(std::move(y_label)) {}

Plot& Plot::add_series(std::string name, std::vector<double> x, std::vector<double> y,
                       std::optional<Color> color, double width, bool dashed) {
  const std::size_t n = std::min(x.size(), y.size());
  x.resize(n);
  y.resize(n);
  const Color c = color ? *color : palette_color(static_cast<int>(series_.size()));
  series_.push_back({std::move(name), std::move(x), std::move(y), c, width, dashed});
  return *this;
}

Plot& Plot::add_hline(double y, std::string label, Color color) {
  hlines_.push_back({y, std::move(label), color});
  return *this;
}

Plot& Plot::add_limits(double lo, double hi, std::string label, Color color) {
  limits_.push_back({std::min(lo, hi), std::max(lo, hi), std::move(label), color});
  return *this;
}

Plot& Plot::set_x_range(double lo, double hi) {
  x_range_ = {std::min(lo, hi), std::max(lo, hi)};
  return *this;
}

Plot& Plot::set_y_range(double lo, double hi) {
  y_range_ = {std::min(lo, hi), std::max(lo, hi)};
  return *this;
}

Plot& Plot::set_font_scale(double s) {
  font_scale_ = std::max(1.0, s);
  return *this;
}

Plot& Plot::show_legend(bool on) {
  legend_ = on;
  return *this;
}

std::pair<double, double> Plot::fit_x() const {
  if (x_range_) return *x_range_;
  double lo = INFINITY, hi = -INFINITY;
  for (const auto& s : series_)
    for (double v : s.x)
      if (std::isfinite(v)) {
        lo = std::min(lo, v);
        hi = std::max(hi, v);
      }
  // Time axes read best without a margin; only a degenerate range is widened.
  if (std::isfinite(lo) && hi - lo > 1e-12) return {lo, hi};
  return widen(lo, hi);
}

std::pair<double, double> Plot::fit_y() const {
  if (y_range_) return *y_range_;
  double lo = INFINITY, hi = -INFINITY;
  auto take = [&](double v) {
    if (std::isfinite(v)) {
      lo = std::min(lo, v);
      hi = std::max(hi, v);
    }
  };
  for (const auto& s : series_)
    for (double v : s.y) take(v);
  for (const auto& h : hlines_) take(h.y);
  for (const auto& l : limits_) {
    take(l.lo);
    take(l.hi);
  }
  return widen(lo, hi);
}

void Plot::draw(Image& img, int x0, int y0, int w, int h) const {
  const double fs = font_scale_;
  const int glyph = static_cast<int>(std::ceil(7 * fs));
  const auto [xlo, xhi] = fit_x();
  const auto [ylo, yhi] = fit_y();
  const std::vector<double> yt = nice_ticks(ylo, yhi, std::max(3, h / 40));
  const double ystep = yt.size() > 1 ? yt[1] - yt[0] : 1.0;
  int ytick_w = 0;
  for (double v : yt)
    ytick_w = std::max(ytick_w, Image::text_size(format_tick(v, ystep), fs).width);

  // Layout: title on top, y label turned on the left, tick numbers, x label at the bottom.
  const int top = kPad + (title_.empty() ? 0 : glyph + kPad);
  const int left = kPad + (y_label_.empty() ? 0 : glyph + kPad) + ytick_w + 6;
  const int bottom = kPad + glyph + 6 + (x_label_.empty() ? 0 : glyph + kPad);
  const int right = 2 * kPad;
  const int ax = x0 + left, ay = y0 + top;
  const int aw = w - left - right, ah = h - top - bottom;
  if (aw < 10 || ah < 10) return;
  const std::vector<double> xt = nice_ticks(xlo, xhi, std::max(2, aw / (8 * glyph)));
  const double xstep = xt.size() > 1 ? xt[1] - xt[0] : 1.0;

  auto px = [&](double x) { return (x - xlo) / (xhi - xlo) * (aw - 1); };
  auto py = [&](double y) { return (1.0 - (y - ylo) / (yhi - ylo)) * (ah - 1); };

  // The data area is drawn on its own canvas so series outside the ranges are clipped to it.
  Image area(aw, ah, colors::kWhite);
  for (const auto& l : limits_) {
    area.fill_rect(0, 0, aw - 1, py(l.hi), l.color, 0.12);
    area.fill_rect(0, py(l.lo), aw - 1, ah - 1, l.color, 0.12);
  }
  for (double v : xt) area.line(px(v), 0, px(v), ah - 1, colors::kLightGrey);
  for (double v : yt) area.line(0, py(v), aw - 1, py(v), colors::kLightGrey);
  for (const auto& l : limits_) {
    area.dashed_line(0, py(l.hi), aw - 1, py(l.hi), l.color);
    area.dashed_line(0, py(l.lo), aw - 1, py(l.lo), l.color);
  }
  for (const auto& hl : hlines_) area.dashed_line(0, py(hl.y), aw - 1, py(hl.y), hl.color);
  for (const auto& s : series_) {
    std::vector<Vec2> pts;
    pts.reserve(s.x.size());
    for (std::size_t i = 0; i < s.x.size(); ++i) {
      const bool ok = std::isfinite(s.x[i]) && std::isfinite(s.y[i]);
      pts.emplace_back(ok ? px(s.x[i]) : NAN, ok ? py(s.y[i]) : NAN);
    }
    if (pts.size() == 1) area.disc(pts[0].x(), pts[0].y(), s.width, s.color);
    if (s.dashed) {
      dashed_polyline(area, pts, s.color, s.width, 8.0, 5.0);
    } else {
      area.polyline(pts, s.color, s.width);
    }
  }
  // Line labels sit just above their line (below it for a lower limit) at the left end, away
  // from the legend in the top-right corner.
  auto label_line = [&](double y, const std::string& label, Color c, bool below) {
    if (label.empty()) return;
    const TextSize ts = Image::text_size(label, fs);
    area.text(6, below ? py(y) + 4 : py(y) - ts.height - 3, label, c, fs);
  };
  for (const auto& l : limits_) {
    label_line(l.hi, l.label.empty() ? "" : "+" + l.label, l.color, false);
    label_line(l.lo, l.label.empty() ? "" : "-" + l.label, l.color, true);
  }
  for (const auto& hl : hlines_) label_line(hl.y, hl.label, hl.color, false);
  img.blit(area, ax, ay);
  img.rect(ax - 1, ay - 1, ax + aw, ay + ah, colors::kBlack);

  // Ticks and numbers.
  for (double v : xt) {
    const double x = ax + px(v);
    img.line(x, ay + ah, x, ay + ah + 4, colors::kBlack);
    const std::string s = format_tick(v, xstep);
    const TextSize ts = Image::text_size(s, fs);
    img.text(x - ts.width / 2.0, ay + ah + 6, s, colors::kBlack, fs);
  }
  for (double v : yt) {
    const double y = ay + py(v);
    img.line(ax - 5, y, ax - 1, y, colors::kBlack);
    const std::string s = format_tick(v, ystep);
    const TextSize ts = Image::text_size(s, fs);
    img.text(ax - 7 - ts.width, y - ts.height / 2.0, s, colors::kBlack, fs);
  }
  if (!title_.empty()) {
    const TextSize ts = Image::text_size(title_, fs);
    img.text(ax + (aw - ts.width) / 2.0, y0 + kPad, title_, colors::kBlack, fs);
  }
  if (!x_label_.empty()) {
    const TextSize ts = Image::text_size(x_label_, fs);
    img.text(ax + (aw - ts.width) / 2.0, ay + ah + 6 + glyph + kPad, x_label_, colors::kBlack, fs);
  }
  if (!y_label_.empty())
    img.text_up(x0 + kPad + glyph / 2.0, ay + ah / 2.0, y_label_, colors::kBlack, fs);
  if (legend_) {
    std::vector<LegendEntry> entries;
    for (const auto& s : series_)
      if (!s.name.empty()) entries.push_back({s.name, s.color, false, Marker::kDisc, s.dashed});
    draw_legend(img, ax + aw - 6, ay + 6, entries, fs, true);
  }
}

Image Plot::render(int w, int h) const {
  Image img(w, h, colors::kWhite);
  draw(img, 0, 0, w, h);
  return img;
}

void Plot::write_png(const std::filesystem::path& path, int w, int h) const {
  viz::write_png(path, render(w, h));
}

}  // namespace quadstep::viz
