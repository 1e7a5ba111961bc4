#include "quadstep/viz/box_plot.h"

#include <algorithm>
#include <cmath>

#include "quadstep/viz/colormap.h"
#include "quadstep/viz/plot.h"

namespace quadstep::viz {
namespace {

std::size_t index_of(std::vector<std::string>& names, const std::string& name) {
  const auto it = std::find(names.begin(), names.end(), name);
  if (it != names.end()) return static_cast<std::size_t>(it - names.begin());
  names.push_back(name);
  return names.size() - 1;
}

}  // namespace

BoxStats box_stats(std::vector<double> v) {
  v.erase(std::remove_if(v.begin(), v.end(), [](double x) { return std::isnan(x); }), v.end());
  BoxStats s;
  s.n = v.size();
  if (v.empty()) return s;
  std::sort(v.begin(), v.end());
  // Type 7: the p-quantile at position p (n - 1), interpolated between its neighbours.
  auto q = [&](double p) {
    const double h = p * static_cast<double>(v.size() - 1);
    const std::size_t i = static_cast<std::size_t>(std::floor(h));
    const std::size_t j = std::min(i + 1, v.size() - 1);
    return v[i] + (h - static_cast<double>(i)) * (v[j] - v[i]);
  };
  s.min = v.front();
  s.q1 = q(0.25);
  s.median = q(0.5);
  s.q3 = q(0.75);
  s.max = v.back();
  return s;
}

BoxPlot::BoxPlot(std::string title, std::string y_label)
    : title_(std::move(title)), y_label_(std::move(y_label)) {}

BoxPlot& BoxPlot::add(const std::string& group, const std::string& series,
                      std::vector<double> values) {
  entries_.push_back({index_of(groups_, group), index_of(series_, series), std::move(values)});
  return *this;
}

BoxPlot& BoxPlot::set_font_scale(double s) {
  font_scale_ = std::max(1.0, s);
  return *this;
}

Image BoxPlot::render(int w, int h) const {
  Image img(w, h, colors::kWhite);
  const double fs = font_scale_;
  const int glyph = static_cast<int>(std::ceil(7 * fs)), pad = 8;
  // The value range over every box, widened when flat.
  double lo = INFINITY, hi = -INFINITY;
  for (const Entry& e : entries_)
    for (double v : e.values)
      if (std::isfinite(v)) {
        lo = std::min(lo, v);
        hi = std::max(hi, v);
      }
  if (!std::isfinite(lo)) lo = 0, hi = 1;
  if (hi - lo < 1e-12) {
    const double d = std::max(1e-3, std::abs(lo) * 0.1);
    lo -= d;
    hi += d;
  }
  const double margin = 0.05 * (hi - lo);
  lo -= margin;
  hi += margin;
  const std::vector<double> yt = nice_ticks(lo, hi, std::max(3, h / 50));
  const double ystep = yt.size() > 1 ? yt[1] - yt[0] : 1.0;
  int tick_w = 0;
  for (double v : yt) tick_w = std::max(tick_w, Image::text_size(format_tick(v, ystep), fs).width);
  // Layout: title, legend row under it, the axis, group names below.
  const int legend_h = series_.size() > 1 ? glyph + 2 * pad : 0;
  const int top = pad + glyph + pad + legend_h;
  const int left = pad + glyph + pad + tick_w + 8;
  const int bottom = pad + glyph + 8;
  const int ax = left, ay = top, aw = w - left - 2 * pad, ah = h - top - bottom;
  if (aw < 20 || ah < 20) return img;
  auto py = [&](double v) { return ay + (1.0 - (v - lo) / (hi - lo)) * (ah - 1); };
  for (double v : yt) {
    img.line(ax, py(v), ax + aw - 1, py(v), colors::kLightGrey);
    img.line(ax - 5, py(v), ax - 1, py(v), colors::kBlack);
    const std::string s = format_tick(v, ystep);
    const TextSize ts = Image::text_size(s, fs);
    img.text(ax - 7 - ts.width, py(v) - ts.height / 2.0, s, colors::kBlack, fs);
  }
  img.rect(ax - 1, ay - 1, ax + aw, ay + ah, colors::kBlack);
  // Each group a slot along x, each series a box inside it.
  const double slot = static_cast<double>(aw) / std::max<std::size_t>(1, groups_.size());
  const double box_w = std::min(60.0, 0.8 * slot / std::max<std::size_t>(1, series_.size()));
  for (std::size_t g = 0; g < groups_.size(); ++g) {
    const TextSize ts = Image::text_size(groups_[g], fs);
    img.text(ax + (g + 0.5) * slot - ts.width / 2.0, ay + ah + 6, groups_[g], colors::kBlack, fs);
    if (g > 0) img.dashed_line(ax + g * slot, ay, ax + g * slot, ay + ah - 1, colors::kGrey, 4);
  }
  for (const Entry& e : entries_) {
    const double cx = ax + e.group * slot + 0.1 * slot +
                      (e.series + 0.5) * (0.8 * slot) / std::max<std::size_t>(1, series_.size());
    const Color c = palette_color(static_cast<int>(e.series));
    const BoxStats s = box_stats(e.values);
    if (s.n == 0) {
      img.text(cx - 3 * fs, ay + ah / 2.0, "-", colors::kGrey, fs);
      continue;
    }
    img.thick_line(cx, py(s.min), cx, py(s.max), c, 1.5);
    img.fill_rect(cx - box_w / 2, py(s.q3), cx + box_w / 2, py(s.q1), c, 0.3);
    img.rect(cx - box_w / 2, py(s.q3), cx + box_w / 2, py(s.q1), c);
    img.thick_line(cx - box_w / 2, py(s.median), cx + box_w / 2, py(s.median), colors::kBlack, 3);
    // The values themselves, spread across the box by their rank so equal values stay apart.
    for (std::size_t i = 0; i < e.values.size(); ++i)
      if (std::isfinite(e.values[i])) {
        const double dx = e.values.size() > 1
                              ? (static_cast<double>(i) / (e.values.size() - 1) - 0.5) * 0.6 * box_w
                              : 0.0;
        img.disc(cx + dx, py(e.values[i]), 2.5, colors::kBlack, 0.7);
      }
  }
  const TextSize tt = Image::text_size(title_, fs);
  img.text((w - tt.width) / 2.0, pad, title_, colors::kBlack, fs);
  img.text_up(pad + glyph / 2.0, ay + ah / 2.0, y_label_, colors::kBlack, fs);
  if (series_.size() > 1) {
    // The series names in one row under the title.
    double x = ax;
    for (std::size_t i = 0; i < series_.size(); ++i) {
      const Color c = palette_color(static_cast<int>(i));
      img.fill_rect(x, top - legend_h + pad, x + glyph, top - legend_h + pad + glyph, c);
      img.text(x + glyph + 6, top - legend_h + pad, series_[i], colors::kBlack, fs);
      x += glyph + 6 + Image::text_size(series_[i], fs).width + 3 * glyph;
    }
  }
  return img;
}

}  // namespace quadstep::viz
