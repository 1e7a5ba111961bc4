#pragma once
// GridImage: a float grid layer (height, cost, slope ...; NaN = unknown) seen from above, with
// metre ticks, a title and a colour bar, and a world-to-pixel transform so overlays (footholds,
// the CoM path, support polygons) are drawn in world coordinates on top of it.
#include <filesystem>
#include <span>
#include <string>
#include <vector>

#include "quadstep/viz/colormap.h"
#include "quadstep/viz/image.h"
#include "quadstep/viz/plot.h"

namespace quadstep::viz {

// A view of one grid layer: cell (ix, iy) is centred at origin + resolution * (ix, iy) and its
// value is values[iy * nx + ix] (the TerrainMap / TerrainSpec cost-grid layout). A cell covers
// ±resolution/2 around its centre.
struct GridLayer {
  int nx = 0, ny = 0;
  Vec2 origin = Vec2::Zero();
  double resolution = 0.02;
  std::span<const float> values;
};

class GridImage {
 public:
  struct Options {
    std::string title;
    std::string bar_label;
    int max_map_pixels = 900;  // the longer side of the map area
    double font_scale = 2.0;
  };

  // Throws std::invalid_argument if the sizes disagree or the resolution is not positive.
  GridImage(const GridLayer& layer, const ColorScale& scale, const Options& options);

  // The whole picture: frame (title, ticks, colour bar) with the map and its overlays.
  Image image() const;
  // The map area alone, to draw on in its own pixels (see to_pixel); overlays are clipped to it.
  Image& map() { return map_; }
  // World (x, y) to pixel (column, row) of map(): +x to the right, +y up.
  Vec2 to_pixel(const Vec2& world) const;
  double pixels_per_meter() const { return ppm_; }

  // ---- overlays, in world coordinates ----
  void marker(const Vec2& p, Color c, Marker m = Marker::kDisc, double size_px = 8.0);
  void path(const std::vector<Vec2>& pts, Color c, double width_px = 2.0);
  // Outline, with the inside filled at `fill_alpha` (0 = outline only).
  void polygon(const std::vector<Vec2>& pts, Color c, double fill_alpha = 0.2,
               double width_px = 1.5);
  // A legend box in the top-left corner of the map.
  void legend(const std::vector<LegendEntry>& entries);

  // write_png of image() (atomic; InputError naming the file on failure).
  void write_png(const std::filesystem::path& path) const;

 private:
  Image frame_;  // everything but the map area
  Image map_;
  Options opt_;
  double ppm_ = 1.0;             // pixels per metre
  Vec2 world_min_;               // world (x, y) of the map area's outer lower-left corner
  int map_x0_ = 0, map_y0_ = 0;  // map area's top-left pixel in img_
};

}  // namespace quadstep::viz
