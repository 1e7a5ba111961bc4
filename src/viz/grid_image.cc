#include "quadstep/viz/grid_image.h"

#include <algorithm>
#include <cmath>
#include <stdexcept>

#include "quadstep/viz/png.h"

namespace quadstep::viz {
namespace {

constexpr int kPad = 8;
constexpr int kBarWidth = 20;

}  // namespace

GridImage::GridImage(const GridLayer& layer, const ColorScale& scale, const Options& options)
    : opt_(options) {
  if (layer.nx <= 0 || layer.ny <= 0 ||
      layer.values.size() != static_cast<std::size_t>(layer.nx) * layer.ny)
    throw std::invalid_argument("GridImage: values do not match nx * ny");
  if (!(layer.resolution > 0.0)) throw std::invalid_argument("GridImage: resolution <= 0");
  const double fs = opt_.font_scale;
  const int glyph = static_cast<int>(std::ceil(7 * fs));

  // Map area: the longer side gets max_map_pixels, cells are resampled (nearest) per pixel.
  const double ex = layer.nx * layer.resolution, ey = layer.ny * layer.resolution;
  ppm_ = std::max(1, opt_.max_map_pixels) / std::max(ex, ey);
  const int map_w = std::max(1, static_cast<int>(std::lround(ex * ppm_)));
  const int map_h = std::max(1, static_cast<int>(std::lround(ey * ppm_)));
  world_min_ = layer.origin - Vec2::Constant(0.5 * layer.resolution);
  map_ = Image(map_w, map_h);
  for (int j = 0; j < map_h; ++j) {
    const double y = world_min_.y() + ey - (j + 0.5) / ppm_;
    const int iy = std::clamp(static_cast<int>(std::floor((y - world_min_.y()) / layer.resolution)),
                              0, layer.ny - 1);
    for (int i = 0; i < map_w; ++i) {
      const double x = world_min_.x() + (i + 0.5) / ppm_;
      const int ix = std::clamp(
          static_cast<int>(std::floor((x - world_min_.x()) / layer.resolution)), 0, layer.nx - 1);
      map_.set(i, j, scale(layer.values[static_cast<std::size_t>(iy) * layer.nx + ix]));
    }
  }

  // Frame: metre ticks left and below, the colour bar on the right, the title on top.
  const std::vector<double> xt =
      nice_ticks(world_min_.x(), world_min_.x() + ex, std::max(2, map_w / (8 * glyph)));
  const std::vector<double> yt =
      nice_ticks(world_min_.y(), world_min_.y() + ey, std::max(2, map_h / (4 * glyph)));
  const double xstep = xt.size() > 1 ? xt[1] - xt[0] : 1.0;
  const double ystep = yt.size() > 1 ? yt[1] - yt[0] : 1.0;
  int ytick_w = 0;
  for (double v : yt)
    ytick_w = std::max(ytick_w, Image::text_size(format_tick(v, ystep), fs).width);
  // The bar's numbers, measured the way draw_color_bar places them.
  const std::vector<double> bt = nice_ticks(scale.lo, scale.hi, std::clamp(map_h / 60, 2, 11));
  const double bstep = bt.size() > 1 ? bt[1] - bt[0] : 1.0;
  int bar_text_w = Image::text_size(opt_.bar_label, fs).width - kBarWidth;
  for (double v : bt)
    bar_text_w = std::max(bar_text_w, 6 + Image::text_size(format_tick(v, bstep), fs).width);

  const int top = kPad + glyph + 2 * kPad;
  const int left = kPad + glyph + kPad + ytick_w + 6;
  const int bottom = 6 + glyph + kPad + glyph + kPad;
  const int right = 3 * kPad + kBarWidth + bar_text_w + 2 * kPad;
  map_x0_ = left;
  map_y0_ = top;
  frame_ = Image(left + map_w + right, top + map_h + bottom, colors::kWhite);

  const Color ink = colors::kBlack;
  frame_.rect(map_x0_ - 1, map_y0_ - 1, map_x0_ + map_w, map_y0_ + map_h, ink);
  for (double v : xt) {
    const double x = map_x0_ + to_pixel({v, 0}).x();
    frame_.line(x, map_y0_ + map_h, x, map_y0_ + map_h + 4, ink);
    const std::string s = format_tick(v, xstep);
    const TextSize ts = Image::text_size(s, fs);
    frame_.text(x - ts.width / 2.0, map_y0_ + map_h + 6, s, ink, fs);
  }
  for (double v : yt) {
    const double y = map_y0_ + to_pixel({0, v}).y();
    frame_.line(map_x0_ - 5, y, map_x0_ - 1, y, ink);
    const std::string s = format_tick(v, ystep);
    const TextSize ts = Image::text_size(s, fs);
    frame_.text(map_x0_ - 7 - ts.width, y - ts.height / 2.0, s, ink, fs);
  }
  const TextSize xl = Image::text_size("x [m]", fs);
  frame_.text(map_x0_ + (map_w - xl.width) / 2.0, map_y0_ + map_h + 6 + glyph + kPad, "x [m]", ink,
              fs);
  frame_.text_up(kPad + glyph / 2.0, map_y0_ + map_h / 2.0, "y [m]", ink, fs);
  if (!opt_.title.empty()) {
    const TextSize ts = Image::text_size(opt_.title, fs);
    frame_.text(map_x0_ + (map_w - ts.width) / 2.0, kPad, opt_.title, ink, fs);
  }
  draw_color_bar(frame_, scale, map_x0_ + map_w + 3 * kPad, map_y0_, kBarWidth, map_h,
                 opt_.bar_label, fs);
}

Vec2 GridImage::to_pixel(const Vec2& world) const {
  const double ey = map_.height() / ppm_;
  return {(world.x() - world_min_.x()) * ppm_ - 0.5,
          (world_min_.y() + ey - world.y()) * ppm_ - 0.5};
}

Image GridImage::image() const {
  Image out = frame_;
  out.blit(map_, map_x0_, map_y0_);
  return out;
}

void GridImage::marker(const Vec2& p, Color c, Marker m, double size_px) {
  const Vec2 q = to_pixel(p);
  // A thin white rim keeps dark markers visible on dark cells.
  if (m == Marker::kDisc) map_.disc(q.x(), q.y(), 0.5 * size_px + 1.0, colors::kWhite);
  draw_marker(map_, q.x(), q.y(), m, c, size_px);
}

void GridImage::path(const std::vector<Vec2>& pts, Color c, double width_px) {
  std::vector<Vec2> px;
  px.reserve(pts.size());
  for (const Vec2& p : pts) px.push_back(p.allFinite() ? to_pixel(p) : Vec2(NAN, NAN));
  map_.polyline(px, c, width_px);
}

void GridImage::polygon(const std::vector<Vec2>& pts, Color c, double fill_alpha, double width_px) {
  std::vector<Vec2> px;
  px.reserve(pts.size());
  for (const Vec2& p : pts) px.push_back(to_pixel(p));
  if (fill_alpha > 0) map_.fill_polygon(px, c, fill_alpha);
  map_.polygon(px, c, width_px);
}

void GridImage::legend(const std::vector<LegendEntry>& entries) {
  draw_legend(map_, 6, 6, entries, opt_.font_scale, false);
}

void GridImage::write_png(const std::filesystem::path& path) const {
  viz::write_png(path, image());
}

}  // namespace quadstep::viz
