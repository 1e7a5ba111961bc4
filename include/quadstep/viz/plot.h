#pragma once
// Plot: a 2-D line plot (axes with ticks and numbers, title, axis labels, named series with a
// legend, horizontal reference lines and shaded limits such as ±τ_max), drawn into a region of
// an Image so several plots can share one picture.
#include <filesystem>
#include <optional>
#include <string>
#include <vector>

#include "quadstep/viz/image.h"

namespace quadstep::viz {

// A qualitative palette of 12 distinguishable colours for series (wraps around).
Color palette_color(int i);

// Legend entries: a line sample (series) or a marker.
enum class Marker { kDisc, kSquare, kTriangle, kCross, kRing };
struct LegendEntry {
  std::string name;
  Color color;
  bool is_marker = false;
  Marker marker = Marker::kDisc;
  bool dashed = false;
};
// Draws marker `m` centred at (x, y), `size` pixels across.
void draw_marker(Image& img, double x, double y, Marker m, Color c, double size);
// A legend box with one entry per row, its top-left corner at (x, y) (a right-aligned one at
// x - width when `align_right`). Returns the box size.
TextSize draw_legend(Image& img, double x, double y, const std::vector<LegendEntry>& entries,
                     double font_scale, bool align_right);

class Plot {
 public:
  struct Series {
    std::string name;
    std::vector<double> x, y;
    Color color;
    double width = 1.5;
    bool dashed = false;
  };
  struct HLine {
    double y;
    std::string label;
    Color color;
  };
  struct Limits {
    double lo, hi;
    std::string label;
    Color color;
  };

  explicit Plot(std::string title = "", std::string x_label = "", std::string y_label = "");

  // A series; x and y of equal length (extra values ignored). A NaN breaks the line. Without a
  // colour the next palette colour is used.
  Plot& add_series(std::string name, std::vector<double> x, std::vector<double> y,
                   std::optional<Color> color = std::nullopt, double width = 1.5,
                   bool dashed = false);
  // A dashed horizontal line at y, labelled at its right end.
  Plot& add_hline(double y, std::string label, Color color = colors::kRed);
  // Dashed lines at lo and hi with the area outside [lo, hi] shaded (e.g. ±150 N·m).
  Plot& add_limits(double lo, double hi, std::string label, Color color = colors::kRed);
  // Fixed axis ranges (otherwise fitted to the data and the lines, with a 5 % margin).
  Plot& set_x_range(double lo, double hi);
  Plot& set_y_range(double lo, double hi);
  // Text size in font units (1 unit = 1 px at scale 1; glyphs are 7 units tall).
  Plot& set_font_scale(double s);
  Plot& show_legend(bool on);

  const std::vector<Series>& series() const { return series_; }

  // Draws the whole plot (title, axes, labels, legend) inside [x0, x0 + w) x [y0, y0 + h).
  void draw(Image& img, int x0, int y0, int w, int h) const;
  Image render(int w, int h) const;
  // render() then write_png (atomic; InputError naming the file on failure).
  void write_png(const std::filesystem::path& path, int w = 900, int h = 500) const;

 private:
  std::string title_, x_label_, y_label_;
  std::vector<Series> series_;
  std::vector<HLine> hlines_;
  std::vector<Limits> limits_;
  std::optional<std::pair<double, double>> x_range_, y_range_;
  double font_scale_ = 2.0;
  bool legend_ = true;
  std::pair<double, double> fit_x() const;
  std::pair<double, double> fit_y() const;
};

}  // namespace quadstep::viz
