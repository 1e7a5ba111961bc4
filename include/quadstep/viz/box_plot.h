#pragma once
// BoxPlot: the spread of a figure over runs (e.g. speed over seeds), one box per series within
// each group along the x axis (e.g. groups = courses, series = planner and map): the box from the
// first to the third quartile, the median as a thick line, whiskers to the lowest and highest
// value, and every value as a dot, so a handful of seeds reads as honestly as twenty.
#include <string>
#include <vector>

#include "quadstep/viz/image.h"

namespace quadstep::viz {

// Quartiles by linear interpolation between order statistics (Hyndman & Fan type 7, as R's and
// NumPy's default). NaN values are dropped; n = 0 leaves the rest NaN.
struct BoxStats {
  std::size_t n = 0;
  double min = NAN, q1 = NAN, median = NAN, q3 = NAN, max = NAN;
};
BoxStats box_stats(std::vector<double> values);

class BoxPlot {
 public:
  BoxPlot(std::string title, std::string y_label);
  // The values of `series` in `group`; groups and series keep the order of their first add.
  // An empty list still reserves the box's place (drawn as "-").
  BoxPlot& add(const std::string& group, const std::string& series, std::vector<double> values);
  BoxPlot& set_font_scale(double s);
  // The whole picture: title, y axis with ticks, the boxes, group names and a series legend.
  Image render(int width, int height) const;

 private:
  struct Entry {
    std::size_t group, series;
    std::vector<double> values;
  };
  std::string title_, y_label_;
  std::vector<std::string> groups_, series_;
  std::vector<Entry> entries_;
  double font_scale_ = 2.0;
};

}  // namespace quadstep::viz
